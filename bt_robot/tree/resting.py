"""A tick of a tree at rest (charging or sleeping at the dock) that changes nothing but the resting leaf's.

Most of a run's ticks are spent charging at the dock (76,374 of 85,529 in a seeded two-session
run on main at 9b1a11f: docs/results/speed/s11/counts.txt). At such a tick the tree does the
same every time: the root selector ticks each branch before the running one, each of which
fails at its first leaf (no question typed, the training condition does not hold) and is left as
it was; then the running branch, a sequence with memory, resumes at its running leaf
(``ChargeUntil``, ``SleepUntilMorning``), which stays RUNNING. Every node's status, every
composite's current child and the blackboard are after the tick what they were before it; only
the resting leaf's ``update`` does anything (its feedback line, the activity it sets again).

:func:`resting` looks, after a tick of the whole tree, for that shape, and gives a
:class:`Resting` that knows which leaves the next tick would reach. :meth:`Resting.holds` asks
those leaves, without changing anything, whether they would do what they did (each first leaf
fails the same way: :meth:`~bt_robot.tree.answering.UserQuestionPending.fails_unchanged`,
:meth:`~bt_robot.tree.training.TrainingCondition.fails_unchanged`; the running leaf stays
RUNNING: ``rests()``); when they would, :meth:`Resting.tick` ticks the running leaf alone, with
the tree's pre- and post-tick handlers and its count, as :func:`bt_robot.tree.ticking.tick_tree`
would. When any of them would not (a question was typed, training is due, the battery is full,
morning came) the whole tree is ticked. ``tests/tree/test_resting.py`` ticks a tree both ways.
"""

from __future__ import annotations

import py_trees
from py_trees.blackboard import Blackboard
from py_trees.common import Status

from bt_robot.tree import composites
from bt_robot.tree.behaviour import DEBUG_BELOW, RobotBehaviour

_BEHAVIOUR = py_trees.behaviour.Behaviour
_COMPOSITE = py_trees.composites.Composite


def _plain(node: py_trees.behaviour.Behaviour, base: object) -> bool:
    """Whether ``node``'s initialise and terminate are ``base``'s (they do nothing)."""
    kind = type(node)
    return kind.initialise is getattr(base, "initialise") and kind.terminate is getattr(base, "terminate")


class Resting:
    """The leaves a tick of a resting tree reaches (see the module): the first leaf of each
    branch before the running one, which fails, and the running leaf, which rests."""

    def __init__(self, tree: py_trees.trees.BehaviourTree, failing: list, leaf: RobotBehaviour) -> None:
        self.tree = tree
        self.checks = [node.fails_unchanged for node in failing]
        self.leaf = leaf
        self.rests = leaf.rests  # type: ignore[attr-defined]

    def holds(self) -> bool:
        """Whether a tick of the whole tree now would change nothing but what the resting leaf's
        own tick changes (read only: nothing is changed by asking)."""
        if py_trees.logging.level < DEBUG_BELOW or self.tree.visitors or Blackboard.activity_stream is not None:
            return False  # a tick that prints debug lines, is visited or records blackboard access: the whole tree's
        for fails in self.checks:
            if not fails():
                return False
        return bool(self.rests())

    def tick(self) -> None:
        """The tree's tick when :meth:`holds`: its pre-tick handlers, the resting leaf's tick,
        its post-tick handlers, then ``count`` goes up."""
        tree = self.tree
        for handler in tree.pre_tick_handlers:
            handler(tree)
        self.leaf.tick_now()
        if self.leaf.status != Status.RUNNING:  # holds() said it rests: a leaf whose rests() is wrong
            raise RuntimeError(f"{self.leaf.name}: rests() held but its tick returned {self.leaf.status}")
        for handler in tree.post_tick_handlers:
            handler(tree)
        tree.count += 1


def resting(tree: py_trees.trees.BehaviourTree) -> Resting | None:
    """After a tick of ``tree``: a :class:`Resting` when the tree is at rest (see the module), else None.

    At rest means: the root is the robot's selector without memory, RUNNING, its current child
    a sequence with memory, RUNNING, whose current child is a RUNNING leaf that has ``rests()``;
    every branch before it is a sequence that FAILED at its first leaf, a leaf that has
    ``fails_unchanged()``, the others of it not ticked (INVALID); and no composite or first leaf
    on the way does anything when it is initialised or stopped."""
    root = tree.root
    if type(root) is not composites.Selector or root.memory or root.status != Status.RUNNING:
        return None
    branch = root.current_child
    if type(branch) is not composites.Sequence or not branch.memory or branch.status != Status.RUNNING:
        return None
    leaf = branch.current_child
    if not isinstance(leaf, RobotBehaviour) or leaf.status != Status.RUNNING or not hasattr(leaf, "rests"):
        return None
    if leaf.children or not _plain(root, _COMPOSITE) or not _plain(branch, _COMPOSITE):
        return None
    failing = []
    for other in root.children:
        if other is branch:
            break
        if type(other) is not composites.Sequence or other.status != Status.FAILURE or not other.children \
                or not _plain(other, _COMPOSITE):
            return None
        first, *rest = other.children
        if not isinstance(first, RobotBehaviour) or first.status != Status.FAILURE or not hasattr(first, "fails_unchanged") \
                or not _plain(first, _BEHAVIOUR) or other.current_child is not first \
                or any(node.status != Status.INVALID for node in rest):
            return None
        failing.append(first)
    return Resting(tree, failing, leaf)
