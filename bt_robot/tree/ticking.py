"""One tick of a py_trees tree without the passes its visitors would need, when it has none.

py_trees ticks a tree through generators: every node's ``tick()`` yields each node below it and
then itself, so that ``BehaviourTree.tick`` can hand every ticked node to its visitors. With no
visitor nothing reads those yields. A node that has ``tick_now()`` (the robot's behaviours,
:class:`bt_robot.tree.behaviour.RobotBehaviour`, and its sequences and selectors,
:mod:`bt_robot.tree.composites`) is then ticked by a plain call that does what its ``tick()``
does, in the same order, without the generators; any other node (py_trees' decorators) by its
own ``tick()``, run to its end.
"""

from __future__ import annotations

from collections import deque

import py_trees


def tick_node(node: py_trees.behaviour.Behaviour) -> None:
    """Ticks ``node`` (and what it ticks below it) once, as running ``node.tick()`` to its end does."""
    now = getattr(node, "tick_now", None)
    if now is not None:
        now()
    else:
        deque(node.tick(), maxlen=0)  # runs the generator to its end


def tick_tree(tree: py_trees.trees.BehaviourTree) -> None:
    """Ticks ``tree`` once, as :meth:`py_trees.trees.BehaviourTree.tick` does: its pre-tick
    handlers, the root's tick, its post-tick handlers, then ``count`` goes up.

    ``BehaviourTree.tick`` also walks every node after the tick for its "full" visitors, even
    when it has no visitor at all (a generator step per node and tick); with no visitors that
    walk and the per-node visitor loop are skipped here, and the root is ticked by
    :func:`tick_node`. A tree with visitors is ticked by py_trees itself."""
    if tree.visitors:
        tree.tick()
        return
    for handler in tree.pre_tick_handlers:
        handler(tree)
    tick_node(tree.root)
    for handler in tree.post_tick_handlers:
        handler(tree)
    tree.count += 1
