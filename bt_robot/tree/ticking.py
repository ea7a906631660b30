"""One tick of a py_trees tree without the passes its visitors would need, when it has none."""

from __future__ import annotations

from collections import deque

import py_trees


def tick_tree(tree: py_trees.trees.BehaviourTree) -> None:
    """Ticks ``tree`` once, as :meth:`py_trees.trees.BehaviourTree.tick` does: its pre-tick
    handlers, the root's tick, its post-tick handlers, then ``count`` goes up.

    ``BehaviourTree.tick`` also walks every node after the tick for its "full" visitors, even
    when it has no visitor at all (a generator step per node and tick); with no visitors that
    walk, and the per-node visitor loop, are skipped here. A tree with visitors is ticked by
    py_trees itself."""
    if tree.visitors:
        tree.tick()
        return
    for handler in tree.pre_tick_handlers:
        handler(tree)
    deque(tree.root.tick(), maxlen=0)  # runs the generator to its end
    for handler in tree.post_tick_handlers:
        handler(tree)
    tree.count += 1
