"""Navigation: an occupancy grid of walls and furniture, named places, A* paths.

The grid marks every cell whose centre is closer than the robot's radius to a wall or a
piece of furniture; a path is a list of waypoints between free cells, shortened where the
straight line stays free, so the base never crosses a wall and goes through doorways.
"""

from __future__ import annotations

import hashlib
import heapq
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bt_robot.errors import UnknownNameError, UserError
from bt_robot.world.api import Pose2D
from bt_robot.world.layout import Box, location_boxes, wall_boxes
from bt_robot.world.scene import Location, SceneSpec

STEPS = ((1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
         (1, 1, 1.4142), (1, -1, 1.4142), (-1, 1, 1.4142), (-1, -1, 1.4142))
"""The search's 8 moves (di, dj, cost), in the order it tries them."""


@dataclass(frozen=True)
class Place:
    """A named place the base can drive to: a room centre, a furniture front or the dock."""

    name: str
    pose: Pose2D  # where the base stops and which way it faces
    kind: str  # "room" | "location" | "dock"


class NavGrid:
    """The occupancy grid of a scene, its named places, and A* paths between them."""

    def __init__(self, spec: SceneSpec, radius: float, resolution: float = 0.05, make_places: bool = True) -> None:
        self.spec, self.radius, self.res = spec, radius, resolution
        xs = [r.rect[0] for r in spec.rooms] + [r.rect[2] for r in spec.rooms]
        ys = [r.rect[1] for r in spec.rooms] + [r.rect[3] for r in spec.rooms]
        self.x0, self.y0 = min(xs) - 0.2, min(ys) - 0.2
        self.nx = int(math.ceil((max(xs) + 0.2 - self.x0) / resolution))
        self.ny = int(math.ceil((max(ys) + 0.2 - self.y0) / resolution))
        cx = self.x0 + (np.arange(self.nx) + 0.5) * resolution
        cy = self.y0 + (np.arange(self.ny) + 0.5) * resolution
        self.cx, self.cy = np.meshgrid(cx, cy, indexing="ij")  # shape (nx, ny)
        inside = np.zeros((self.nx, self.ny), bool)
        for r in spec.rooms:
            inside |= (self.cx >= r.rect[0]) & (self.cx <= r.rect[2]) & (self.cy >= r.rect[1]) & (self.cy <= r.rect[3])
        self.obstacles: list[Box] = wall_boxes(spec)
        for loc in spec.locations:
            self.obstacles.extend(location_boxes(loc))
        blocked = ~inside
        for b in self.obstacles:
            self._block_near(blocked, b, radius)
        self.blocked = blocked
        self._paths: dict[tuple[tuple[int, int], tuple[int, int]], list[tuple[int, int]] | None] = {}
        self._move_table: list[tuple[tuple[int, float], ...]] | None = None  # _moves(), built at the first search
        self._step_mask: list[int] = []
        self._mask_array: np.ndarray | None = None  # _step_mask as an array (_valid_path)
        self._step_offsets = np.zeros(0, np.int64)
        self._step_bits = np.zeros(0, np.int64)
        self._cached: bool | None = None  # the path cache read (None: not yet)
        self._unread: dict[tuple[int, int], list] = {}  # (start, goal) cells, flat -> the cache's paths not yet checked
        self._reached: dict[tuple, int] = {}  # the points from a kept waypoint on -> how far on the line reaches (_shortcut)
        self._searched = 0  # paths searched by this grid (not read from the cache)
        self.places = self._make_places() if make_places else {}

    # -- geometry ---------------------------------------------------------------------
    def _near_box(self, b: Box, margin: float, window: tuple[slice, slice] | None = None) -> np.ndarray:
        """Cells (of ``window``, else of the whole grid) whose centre lies within ``margin`` of ``b``."""
        c, s = math.cos(b.yaw), math.sin(b.yaw)
        cx, cy = (self.cx, self.cy) if window is None else (self.cx[window], self.cy[window])
        dx, dy = cx - b.center[0], cy - b.center[1]
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        ex = np.maximum(np.abs(lx) - b.half[0], 0)
        ey = np.maximum(np.abs(ly) - b.half[1], 0)
        return ex * ex + ey * ey < margin * margin

    def _block_near(self, blocked: np.ndarray, b: Box, margin: float) -> None:
        """``blocked |= self._near_box(b, margin)``, the same cells, computed on the window of
        cells around the box alone (a box's cells within ``margin`` lie inside its axis-aligned
        bounds grown by ``margin``; one more cell each side): 2.5 ms instead of 124 ms for the
        default scene's 69 obstacles on its 208 x 168 grid at load 5
        (docs/results/speed/s13/small_parts.txt), each element the same arithmetic as the whole
        grid's, on the same coordinates."""
        c, s = abs(math.cos(b.yaw)), abs(math.sin(b.yaw))
        rx = c * b.half[0] + s * b.half[1] + margin
        ry = s * b.half[0] + c * b.half[1] + margin
        i0 = max(0, int(math.floor((b.center[0] - rx - self.x0) / self.res)) - 1)
        i1 = min(self.nx, int(math.ceil((b.center[0] + rx - self.x0) / self.res)) + 1)
        j0 = max(0, int(math.floor((b.center[1] - ry - self.y0) / self.res)) - 1)
        j1 = min(self.ny, int(math.ceil((b.center[1] + ry - self.y0) / self.res)) + 1)
        if i0 >= i1 or j0 >= j1:  # the box and its margin lie off the grid
            return
        blocked[i0:i1, j0:j1] |= self._near_box(b, margin, (slice(i0, i1), slice(j0, j1)))

    def cell(self, x: float, y: float) -> tuple[int, int]:
        """The grid cell holding world point (x, y)."""
        return (int((x - self.x0) / self.res), int((y - self.y0) / self.res))

    def centre(self, i: int, j: int) -> tuple[float, float]:
        """The world point at the centre of cell (i, j)."""
        return (self.x0 + (i + 0.5) * self.res, self.y0 + (j + 0.5) * self.res)

    def free(self, x: float, y: float) -> bool:
        """Whether the base can stand at (x, y): inside the grid, clear of walls and furniture."""
        i, j = self.cell(x, y)
        return 0 <= i < self.nx and 0 <= j < self.ny and not self.blocked[i, j]

    def nearest_free(self, x: float, y: float, max_dist: float = 2.0) -> tuple[float, float] | None:
        """The free cell centre nearest (x, y) within ``max_dist`` metres, or None."""
        d2 = (self.cx - x) ** 2 + (self.cy - y) ** 2
        d2 = np.where(self.blocked, np.inf, d2)
        k = int(np.argmin(d2))
        if not np.isfinite(d2.flat[k]) or d2.flat[k] > max_dist ** 2:
            return None
        i, j = np.unravel_index(k, d2.shape)
        return self.centre(int(i), int(j))

    def line_free(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        """Whether the straight line from a to b stays on free cells (sampled every half cell,
        the samples' cells as :meth:`free` finds them, all at once)."""
        n = max(2, int(math.hypot(b[0] - a[0], b[1] - a[1]) / (self.res * 0.5)) + 1)
        t = np.linspace(0.0, 1.0, n)
        i = ((a[0] + (b[0] - a[0]) * t - self.x0) / self.res).astype(np.int64)  # truncated, as int() does
        j = ((a[1] + (b[1] - a[1]) * t - self.y0) / self.res).astype(np.int64)
        if i.min() < 0 or j.min() < 0 or i.max() >= self.nx or j.max() >= self.ny:
            return False
        return not self.blocked[i, j].any()

    # -- reachability -----------------------------------------------------------------
    def unreachable(self, start: str = "dock") -> list[tuple[str, str]]:
        """The places (rooms and furniture fronts) the robot cannot reach from ``start``, as
        (name, what blocks it); one flood fill of the free cells (8-connected, as A* moves)."""
        import cv2

        free = (~self.blocked).astype(np.uint8)
        _, labels = cv2.connectedComponents(free, connectivity=8)
        sp = self.places[start].pose
        si, sj = self.cell(sp.x, sp.y)
        home = labels[si, sj]
        out = []
        for name, pl in self.places.items():
            i, j = self.cell(pl.pose.x, pl.pose.y)
            if 0 <= i < self.nx and 0 <= j < self.ny and labels[i, j] == home and home != 0:
                continue
            out.append((name, self._blocker(pl)))
        return out

    def _blocker(self, place: Place) -> str:
        """What most likely cuts ``place`` off: for a room (or a front in it) its doors and the
        furniture standing close to them; else the furniture around it."""
        from bt_robot.world.layout import door_centres

        spec = self.spec
        room = place.name if place.kind == "room" else next((loc.room for loc in spec.locations if loc.name == place.name), None)
        doors = [(d, c) for d, c in zip(spec.doors, door_centres(spec)) if room in d.rooms]
        near = sorted({loc.name for loc in spec.locations for _, c in doors
                       if math.hypot(loc.pose[0] - c[0], loc.pose[1] - c[1]) < 1.5 + max(loc.size[:2]) / 2})
        if not doors:
            return f"room {room!r} has no door"
        via = ", ".join(f"{d.rooms[0]}-{d.rooms[1]}" for d, _ in doors)
        if near:
            return f"the door(s) {via} of room {room!r} are blocked by {', '.join(near)} (or too narrow for the robot)"
        if place.kind == "location":
            return f"its front has no free path from the dock (furniture around it, or the door(s) {via} of {room!r})"
        return f"the door(s) {via} of room {room!r} are too narrow for the robot or blocked"

    # -- places -----------------------------------------------------------------------
    def _make_places(self) -> dict[str, Place]:
        spec = self.spec
        places: dict[str, Place] = {}
        for r in spec.rooms:
            cx, cy = r.center
            p = self.nearest_free(cx, cy, max_dist=3.0)
            if p is None:
                raise UserError(f"{spec.source or spec.name}: room {r.name!r} has no free floor for the robot")
            places[r.name] = Place(r.name, Pose2D(p[0], p[1], 0.0), "room")
        for loc in spec.locations:
            places[loc.name] = Place(loc.name, self.front_of(loc), "location")
        dx, dy, dyaw = spec.dock.pose
        if not self.free(dx, dy):
            p = self.nearest_free(dx, dy, max_dist=1.0)
            if p is None:
                raise UserError(f"{spec.source or spec.name}: dock.pose ({dx}, {dy}) is blocked by a wall or furniture")
            dx, dy = p
        places["dock"] = Place("dock", Pose2D(dx, dy, dyaw), "dock")
        return places

    def front_of(self, loc: Location) -> Pose2D:
        """Where the base stands to look at a piece of furniture: its front if free, else a side,
        else the nearest free floor; UserError when there is none."""
        x, y, yaw = loc.pose
        room = self.spec.room(loc.room)
        # candidate sides: front first, then left/right, then back (local frame directions)
        best = None
        for k, (ux, uy) in enumerate(((0, -1), (1, 0), (-1, 0), (0, 1))):
            half = loc.size[1] / 2 if uy else loc.size[0] / 2
            for extra in (0.3, 0.45, 0.2, 0.12, 0.6):
                d = half + self.radius + extra
                c, s = math.cos(yaw), math.sin(yaw)
                wx, wy = x + (c * ux - s * uy) * d, y + (s * ux + c * uy) * d
                if room.contains(wx, wy) and self.free(wx, wy):
                    best = (wx, wy)
                    break
            if best:
                break
        if best is None:
            p = self.nearest_free(x, y, max_dist=2.5)
            if p is None:
                raise UserError(f"{self.spec.source or self.spec.name}: the robot cannot stand near {loc.name!r}")
            best = p
        face = math.atan2(y - best[1], x - best[0])
        return Pose2D(best[0], best[1], face)

    def place(self, name: str) -> Place:
        """The place called ``name``; UnknownNameError offering the closest names."""
        if name not in self.places:
            raise UnknownNameError("place", name, self.places)
        return self.places[name]

    # -- planning ---------------------------------------------------------------------
    def plan(self, start: tuple[float, float], goal: tuple[float, float]) -> list[tuple[float, float]] | None:
        """Waypoints from start to goal (both included) or None if unreachable."""
        if not self.free(*start):
            s = self.nearest_free(*start, max_dist=0.5)
            if s is None:
                return None
            start = s
        gi = self.cell(*goal)
        si = self.cell(*start)
        if not self.free(*goal):
            return None
        if self._cached is None:
            self._index_paths()
        if (si, gi) not in self._paths and not self._take_cached(si, gi):
            self._paths[(si, gi)] = self._search(si, gi)  # the grid never changes: a path between two cells is searched once
            self._searched += 1
        cells = self._paths[(si, gi)]
        if cells is None:
            return None
        pts = [start] + [self.centre(*c) for c in cells[1:-1]] + [goal]
        return self._shortcut(pts)

    def _moves(self) -> list[tuple[tuple[int, float], ...]]:
        """For each cell mask of allowed steps, the steps as (flat offset, cost); built once.

        Cell (i, j) is ``i * ny + j`` in the flat numbering; ``self._step_mask`` holds, per cell, a
        bit for each of :data:`STEPS` the search may take from it (the neighbour inside the grid and
        free, and for a diagonal both cells beside it free: no corner is cut)."""
        if self._move_table is None:
            nx, ny = self.nx, self.ny
            pad = np.ones((nx + 2, ny + 2), bool)
            pad[1:-1, 1:-1] = self.blocked
            free = ~pad
            mask = np.zeros((nx, ny), np.uint8)
            for k, (di, dj, _w) in enumerate(STEPS):
                ok = free[1 + di:nx + 1 + di, 1 + dj:ny + 1 + dj].copy()
                if di and dj:
                    ok &= free[1 + di:nx + 1 + di, 1:ny + 1] & free[1:nx + 1, 1 + dj:ny + 1 + dj]
                mask |= ok.astype(np.uint8) << k
            self._step_mask = mask.ravel().tolist()
            self._move_table = [tuple((di * ny + dj, w) for k, (di, dj, w) in enumerate(STEPS) if m >> k & 1)
                                for m in range(256)]
        return self._move_table

    def _search(self, si: tuple[int, int], gi: tuple[int, int]) -> list[tuple[int, int]] | None:
        """A* over the grid's cells from ``si`` to ``gi``: the cells of a shortest path, or None.

        Cells are numbered flat (``i * ny + j``, which orders them as the (i, j) pairs order), so
        the heap pops them in the same order as an A* over (i, j) tuples would, ties included."""
        table = self._moves()
        mask = self._step_mask
        ny = self.ny
        s, goal = si[0] * ny + si[1], gi[0] * ny + gi[1]
        g0, g1 = gi
        hypot, heappush, heappop, inf = math.hypot, heapq.heappush, heapq.heappop, math.inf
        g: dict[int, float] = {s: 0.0}
        came: dict[int, int] = {}
        heap = [(hypot(si[0] - g0, si[1] - g1), 0.0, s)]
        done: set[int] = set()
        while heap:
            _, gc, c = heappop(heap)
            if c == goal:
                break
            if c in done:
                continue
            done.add(c)
            for d, w in table[mask[c]]:
                n = c + d
                ng = gc + w
                if ng < g.get(n, inf):
                    g[n] = ng
                    came[n] = c
                    i, j = divmod(n, ny)
                    heappush(heap, (ng + hypot(i - g0, j - g1), ng, n))
        if goal not in g:
            return None
        cells = [goal]
        while cells[-1] != s:
            cells.append(came[cells[-1]])
        cells.reverse()
        return [divmod(c, ny) for c in cells]

    # -- the path cache ---------------------------------------------------------------
    def _path_file(self) -> Path | None:
        """This grid's file in the path cache (``bt_robot.caches``, kind ``nav``), named by a digest
        of what a search depends on: the blocked cells, the steps and this module's code; None
        when the cache is off (``BT_ROBOT_PATH_CACHE=0``) or has no folder."""
        from bt_robot.caches import folder as cache_folder

        folder = cache_folder("nav")
        if folder is None:
            return None
        h = hashlib.sha256(Path(__file__).read_bytes())
        h.update(repr((self.nx, self.ny, STEPS)).encode())
        h.update(np.packbits(self.blocked).tobytes())
        return folder / f"{h.hexdigest()}.json"

    def _valid_path(self, s: int, g: int, cells: list[int]) -> bool:
        """Whether ``cells`` (flat) go from ``s`` to ``g`` by steps the search may take: each cell
        but the last inside the grid, and the step from it one of those its mask allows (the
        steps of a path checked together)."""
        if not cells or cells[0] != s or cells[-1] != g:
            return False
        self._moves()
        mask = self._step_mask_array()
        try:
            c = np.asarray(cells, dtype=np.int64)
        except OverflowError:  # a number no cell has
            return False
        a = c[:-1]
        if a.size == 0:
            return True
        if bool(((a < 0) | (a >= mask.size)).any()):
            return False
        allowed = (mask[a][:, None] >> self._step_bits) & 1  # per step of the path, per step of STEPS: allowed from a
        taken = (c[1:] - a)[:, None] == self._step_offsets  # ... and the one taken
        return bool((allowed.astype(bool) & taken).any(axis=1).all())

    def _step_mask_array(self) -> np.ndarray:
        """``self._step_mask`` as an array, with the flat offsets and bit numbers of :data:`STEPS`."""
        if self._mask_array is None or self._mask_array.size != len(self._step_mask):
            self._mask_array = np.asarray(self._step_mask, dtype=np.int64)
            self._step_offsets = np.array([di * self.ny + dj for di, dj, _w in STEPS], dtype=np.int64)
            self._step_bits = np.arange(len(STEPS), dtype=np.int64)
        return self._mask_array

    def _index_paths(self) -> None:
        """The paths earlier runs searched in this same grid, as the path cache holds them, by
        their (start, goal) cells: each is checked, and made the grid's, when it is first asked
        for (:meth:`_take_cached`). A run asks for a few hundred of the cache's thousand or more,
        and checking them all cost a run's start-up more than the rest of its first tick."""
        self._cached = False
        path = self._path_file()
        try:
            rows = json.loads(path.read_text())["paths"] if path is not None and path.is_file() else []
        except (OSError, ValueError, KeyError, TypeError):
            return
        unread = self._unread
        for row in rows if isinstance(rows, list) else []:
            try:
                key = (int(row[0]), int(row[1]))
                cells = row[2]
            except (TypeError, ValueError, IndexError):
                continue
            unread.setdefault(key, []).append(cells)
        self._cached = True

    def _take_cached(self, si: tuple[int, int], gi: tuple[int, int]) -> bool:
        """The cache's first path from ``si`` to ``gi`` that is a path of this grid (or its word
        that there is none), made the grid's; False when the cache holds none (an entry that is not
        a path of this grid is left out, and the path searched again)."""
        ny = self.ny
        s, g = si[0] * ny + si[1], gi[0] * ny + gi[1]
        for cells in self._unread.pop((s, g), ()):
            try:
                flat = None if cells is None else [int(c) for c in cells]
                if flat is not None and not self._valid_path(s, g, flat):
                    continue
            except (TypeError, ValueError, IndexError):
                continue
            self._paths[(si, gi)] = None if flat is None else [divmod(c, ny) for c in flat]
            return True
        return False

    def _read_paths(self) -> None:
        """The paths earlier runs searched in this same grid, into the grid's paths, every one
        checked now (an entry that is not a path of this grid is left out, and searched again when
        asked for); those the grid holds already are kept."""
        self._take_all()
        self._index_paths()
        self._take_all()

    def _take_all(self) -> None:
        """Every path of the cache read but not yet asked for, checked and made the grid's."""
        ny = self.ny
        for s, g in list(self._unread):
            si, gi = divmod(s, ny), divmod(g, ny)
            if (si, gi) in self._paths:
                self._unread.pop((s, g))
            else:
                self._take_cached(si, gi)

    def save_paths(self) -> None:
        """Writes the paths this grid knows (the cache's and those it searched) back to the path
        cache, when it searched any: a temporary file renamed, merged with what another process
        wrote meanwhile. A cache that cannot be written is skipped."""
        if not self._searched:
            return
        path = self._path_file()
        if path is None:
            return
        import tempfile

        self._read_paths()  # what another run added since
        ny = self.ny
        rows = [[si[0] * ny + si[1], gi[0] * ny + gi[1], None if cells is None else [i * ny + j for i, j in cells]]
                for (si, gi), cells in sorted(self._paths.items())]
        try:
            fd, tmp = tempfile.mkstemp(prefix=".paths-", dir=path.parent)
            with os.fdopen(fd, "w") as fh:
                json.dump({"paths": rows}, fh, separators=(",", ":"))
            os.replace(tmp, path)
        except OSError:
            pass
        self._searched = 0

    def _shortcut(self, pts: list[tuple[float, float]]) -> list[tuple[float, float]]:
        """The waypoints kept: from each kept one, the farthest later one the straight line
        reaches on free cells (:meth:`line_free`), else the next.

        Past the start, the points are cell centres and the goal: where a later plan's points from
        a kept one on are the same, so is the farthest one reached (a function of those points and
        the grid, which never changes), and it is read back (``_reached``: 916 of these look-ups in
        a seeded two-session run on main at 9b1a11f, 530 of them different:
        docs/results/speed/s11/parts.txt)."""
        out = [pts[0]]
        if len(pts) < 2:
            return out
        i = self._farthest_reached(pts, 0)  # from the start itself, off the cells' centres: worked out
        out.append(pts[i])
        reached = self._reached
        while i < len(pts) - 1:
            key = tuple(pts[i:])
            step = reached.get(key)
            if step is None:
                step = self._farthest_reached(pts, i) - i
                if len(reached) > 20_000:
                    reached.clear()
                reached[key] = step
            i += step
            out.append(pts[i])
        return out

    def _farthest_reached(self, pts: list[tuple[float, float]], i: int, chunk: int = 128) -> int:
        """The largest ``j > i + 1`` with ``line_free(pts[i], pts[j])``, else ``i + 1``; the lines
        are tried from the farthest back, ``chunk`` of them sampled together (each as
        :meth:`line_free` samples it)."""
        a = pts[i]
        half = self.res * 0.5
        for top in range(len(pts) - 1, i + 1, -chunk):
            js = range(top, max(i + 1, top - chunk), -1)
            ns = np.array([max(2, int(math.hypot(pts[j][0] - a[0], pts[j][1] - a[1]) / half) + 1) for j in js])
            starts = np.concatenate(([0], np.cumsum(ns)[:-1]))
            # each line's np.linspace(0, 1, n), all at once: k * (1 / (n - 1)), its last sample 1.0
            t = (np.arange(int(ns.sum())) - np.repeat(starts, ns)) * np.repeat(1.0 / (ns - 1), ns)
            t[starts + ns - 1] = 1.0
            bx = np.repeat(np.array([pts[j][0] for j in js], dtype=float), ns)
            by = np.repeat(np.array([pts[j][1] for j in js], dtype=float), ns)
            ci = ((a[0] + (bx - a[0]) * t - self.x0) / self.res).astype(np.int64)
            cj = ((a[1] + (by - a[1]) * t - self.y0) / self.res).astype(np.int64)
            outside = (ci < 0) | (cj < 0) | (ci >= self.nx) | (cj >= self.ny)
            bad = outside | self.blocked[np.clip(ci, 0, self.nx - 1), np.clip(cj, 0, self.ny - 1)]
            blocked_line = np.logical_or.reduceat(bad, starts)
            for j, hit in zip(js, blocked_line.tolist()):
                if not hit:
                    return j
        return i + 1
