"""A tree's state as plain data (for the live view, logs and replays)."""

from __future__ import annotations

import json

import py_trees

from bt_robot.live import TreeNode, TreeSnapshot
from bt_robot.run_log import FULL_EVERY, SnapshotLines, shape_line, status_text


def _value(v: object, limit: int = 120) -> str:
    text = repr(v)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _preorder(node, parent=None, depth=0):
    yield node, parent, depth
    for child in getattr(node, "children", []):
        yield from _preorder(child, node, depth + 1)


def _board(bb) -> dict[str, str]:
    board = {}
    if bb is not None:
        for k in bb.remappings:
            short = k.lstrip("/").split("/")[-1]
            try:
                value = bb.get(short)  # the robot's client reads a plain key by its storage name (tree/board.py)
            except AttributeError:  # no access: as getattr(bb, short, None) gave
                value = None
            board[short] = _value(value)
    return board


def snapshot(tree: py_trees.trees.BehaviourTree, bb, tick: int, tick_hz: float, tick_ms: float) -> TreeSnapshot:
    """Nodes in pre-order (a parent before its children), ``depth`` from the root (0), ``tip`` the
    tip's name (its id is the node whose name it is, listed in ``nodes``)."""
    nodes = [
        TreeNode(str(n.id), n.name, type(n).__name__, n.status.value, str(p.id) if p is not None else None, d)
        for n, p, d in _preorder(tree.root)
    ]
    tip = tree.tip()
    return TreeSnapshot(tick, tick_hz, tip.name if tip else None, tuple(nodes), _board(bb), tick_ms)


def to_json(s: TreeSnapshot) -> str:
    """One snapshot as a whole line of JSON: tree.jsonl's format 1, as written before session 15
    (still read; :class:`TreeRecord` writes format 2)."""
    return json.dumps({
        "tick": s.tick, "tick_hz": round(s.tick_hz, 2), "tip": s.tip, "tick_ms": round(s.tick_ms, 4),
        "nodes": [n.__dict__ for n in s.nodes], "blackboard": s.blackboard,
    })


class TreeRecord:
    """:func:`snapshot` of one tree, its shape read once, and its tree.jsonl lines (format 2,
    :mod:`bt_robot.run_log`).

    A tree's nodes, their ids, names, kinds, parents and depths do not change while it runs (no
    behaviour of the robot's tree adds or removes children), so they are walked once and written
    once, in the shape line that :meth:`line` gives before its first snapshot line; each snapshot
    then reads only the statuses, the tip and the blackboard, and its line holds the statuses as
    one letter a node and the board's entries that changed since the line before.
    :mod:`bt_robot.viz.run_dir` reads the lines back into the snapshots ``to_json(snapshot(...))``
    gives (tick_hz rounded to 0.01, tick_ms to 0.0001, as there)."""

    def __init__(self, tree: py_trees.trees.BehaviourTree, bb, full_every: int = FULL_EVERY) -> None:
        self.tree, self.bb = tree, bb
        self._rows = [(n, str(n.id), n.name, type(n).__name__, str(p.id) if p is not None else None, d)
                      for n, p, d in _preorder(tree.root)]
        self._shape: str | None = shape_line([row[1:] for row in self._rows])  # written with the first line
        self._lines = SnapshotLines(full_every)
        self._status: dict[tuple, str | list[str]] = {}  # the statuses of every node -> their letters

    def snapshot(self, tick: int, tick_hz: float, tick_ms: float) -> TreeSnapshot:
        """What :func:`snapshot` gives for the tree now."""
        nodes = tuple(TreeNode(i, name, kind, n.status.value, parent, d) for n, i, name, kind, parent, d in self._rows)
        tip = self.tree.tip()
        return TreeSnapshot(tick, tick_hz, tip.name if tip else None, nodes, _board(self.bb), tick_ms)

    def line(self, tick: int, tick_hz: float, tick_ms: float) -> str:
        """The tree now as a tree.jsonl snapshot line, after the tree's shape line the first time
        (two lines then, joined by a newline)."""
        statuses = tuple(row[0].status for row in self._rows)
        status = self._status.get(statuses)
        if status is None:
            status = status_text(s.value for s in statuses)
            if len(self._status) < 4096:  # a run's trees take a few hundred sets
                self._status[statuses] = status
        tip = self.tree.tip()
        text = self._lines.line(tick, round(tick_hz, 2), tip.name if tip else None, round(tick_ms, 4), status,
                                _board(self.bb))
        if self._shape is not None:
            text, self._shape = self._shape + "\n" + text, None
        return text
