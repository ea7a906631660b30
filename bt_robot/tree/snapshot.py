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


def snapshot(tree: py_trees.trees.BehaviourTree, bb, tick: int, tick_hz: float, tick_ms: float) -> TreeSnapshot:
    """Nodes in pre-order (a parent before its children), ``depth`` from the root (0), ``tip`` the
    tip's name (its id is the node whose name it is, listed in ``nodes``)."""
    nodes = [
        TreeNode(str(n.id), n.name, type(n).__name__, n.status.value, str(p.id) if p is not None else None, d)
        for n, p, d in _preorder(tree.root)
    ]
    tip = tree.tip()
    board = {}
    if bb is not None:
        for k in bb.remappings:
            short = k.lstrip("/").split("/")[-1]
            board[short] = _value(getattr(bb, short, None))
    return TreeSnapshot(tick, tick_hz, tip.name if tip else None, tuple(nodes), board, tick_ms)


def to_json(s: TreeSnapshot) -> str:
    """One snapshot as a line of JSON (tree.jsonl)."""
    return json.dumps({
        "tick": s.tick, "tick_hz": round(s.tick_hz, 2), "tip": s.tip, "tick_ms": round(s.tick_ms, 4),
        "nodes": [n.__dict__ for n in s.nodes], "blackboard": s.blackboard,
    })
