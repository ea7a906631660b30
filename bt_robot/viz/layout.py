"""A force-directed layout of the knowledge graph, in numpy, run off the tick thread.

ForceAtlas2 style (Jacomy et al. 2014): every pair of nodes repels with
``(deg_i + 1)(deg_j + 1) / d``, so hubs (rooms, common states) push each other apart and the
household graph's dense core opens up; every edge pulls linearly with its length; a gravity
proportional to ``deg + 1`` keeps components on screen; a cooling "temperature" caps how far
a node moves per step, relative to the layout's extent. Positions are kept per entity key, so
when facts arrive the old nodes stay where the reader last saw them and new nodes start
next to their neighbours.

For large graphs the all-pairs repulsion is computed against a random sample of nodes
(``max_pairs``), which keeps a step cheap at a few thousand entities.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterable

import numpy as np


class ForceLayout:
    """Incremental 2D layout; ``positions()`` is safe to call from another thread."""

    def __init__(self, k: float = 1.0, seed: int = 0, max_pairs: int = 600) -> None:
        self.k = k
        self.max_pairs = max_pairs
        self._rng = np.random.default_rng(seed)
        self._lock = threading.Lock()
        self._keys: list[str] = []
        self._index: dict[str, int] = {}
        self._pos = np.zeros((0, 2))
        self._edges = np.zeros((0, 2), dtype=np.int64)
        self._temperature = 0.0
        self._deg = np.zeros(0)
        self.version = 0  # bumps whenever positions change

    # ---- structure -------------------------------------------------------------------------------
    def set_graph(self, keys: Iterable[str], edges: Iterable[tuple[str, str]]) -> None:
        """New node set and edge list; keeps the positions of nodes seen before."""
        keys = list(dict.fromkeys(keys))
        edge_list = [(h, t) for h, t in edges if h != t]
        with self._lock:
            old = {k: self._pos[i] for k, i in self._index.items()}
        index = {k: i for i, k in enumerate(keys)}
        pos = np.zeros((len(keys), 2))
        placed = np.zeros(len(keys), dtype=bool)
        for k, i in index.items():
            if k in old:
                pos[i] = old[k]
                placed[i] = True
        # unplaced nodes: next to an already placed neighbour, else on a ring around the centre
        neighbours: dict[int, list[int]] = {}
        for h, t in edge_list:
            if h in index and t in index:
                neighbours.setdefault(index[h], []).append(index[t])
                neighbours.setdefault(index[t], []).append(index[h])
        spread = self.k * max(1.0, np.sqrt(len(keys))) * 0.5
        for i in map(int, np.flatnonzero(~placed)):
            near = [j for j in neighbours.get(i, []) if placed[j]]
            if near:
                pos[i] = pos[near].mean(axis=0) + self._rng.normal(scale=0.3 * self.k, size=2)
            else:
                angle = self._rng.uniform(0, 2 * np.pi)
                pos[i] = spread * self._rng.uniform(0.3, 1.0) * np.array([np.cos(angle), np.sin(angle)])
            placed[i] = True
        edge_idx = np.array(
            [(index[h], index[t]) for h, t in edge_list if h in index and t in index], dtype=np.int64
        ).reshape(-1, 2)
        new_share = 1.0 - (len(old.keys() & index.keys()) / max(1, len(index)))
        with self._lock:
            self._keys = keys
            self._index = index
            self._pos = pos
            self._edges = edge_idx
            # reheat: a lot for a fresh graph, a little when a few facts were added
            self._deg = np.bincount(edge_idx.ravel(), minlength=len(keys)).astype(float) + 1.0
            self._temperature = max(self._temperature, 0.02 + 0.1 * new_share)
            self.version += 1

    # ---- simulation ------------------------------------------------------------------------------
    @property
    def settled(self) -> bool:
        """Whether the layout has cooled down (its steps no longer move the nodes much)."""
        return self._temperature < 0.002

    def step(self, iterations: int = 1) -> float:
        """Runs ``iterations`` steps; returns the mean displacement of the last one."""
        moved = 0.0
        for _ in range(iterations):
            with self._lock:
                pos = self._pos.copy()
                edges = self._edges
                deg = self._deg
                temp = self._temperature
            n = len(pos)
            if n < 2 or temp <= 0:
                return 0.0
            disp = self._forces(pos, edges, deg)
            length = np.linalg.norm(disp, axis=1, keepdims=True)
            cap = temp * (float(np.ptp(pos, axis=0).max()) + self.k)
            capped = disp / np.maximum(length, 1e-9) * np.minimum(length, cap)
            with self._lock:
                if self._pos.shape != pos.shape:  # structure changed meanwhile: drop this step
                    continue
                self._pos = pos + capped
                self._temperature = temp * 0.985
                self.version += 1
            moved = float(np.mean(np.minimum(length, cap)))
        return moved

    def _forces(self, pos: np.ndarray, edges: np.ndarray, deg: np.ndarray) -> np.ndarray:
        n = len(pos)
        if n <= self.max_pairs:
            others, odeg, weight = pos, deg, 1.0
        else:
            sample = self._rng.choice(n, size=self.max_pairs, replace=False)
            others, odeg, weight = pos[sample], deg[sample], n / self.max_pairs
        delta = pos[:, None, :] - others[None, :, :]  # n x m x 2
        d2 = np.einsum("ijk,ijk->ij", delta, delta) + 1e-3 * self.k
        strength = (self.k * self.k) * deg[:, None] * odeg[None, :] / d2  # (deg_i+1)(deg_j+1)/d along the unit vector
        disp = weight * np.einsum("ijk,ij->ik", delta, strength)
        if len(edges):
            h, t = edges[:, 0], edges[:, 1]
            pull = pos[h] - pos[t]  # linear attraction
            np.add.at(disp, h, -pull)
            np.add.at(disp, t, pull)
        disp -= 0.02 * deg[:, None] * pos  # gravity towards the centre
        return disp

    def run(self, max_iterations: int = 500) -> int:
        """Steps until settled (or ``max_iterations``); returns the number of steps."""
        for i in range(max_iterations):
            if self.settled:
                return i
            self.step()
        return max_iterations

    # ---- readers ---------------------------------------------------------------------------------
    def positions(self) -> tuple[list[str], np.ndarray]:
        """(keys, n x 2 positions), centred on the origin."""
        with self._lock:
            keys, pos = list(self._keys), self._pos.copy()
        if len(pos):
            pos -= pos.mean(axis=0)
        return keys, pos


class LayoutThread:
    """Runs a :class:`ForceLayout` in a daemon thread until stopped."""

    def __init__(self, layout: ForceLayout, steps_per_wake: int = 5) -> None:
        self.layout = layout
        self.steps_per_wake = steps_per_wake
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="viz-layout", daemon=True)

    def start(self) -> None:
        """Starts the layout's thread."""
        self._thread.start()

    def set_graph(self, keys: Iterable[str], edges: Iterable[tuple[str, str]]) -> None:
        """A new graph to lay out (nodes seen before keep their positions); wakes the thread."""
        self.layout.set_graph(keys, edges)
        self._wake.set()

    def _loop(self) -> None:
        while not self._stop.is_set():
            if self.layout.settled:
                self._wake.wait(0.5)
                self._wake.clear()
                continue
            t0 = time.perf_counter()
            self.layout.step(self.steps_per_wake)
            # rest as long as the steps took: at most half a core, and the GIL is left to the others
            self._stop.wait(max(0.01, time.perf_counter() - t0))

    def stop(self) -> None:
        """Stops the layout's thread."""
        self._stop.set()
        self._wake.set()
        self._thread.join(timeout=2)
