"""The flat-index A* and the batched shortcut choose the same paths as the plain (i, j) ones.

The reference below is the search as it was first written (cells as (i, j) tuples, one free()
call a sample): a seeded run drives along these paths, so the faster code must pick the very
same cells and waypoints, ties included.
"""

from __future__ import annotations

import heapq
import math
import random

import numpy as np
import pytest

from bt_robot.world import load_scene
from bt_robot.world.nav import STEPS, NavGrid
from bt_robot.world.scene import resolve_scene


def reference_search(grid: NavGrid, si, gi):
    blocked, nx, ny = grid.blocked, grid.nx, grid.ny
    g = {si: 0.0}
    came = {}
    heap = [(math.hypot(si[0] - gi[0], si[1] - gi[1]), 0.0, si)]
    done = set()
    while heap:
        _, gc, c = heapq.heappop(heap)
        if c == gi:
            break
        if c in done:
            continue
        done.add(c)
        for di, dj, w in STEPS:
            n = (c[0] + di, c[1] + dj)
            if not (0 <= n[0] < nx and 0 <= n[1] < ny) or blocked[n]:
                continue
            if di and dj and (blocked[c[0] + di, c[1]] or blocked[c[0], c[1] + dj]):
                continue
            ng = gc + w
            if ng < g.get(n, math.inf):
                g[n] = ng
                came[n] = c
                heapq.heappush(heap, (ng + math.hypot(n[0] - gi[0], n[1] - gi[1]), ng, n))
    if gi not in g:
        return None
    cells = [gi]
    while cells[-1] != si:
        cells.append(came[cells[-1]])
    return cells[::-1]


def reference_line_free(grid: NavGrid, a, b) -> bool:
    n = max(2, int(math.hypot(b[0] - a[0], b[1] - a[1]) / (grid.res * 0.5)) + 1)
    return all(grid.free(a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t) for t in np.linspace(0.0, 1.0, n))


def reference_shortcut(grid: NavGrid, pts):
    out, i = [pts[0]], 0
    while i < len(pts) - 1:
        j = len(pts) - 1
        while j > i + 1 and not reference_line_free(grid, pts[i], pts[j]):
            j -= 1
        out.append(pts[j])
        i = j
    return out


@pytest.fixture(scope="module")
def grid():
    return NavGrid(load_scene(resolve_scene("small")), 0.3)


def _pairs(grid: NavGrid, k: int, seed: int):
    rng = random.Random(seed)
    poses = [p.pose for p in grid.places.values()]
    free = [(i, j) for i in range(grid.nx) for j in range(grid.ny) if not grid.blocked[i, j]]
    out = [((p.x, p.y), (q.x, q.y)) for p in poses for q in poses if p != q]
    rng.shuffle(out)
    return out[:k] + [(grid.centre(*rng.choice(free)), grid.centre(*rng.choice(free))) for _ in range(k)]


def test_search_and_waypoints_are_the_reference_ones(grid):
    for start, goal in _pairs(grid, 12, seed=3):
        si, gi = grid.cell(*start), grid.cell(*goal)
        cells = grid._search(si, gi)
        assert cells == reference_search(grid, si, gi), (start, goal)
        pts = [start] + [grid.centre(*c) for c in cells[1:-1]] + [goal]
        assert grid._shortcut(pts) == reference_shortcut(grid, pts), (start, goal)


def test_search_finds_no_path_into_a_walled_off_cell():
    grid = NavGrid(load_scene(resolve_scene("small")), 0.3)
    free = np.argwhere(~grid.blocked)
    i, j = (int(v) for v in free[len(free) // 2])
    grid.blocked[i - 1:i + 2, j - 1:j + 2] = True
    grid.blocked[i, j] = False  # a free cell in a ring of blocked ones
    si = tuple(int(v) for v in free[0])
    assert grid._search(si, (i, j)) is None
    assert reference_search(grid, si, (i, j)) is None


def test_line_free_is_the_sampled_reference(grid):
    rng = random.Random(5)
    x1, y1 = grid.x0 + grid.nx * grid.res, grid.y0 + grid.ny * grid.res
    free_lines = 0
    for _ in range(400):
        a = (rng.uniform(grid.x0 - 0.5, x1 + 0.5), rng.uniform(grid.y0 - 0.5, y1 + 0.5))
        b = (a[0] + rng.uniform(-1.5, 1.5), a[1] + rng.uniform(-1.5, 1.5))
        ok = grid.line_free(a, b)
        assert ok == reference_line_free(grid, a, b), (a, b)
        free_lines += ok
    assert 0 < free_lines < 400  # both answers were checked


def _place_pairs(grid: NavGrid, n: int = 6):
    places = list(grid.places.values())[:n]
    return [(grid.cell(a.pose.x, a.pose.y), grid.cell(b.pose.x, b.pose.y)) for a in places for b in places if a is not b]


def _saved_cache(tmp_path, monkeypatch):
    """A path cache under ``tmp_path`` holding a small-scene grid's searched paths between six
    places: (the scene, that grid, its (start, goal) cells, the cache's file)."""
    monkeypatch.setenv("BT_ROBOT_CACHE", str(tmp_path))
    monkeypatch.delenv("BT_ROBOT_PATH_CACHE", raising=False)
    spec = load_scene(resolve_scene("small"))
    first = NavGrid(spec, 0.3)
    first._read_paths()
    pairs = _place_pairs(first)
    for si, gi in pairs:
        first._paths[(si, gi)] = first._search(si, gi)
        first._searched += 1
    first.save_paths()
    (saved,) = (tmp_path / "nav").glob("*.json")
    return spec, first, pairs, saved


def _break_longest(saved) -> None:
    """The cache's longest path made not a path: its ends kept, a cell in the middle gone."""
    import json

    data = json.loads(saved.read_text())
    longest = max(range(len(data["paths"])), key=lambda k: len(data["paths"][k][2] or []))
    cells = data["paths"][longest][2]
    k = len(cells) // 2
    data["paths"][longest][2] = cells[:k] + cells[k + 1:]
    saved.write_text(json.dumps(data))


def test_the_path_cache_gives_back_the_searched_paths_and_drops_what_is_not_a_path(tmp_path, monkeypatch):
    spec, first, pairs, saved = _saved_cache(tmp_path, monkeypatch)
    second = NavGrid(spec, 0.3)
    second._read_paths()
    assert second._paths == first._paths and len(second._paths) == len(pairs)
    assert NavGrid(spec, 0.25)._path_file() != second._path_file()  # another grid: another file
    # a path that is not one (a cell skipped) is dropped, and searched again when asked
    _break_longest(saved)
    third = NavGrid(spec, 0.3)
    third._read_paths()
    assert len(third._paths) == len(pairs) - 1
    saved.write_text("{not json")
    fourth = NavGrid(spec, 0.3)
    fourth._read_paths()
    assert fourth._paths == {}


def test_a_seeded_plan_is_the_same_with_the_path_cache_cold_warm_or_off(tmp_path, monkeypatch):
    monkeypatch.setenv("BT_ROBOT_CACHE", str(tmp_path))
    spec = load_scene(resolve_scene("small"))
    plans = {}
    for mode in ("cold", "warm", "off"):
        monkeypatch.setenv("BT_ROBOT_PATH_CACHE", "0" if mode == "off" else "1")
        grid = NavGrid(spec, 0.3)
        places = list(grid.places.values())
        plans[mode] = [grid.plan((a.pose.x, a.pose.y), (b.pose.x, b.pose.y)) for a in places for b in places]
        assert (grid._searched == 0) == (mode == "warm")  # warm: every path read back, none searched
        grid.save_paths()
    assert plans["cold"] == plans["warm"] == plans["off"]
    assert len(list((tmp_path / "nav").glob("*.json"))) == 1


def test_the_cache_s_paths_checked_when_asked_for_are_those_checked_all_at_once(tmp_path, monkeypatch):
    """plan() checks a cached path when it is first asked for; a grid that read and checked the
    whole cache first (_read_paths) plans the same, a damaged entry searched again by both."""
    spec, first, _, saved = _saved_cache(tmp_path, monkeypatch)
    _break_longest(saved)
    places = list(first.places.values())[:6]
    lazy, eager = NavGrid(spec, 0.3), NavGrid(spec, 0.3)
    eager._read_paths()
    for a in places:
        for b in places:
            if a is not b:
                start, goal = (a.pose.x, a.pose.y), (b.pose.x, b.pose.y)
                assert lazy.plan(start, goal) == eager.plan(start, goal)
    assert lazy._paths == eager._paths == first._paths
    assert lazy._searched == eager._searched == 1  # the damaged one, searched again
    assert len(lazy._unread) == 0  # every cached path was asked for


def test_a_shortcut_read_back_from_an_earlier_plan_is_the_one_worked_out_afresh(monkeypatch):
    """_shortcut keeps how far the line reaches from each waypoint past the start; plans that
    share those points read it back, and give the waypoints a grid that works each one out gives."""
    monkeypatch.setenv("BT_ROBOT_PATH_CACHE", "0")
    spec = load_scene(resolve_scene("default"))
    warm = NavGrid(spec, 0.1)
    places = list(warm.places.values())[:8]
    rng = random.Random(4)
    starts = [(p.pose.x + rng.uniform(-0.02, 0.02), p.pose.y + rng.uniform(-0.02, 0.02)) for p in places for _ in range(2)]
    calls = []
    far = NavGrid._farthest_reached
    monkeypatch.setattr(NavGrid, "_farthest_reached",
                        lambda self, pts, i, chunk=128: (calls.append((self is warm, i)), far(self, pts, i, chunk))[1])
    cold = NavGrid(spec, 0.1)
    cold._cached = True
    for start in starts:
        for goal in places:
            cold._paths, cold._reached = warm._paths, {}  # the same cells (searched once), the shortcut worked out afresh
            assert warm.plan(start, (goal.pose.x, goal.pose.y)) == cold.plan(start, (goal.pose.x, goal.pose.y))
    worked_out = sum(1 for w, i in calls if w and i > 0)
    afresh = sum(1 for w, i in calls if not w and i > 0)
    assert worked_out == len(warm._reached) and worked_out < afresh  # some read back (93 of 185 here)
