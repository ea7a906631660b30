"""From the published facts to the arrays the graph panel draws (no viser here).

One :class:`GraphArrays` holds everything for one refresh: node positions, colours and
sizes (one batched-mesh call), the held facts' edges as one ``(M, 2, 3)`` segment array with
per-end colours (one line-segments call), the answers the robot does not hold (doubted,
retracted) as dashes in a second segment array, the few nodes that get a text label, and
the labels of the facts people gave (the robot's belief and who said it).

:func:`drawn_facts` is what the panel opens with: the facts people gave and their neighbours
(the prior and predicted facts that touch their nodes); the whole prior behind its toggle.
"""

from __future__ import annotations

import hashlib
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from bt_robot.live import GraphFact
from bt_robot.viz.colors import dashed_colors, edge_colors, kind_color, kind_suffix

DASHES = 7  # dashes per edge of an answer the robot does not hold


@dataclass(frozen=True)
class GraphArrays:
    """The drawn graph as arrays: node positions, scales and colours, edge segments, labels."""

    keys: tuple[str, ...]
    positions: np.ndarray  # N x 3 float32
    node_colors: np.ndarray  # N x 3 uint8
    node_scales: np.ndarray  # N float32
    new_nodes: np.ndarray  # indices of nodes touched by a new fact
    segments: np.ndarray  # M x 2 x 3 float32
    segment_colors: np.ndarray  # M x 2 x 3 uint8
    label_keys: tuple[str, ...]
    dashed: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 3), dtype=np.float32))  # (D * DASHES) x 2 x 3
    dashed_colors: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 3), dtype=np.uint8))
    fact_labels: tuple[tuple[str, str, tuple[float, float, float]], ...] = ()  # (id, text, position)


def is_held(f: GraphFact) -> bool:
    """Whether ``f`` is a fact the robot holds (not a doubted answer, not a retracted fact)."""
    return f.status == "held"


def people_facts(facts: list[GraphFact]) -> list[GraphFact]:
    """The facts people gave, held or not, and any fact the robot does not hold."""
    return [f for f in facts if f.from_people or not is_held(f)]


def drawn_facts(facts: list[GraphFact], show_prior: bool = False, show_predicted: bool = True,
                per_node: int = 6) -> list[GraphFact]:
    """The facts the panel draws. ``show_prior``: all of them. Otherwise (the panel opens so)
    the facts people gave and their neighbours: at each of their nodes, up to ``per_node`` of the
    other facts there (those linking two such nodes first, then those of a relation people
    answered about at that node, then those whose other end is least connected: a room's
    hundreds of prior facts do not come along). ``show_predicted`` False leaves out the robot's
    guesses either way."""
    if not show_predicted:
        facts = [f for f in facts if f.source != "predicted" or not is_held(f)]
    if show_prior:
        return list(facts)
    people = people_facts(facts)
    relations: dict[str, set[str]] = {}
    for f in people:
        relations.setdefault(f.head, set()).add(f.relation)
        relations.setdefault(f.tail, set()).add(f.relation)
    deg = degrees(facts)
    around: dict[str, list[tuple[tuple, int]]] = {}
    for i, f in enumerate(facts):
        if f.from_people or not is_held(f):
            continue
        for end, other in ((f.head, f.tail), (f.tail, f.head)):
            if end in relations:
                rank = (other not in relations, f.relation not in relations[end], deg[other],
                        f.head, f.relation, f.tail)
                around.setdefault(end, []).append((rank, i))
    chosen: set[int] = set()
    for ranked in around.values():
        chosen.update(i for _, i in sorted(ranked)[:per_node])
    return [f for i, f in enumerate(facts) if f.from_people or not is_held(f) or i in chosen]


def fact_label_text(f: GraphFact) -> str | None:
    """'0.97 · Ann' for a fact people gave; '? 0.31 · Ben' when doubted, '✗ …' when retracted;
    None when the fact carries neither a belief nor a person."""
    if f.belief is None and not f.person:
        return None
    parts = [] if f.belief is None else [f"{f.belief:.2f}"]
    if f.person:
        parts.append(str(f.person))
    mark = {"doubted": "? ", "retracted": "✗ "}.get(f.status, "")
    return mark + " · ".join(parts)


def fact_id(f: GraphFact) -> str:
    """A scene-node-safe id of a fact (keys may hold any character)."""
    return hashlib.sha1(f"{f.head}\t{f.relation}\t{f.tail}".encode()).hexdigest()[:16]


def graph_structure(facts: list[GraphFact]) -> tuple[list[str], list[tuple[str, str]]]:
    """Node keys (sorted) and (head, tail) edges of the facts."""
    keys = sorted({f.head for f in facts} | {f.tail for f in facts})
    return keys, [(f.head, f.tail) for f in facts]


def degrees(facts: list[GraphFact]) -> Counter[str]:
    """How many facts touch each entity."""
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
    max_fact_labels: int = 20,
) -> GraphArrays:
    """Arrays for drawing ``facts`` with the layout's ``keys`` / ``positions_2d``.

    Facts whose ends are not (yet) in the layout are skipped; ``spacing`` scales layout
    units to metres and ``origin`` places the graph in the scene. Labels closer than
    ``label_spacing`` metres to a more important label are dropped, so they do not overlap.
    Facts the robot does not hold (doubted, retracted) become dashes, never a held edge; up to
    ``max_fact_labels`` facts people gave get a label at their edge's middle (doubted first)."""
    index = {k: i for i, k in enumerate(keys)}
    n = len(keys)
    pos = np.zeros((n, 3), dtype=np.float32)
    if n:
        pos[:, :2] = positions_2d[:, :2] * spacing
    pos += np.asarray(origin, dtype=np.float32)
    deg = degrees(facts)
    node_colors = np.array([kind_color(k) for k in keys], dtype=np.uint8).reshape(n, 3)
    node_scales = node_size * (1.0 + 0.4 * np.sqrt(np.array([deg.get(k, 0) for k in keys], dtype=np.float32)))
    laid = [f for f in facts if f.head in index and f.tail in index]
    drawn = [f for f in laid if is_held(f)]
    unheld = [f for f in laid if not is_held(f)]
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
    dashed, dashed_cols = _dashes(unheld, index, pos)
    new_keys = {f.head for f in laid if f.new} | {f.tail for f in laid if f.new}
    new_nodes = np.array(sorted(index[k] for k in new_keys), dtype=np.int64)
    labels = tuple(_spread_labels(
        [k for k in choose_labels(facts, max_labels * 3, selected, deg) if k in index], index, pos, max_labels,
        label_spacing, selected))
    fact_labels = _fact_labels(laid, index, pos, max_fact_labels, label_spacing * 0.6)
    return GraphArrays(tuple(keys), pos, node_colors, node_scales.astype(np.float32), new_nodes, segments, colors,
                       labels, dashed, dashed_cols, fact_labels)


def _dashes(facts: list[GraphFact], index: dict[str, int], pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each fact's edge as DASHES short segments with gaps between (one array for all)."""
    d = len(facts)
    if not d:
        return np.zeros((0, 2, 3), dtype=np.float32), np.zeros((0, 2, 3), dtype=np.uint8)
    a = pos[[index[f.head] for f in facts]]
    b = pos[[index[f.tail] for f in facts]]
    t0 = np.arange(DASHES, dtype=np.float32) / DASHES
    t1 = t0 + 0.55 / DASHES
    seg = np.empty((d, DASHES, 2, 3), dtype=np.float32)
    seg[:, :, 0] = a[:, None] + (b - a)[:, None] * t0[None, :, None]
    seg[:, :, 1] = a[:, None] + (b - a)[:, None] * t1[None, :, None]
    cols = np.empty((d, DASHES, 2, 3), dtype=np.uint8)
    for i, f in enumerate(facts):
        head, tail = dashed_colors(f.relation, f.status)
        frac = (t0 + t1)[:, None] / 2  # the colour runs from head to tail along the dashes
        cols[i, :, 0] = cols[i, :, 1] = (np.array(head) * (1 - frac) + np.array(tail) * frac).astype(np.uint8)
    return seg.reshape(-1, 2, 3), cols.reshape(-1, 2, 3)


def _fact_labels(facts: list[GraphFact], index: dict[str, int], pos: np.ndarray, max_labels: int,
                 min_dist: float) -> tuple[tuple[str, str, tuple[float, float, float]], ...]:
    order = {"doubted": 0, "retracted": 1}
    candidates = sorted((f for f in people_facts(facts) if fact_label_text(f)),
                        key=lambda f: (order.get(f.status, 2), not f.new, -(f.session), f.head, f.relation, f.tail))
    out: list[tuple[str, str, tuple[float, float, float]]] = []
    at: list[np.ndarray] = []
    for f in candidates:
        if len(out) >= max_labels:
            break
        mid = (pos[index[f.head]] + pos[index[f.tail]]) / 2
        if min_dist > 0 and at and float(np.min(np.sum((np.array(at)[:, :2] - mid[:2]) ** 2, axis=1))) < min_dist ** 2:
            continue
        at.append(mid)
        text = fact_label_text(f)
        assert text is not None
        out.append((fact_id(f), text, (float(mid[0]), float(mid[1]), float(mid[2]) + 0.05)))
    return tuple(out)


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
    """How many facts of each source, how many new, doubted and retracted."""
    counts: Counter[str] = Counter(f.source for f in facts)
    out = dict(sorted(counts.items()))
    for status in ("doubted", "retracted"):
        out[status] = sum(1 for f in facts if f.status == status)
    out["new"] = sum(1 for f in facts if f.new)
    out["entities"] = len({f.head for f in facts} | {f.tail for f in facts})
    out["facts"] = len(facts)
    return out
