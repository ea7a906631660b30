"""From the published facts to the arrays the graph panel draws (no viser here).

One :class:`GraphArrays` holds everything for one refresh: node positions, colours and
sizes (one batched-mesh call), all edges as one ``(M, 2, 3)`` segment array with per-end
colours (one line-segments call), and the few nodes that get a text label.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

from bt_robot.live import GraphFact
from bt_robot.viz.colors import edge_colors, kind_color, kind_suffix


@dataclass(frozen=True)
class GraphArrays:
    keys: tuple[str, ...]
    positions: np.ndarray  # N x 3 float32
    node_colors: np.ndarray  # N x 3 uint8
    node_scales: np.ndarray  # N float32
    new_nodes: np.ndarray  # indices of nodes touched by a new fact
    segments: np.ndarray  # M x 2 x 3 float32
    segment_colors: np.ndarray  # M x 2 x 3 uint8
    label_keys: tuple[str, ...]


def graph_structure(facts: list[GraphFact]) -> tuple[list[str], list[tuple[str, str]]]:
    """Node keys (sorted) and (head, tail) edges of the facts."""
    keys = sorted({f.head for f in facts} | {f.tail for f in facts})
    return keys, [(f.head, f.tail) for f in facts]


def degrees(facts: list[GraphFact]) -> Counter[str]:
    deg: Counter[str] = Counter()
    for f in facts:
        deg[f.head] += 1
        deg[f.tail] += 1
    return deg


def choose_labels(facts: list[GraphFact], max_labels: int = 30, selected: str | None = None,
                  deg: Counter[str] | None = None) -> list[str]:
    """The nodes that matter: rooms, nodes touched by new facts, the selected node, then the
    best connected ones, up to ``max_labels``."""
    deg = degrees(facts) if deg is None else deg
    chosen: dict[str, None] = {}
    if selected and selected in deg:
        chosen[selected] = None
    for key in sorted(deg):
        if kind_suffix(key) == "r":
            chosen[key] = None
    for f in facts:
        if f.new:
            chosen[f.head] = None
            chosen[f.tail] = None
    for key, _ in sorted(deg.items(), key=lambda kv: (-kv[1], kv[0])):
        if len(chosen) >= max_labels:
            break
        chosen[key] = None
    return list(chosen)[: max(max_labels, 1 if selected else 0)]


def build_arrays(
    facts: list[GraphFact],
    keys: list[str],
    positions_2d: np.ndarray,
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
    spacing: float = 1.0,
    max_labels: int = 30,
    selected: str | None = None,
    label_spacing: float = 0.0,
    node_size: float = 0.08,
) -> GraphArrays:
    """Arrays for drawing ``facts`` with the layout's ``keys`` / ``positions_2d``.

    Facts whose ends are not (yet) in the layout are skipped; ``spacing`` scales layout
    units to metres and ``origin`` places the graph in the scene. Labels closer than
    ``label_spacing`` metres to a more important label are dropped, so they do not overlap."""
    index = {k: i for i, k in enumerate(keys)}
    n = len(keys)
    pos = np.zeros((n, 3), dtype=np.float32)
    if n:
        pos[:, :2] = positions_2d[:, :2] * spacing
    pos += np.asarray(origin, dtype=np.float32)
    deg = degrees(facts)
    node_colors = np.array([kind_color(k) for k in keys], dtype=np.uint8).reshape(n, 3)
    node_scales = node_size * (1.0 + 0.4 * np.sqrt(np.array([deg.get(k, 0) for k in keys], dtype=np.float32)))
    drawn = [f for f in facts if f.head in index and f.tail in index]
    m = len(drawn)
    segments = np.zeros((m, 2, 3), dtype=np.float32)
    colors = np.zeros((m, 2, 3), dtype=np.uint8)
    if m:
        heads = np.fromiter((index[f.head] for f in drawn), dtype=np.int64, count=m)
        tails = np.fromiter((index[f.tail] for f in drawn), dtype=np.int64, count=m)
        segments[:, 0] = pos[heads]
        segments[:, 1] = pos[tails]
        styles: dict[tuple[str, str, bool], int] = {}
        codes = np.fromiter((styles.setdefault((f.relation, f.source, f.new), len(styles)) for f in drawn),
                            dtype=np.int64, count=m)
        table = np.array([edge_colors(*style) for style in styles], dtype=np.uint8).reshape(-1, 2, 3)
        colors = table[codes]
    new_keys = {f.head for f in drawn if f.new} | {f.tail for f in drawn if f.new}
    new_nodes = np.array(sorted(index[k] for k in new_keys), dtype=np.int64)
    labels = tuple(_spread_labels(
        [k for k in choose_labels(facts, max_labels * 3, selected, deg) if k in index], index, pos, max_labels,
        label_spacing, selected))
    return GraphArrays(tuple(keys), pos, node_colors, node_scales.astype(np.float32), new_nodes, segments, colors, labels)


def _spread_labels(candidates: list[str], index: dict[str, int], pos: np.ndarray, max_labels: int,
                   min_dist: float, selected: str | None) -> list[str]:
    chosen: list[str] = []
    at = np.zeros((max(1, max_labels), 2))
    for key in candidates:
        if len(chosen) >= max_labels:
            break
        p = pos[index[key], :2]
        if key != selected and min_dist > 0 and chosen:
            d2 = np.sum((at[: len(chosen)] - p) ** 2, axis=1)
            if float(d2.min()) < min_dist * min_dist:
                continue
        at[len(chosen)] = p
        chosen.append(key)
    return chosen


def facts_about(facts: list[GraphFact], key: str) -> list[GraphFact]:
    """Facts with ``key`` as head or tail, head facts first."""
    heads = sorted((f for f in facts if f.head == key), key=lambda f: (f.relation, f.tail))
    tails = sorted((f for f in facts if f.tail == key and f.head != key), key=lambda f: (f.relation, f.head))
    return heads + tails


def graph_counts(facts: list[GraphFact]) -> dict[str, int]:
    """How many facts of each source, and how many new."""
    counts: Counter[str] = Counter(f.source for f in facts)
    out = dict(sorted(counts.items()))
    out["new"] = sum(1 for f in facts if f.new)
    out["entities"] = len({f.head for f in facts} | {f.tail for f in facts})
    out["facts"] = len(facts)
    return out
