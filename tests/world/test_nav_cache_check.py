"""The path cache's check of a path read back (all its steps at once) says what a step-by-step
check says, for paths, broken paths and junk; the shortcut's batch size changes no waypoint."""

from __future__ import annotations

import random

import pytest

from bt_robot.world import load_scene
from bt_robot.world.nav import NavGrid
from bt_robot.world.scene import resolve_scene


def step_by_step(grid: NavGrid, s: int, g: int, cells: list[int]) -> bool:
    """The check as first written: each step one of those the cell's mask allows."""
    table, mask = grid._moves(), grid._step_mask
    if not cells or cells[0] != s or cells[-1] != g:
        return False
    for a, b in zip(cells, cells[1:]):
        if not (0 <= a < len(mask)) or all(a + d != b for d, _ in table[mask[a]]):
            return False
    return True


@pytest.fixture(scope="module")
def grid() -> NavGrid:
    return NavGrid(load_scene(resolve_scene("small")), 0.3)


def _paths(grid: NavGrid) -> list[list[int]]:
    places = list(grid.places.values())
    out = []
    for a in places:
        for b in places:
            cells = grid._search(grid.cell(a.pose.x, a.pose.y), grid.cell(b.pose.x, b.pose.y))
            if cells:
                out.append([i * grid.ny + j for i, j in cells])
    return out


def test_the_check_of_a_read_back_path_is_the_step_by_step_one(grid):
    rng = random.Random(3)
    n = grid.nx * grid.ny
    kinds = {True: 0, False: 0}
    for cells in _paths(grid):
        variants = [cells, cells[:1]]
        for _ in range(6):
            broken = list(cells)
            k = rng.randrange(len(broken))
            how = rng.randrange(5)
            if how == 0 and len(broken) > 2:
                del broken[k]  # a cell skipped
            elif how == 1:
                broken[k] += rng.choice([-1, 1, grid.ny, -grid.ny, grid.ny + 1, 2])  # a cell moved
            elif how == 2:
                broken[k] = rng.choice([-1, n, n + grid.ny, 10**30])  # outside the grid, or no cell at all
            elif how == 3:
                broken.insert(k, broken[k])  # a cell twice (a step of 0)
            else:
                broken = broken[::-1]  # the other way: its ends are not s and g
            variants.append(broken)
        for v in variants:
            want = step_by_step(grid, cells[0], cells[-1], v)
            assert grid._valid_path(cells[0], cells[-1], v) == want, v
            kinds[want] += 1
        # a step to a neighbour the mask does not allow (blocked, or cutting a corner), as the last
        table, mask = grid._moves(), grid._step_mask
        for k in range(1, len(cells)):
            a = cells[k - 1]
            allowed = {d for d, _ in table[mask[a]]}
            for d in (1, -1, grid.ny, -grid.ny, grid.ny + 1, grid.ny - 1, -grid.ny + 1, -grid.ny - 1):
                if d not in allowed and 0 <= a + d < n:
                    v = cells[:k] + [a + d]
                    assert grid._valid_path(cells[0], a + d, v) is step_by_step(grid, cells[0], a + d, v) is False
                    kinds["refused step"] = kinds.get("refused step", 0) + 1
    assert kinds.get("refused step", 0) > 20
    assert kinds[True] > 20 and kinds[False] > 50  # both answers were checked


def test_the_shortcut_keeps_its_waypoints_whatever_the_batch(grid):
    rng = random.Random(4)
    for cells in _paths(grid)[:40]:
        pts = [grid.centre(*divmod(c, grid.ny)) for c in cells]
        pts[0] = (pts[0][0] + rng.uniform(-0.1, 0.1), pts[0][1] + rng.uniform(-0.1, 0.1))
        kept = []
        for chunk in (1, 7, 32, 128):
            out, i = [pts[0]], 0
            while i < len(pts) - 1:
                i = grid._farthest_reached(pts, i, chunk)
                out.append(pts[i])
            kept.append(out)
        assert all(k == kept[0] for k in kept)
        assert kept[0] == grid._shortcut(pts)
