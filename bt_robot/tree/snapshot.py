"""A tree's state as plain data (for the live view, logs and replays)."""

from __future__ import annotations

import json

import py_trees

from bt_robot.live import TreeNode, TreeSnapshot


def _value(v: object, limit: int = 120) -> str:
    text = repr(v)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def snapshot(tree: py_trees.trees.BehaviourTree, bb, tick: int, tick_hz: float, tick_ms: float) -> TreeSnapshot:
    nodes = []
    depth = {tree.root.id: 0}
    for node in tree.root.iterate():
        parent = node.parent.id if node.parent is not None else None
        d = depth.get(parent, -1) + 1 if parent is not None else 0
        depth[node.id] = d
        nodes.append(TreeNode(str(node.id), node.name, type(node).__name__, node.status.value, str(parent) if parent else None, d))
    tip = tree.tip()
    board = {k.lstrip("/").split("/")[-1]: _value(getattr(bb, k.lstrip("/").split("/")[-1], None)) for k in bb.remappings} if bb else {}
    return TreeSnapshot(tick, tick_hz, tip.name if tip else None, tuple(nodes), board, tick_ms)


def to_json(s: TreeSnapshot) -> str:
    return json.dumps({
        "tick": s.tick, "tick_hz": round(s.tick_hz, 2), "tip": s.tip, "tick_ms": round(s.tick_ms, 4),
        "nodes": [n.__dict__ for n in s.nodes], "blackboard": s.blackboard,
    })


def ascii_tree(tree: py_trees.trees.BehaviourTree) -> str:
    """py_trees' own rendering, with statuses."""
    return py_trees.display.unicode_tree(tree.root, show_status=True)
