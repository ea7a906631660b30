"""The nav grid's blocked cells: each obstacle over the whole grid (main) against a window around it
(this branch, NavGrid as it is), 5 builds each of the shipped scenes, the same cells."""
import time, statistics
import numpy as np
from bt_robot.world.scene import load_scene
from bt_robot.world.nav import NavGrid
for sc in ("default", "small", "changing"):
    spec = load_scene(f"scenes/{sc}.yaml")
    win, whole = [], []
    for _ in range(5):
        t = time.perf_counter(); g = NavGrid(spec, 0.3, make_places=False); win.append(time.perf_counter() - t)
        t = time.perf_counter()
        inside = np.zeros_like(g.blocked)
        for r in spec.rooms:
            inside |= (g.cx >= r.rect[0]) & (g.cx <= r.rect[2]) & (g.cy >= r.rect[1]) & (g.cy <= r.rect[3])
        full = ~inside
        for b in g.obstacles:
            full |= g._near_box(b, 0.3)
        whole.append(time.perf_counter() - t)
    print(f"{sc}: grid {g.nx}x{g.ny}, {len(g.obstacles)} obstacles; NavGrid (windows) median {1e3*statistics.median(win):.1f} ms, "
          f"the blocked grid the whole-grid way median {1e3*statistics.median(whole):.1f} ms; the same cells: {np.array_equal(full, g.blocked)}")
