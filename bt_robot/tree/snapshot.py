"""A tree's state as plain data (for the live view, logs and replays)."""

from __future__ import annotations

import json

import py_trees

from bt_robot.live import TreeNode, TreeSnapshot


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
    """One snapshot as a line of JSON (tree.jsonl)."""
    return json.dumps({
        "tick": s.tick, "tick_hz": round(s.tick_hz, 2), "tip": s.tip, "tick_ms": round(s.tick_ms, 4),
        "nodes": [n.__dict__ for n in s.nodes], "blackboard": s.blackboard,
    })


class TreeRecord:
    """:func:`snapshot` and :func:`to_json` of one tree, its shape read once.

    A tree's nodes, their ids, names, kinds, parents and depths do not change while it runs (no
    behaviour of the robot's tree adds or removes children), so they are walked and written out
    once; each snapshot then reads only the statuses, the tip and the blackboard. :meth:`line` is
    byte for byte ``to_json(snapshot(...))``, without building the snapshot."""

    _NULL_NODES = '"nodes": null'

    def __init__(self, tree: py_trees.trees.BehaviourTree, bb) -> None:
        self.tree, self.bb = tree, bb
        self._rows = [(n, str(n.id), n.name, type(n).__name__, str(p.id) if p is not None else None, d)
                      for n, p, d in _preorder(tree.root)]
        # each node's JSON object, split around its status, as json.dumps writes the TreeNode's __dict__
        self._json = [('{"id": %s, "name": %s, "kind": %s, "status": ' % (json.dumps(i), json.dumps(name), json.dumps(kind)),
                       ', "parent": %s, "depth": %s}' % (json.dumps(parent), json.dumps(depth)))
                      for _n, i, name, kind, parent, depth in self._rows]
        self._status_json: dict[str, str] = {}
        self._nodes_json: dict[tuple, str] = {}  # the statuses of every node -> the nodes' JSON

    def snapshot(self, tick: int, tick_hz: float, tick_ms: float) -> TreeSnapshot:
        """What :func:`snapshot` gives for the tree now."""
        nodes = tuple(TreeNode(i, name, kind, n.status.value, parent, d) for n, i, name, kind, parent, d in self._rows)
        tip = self.tree.tip()
        return TreeSnapshot(tick, tick_hz, tip.name if tip else None, nodes, _board(self.bb), tick_ms)

    def line(self, tick: int, tick_hz: float, tick_ms: float) -> str:
        """``to_json(snapshot(tree, bb, tick, tick_hz, tick_ms))`` for the tree now."""
        statuses = tuple(row[0].status for row in self._rows)
        nodes = self._nodes_json.get(statuses)  # the nodes' JSON for this set of statuses, joined once
        if nodes is None:
            sj = self._status_json
            parts = []
            for status, (head, tail) in zip(statuses, self._json):
                v = status.value
                s = sj.get(v)
                if s is None:
                    s = sj[v] = json.dumps(v)
                parts.append(head + s + tail)
            nodes = ", ".join(parts)
            if len(self._nodes_json) < 4096:  # a run's trees take a few hundred sets
                self._nodes_json[statuses] = nodes
        tip = self.tree.tip()
        text = json.dumps({
            "tick": tick, "tick_hz": round(tick_hz, 2), "tip": tip.name if tip else None, "tick_ms": round(tick_ms, 4),
            "nodes": None, "blackboard": _board(self.bb),
        })
        # the first '"nodes": null' is the key's: one inside a string before it would be escaped (\")
        return text.replace(self._NULL_NODES, '"nodes": [' + nodes + "]", 1)
