"""py_trees' sequence and selector, with a tick that is a plain call and lazy debug lines.

py_trees ticks a composite through a generator that yields every node ticked below it (for a
tree's visitors), and its ``stop`` formats ``"<kind>.stop()[<status>-><status>]"`` (two
``Enum.__format__`` calls) at every stop though py_trees' logger prints it only at its DEBUG
level; a tick of the robot's tree ticks four or five composites and stops two or three.

These subclasses keep py_trees' ``tick()`` generator (a tree with visitors is ticked by it) and
add :meth:`Sequence.tick_now` and :meth:`Selector.tick_now`: the same steps in the same order
(which children are ticked, stopped and remembered, the statuses taken, the debug lines), as
plain calls, for :func:`bt_robot.tree.ticking.tick_tree` when nothing visits. They keep the
class names (the tree's snapshots record them as the kinds). ``tests/tree/test_lazy_debug.py``
ticks them beside py_trees' own, node by node.
"""

from __future__ import annotations

import py_trees
from py_trees.common import Status
from typing_extensions import override

from bt_robot.tree.behaviour import DEBUG_BELOW
from bt_robot.tree.ticking import tick_node

RUNNING, SUCCESS, FAILURE, INVALID = Status.RUNNING, Status.SUCCESS, Status.FAILURE, Status.INVALID


class Sequence(py_trees.composites.Sequence):
    """py_trees' sequence (with or without memory)."""

    def tick_now(self) -> None:
        """py_trees' ``Sequence.tick`` as a plain call: the children in turn from the first (or,
        with memory, from the running one) while they succeed; the first that does not gives
        the sequence its status (a failure stops it), and without memory the ones after it are
        stopped; all succeeding, the sequence succeeds."""
        if py_trees.logging.level < DEBUG_BELOW:  # py_trees prints debug lines
            self.logger.debug(f"{self.__class__.__name__}.tick()")
        children = self.children
        index = 0
        if self.status != RUNNING:
            self.current_child = children[0] if children else None
            for child in children:
                if child.status != INVALID:
                    child.stop(INVALID)
            self.initialise()
        elif self.memory and self.current_child is not None:
            index = children.index(self.current_child)
        else:
            self.current_child = children[0] if children else None
        if not children:
            self.current_child = None
            self.stop(SUCCESS)
            return
        while index < len(children):
            child = children[index]
            tick_node(child)
            status = child.status
            if status != SUCCESS:
                if not self.memory:  # the rest of the sequence is stopped
                    for later in children[index + 1:]:
                        if later.status != INVALID:
                            later.stop(INVALID)
                if status != RUNNING:
                    self.stop(status)
                else:
                    self.status = status
                return
            if index + 1 >= len(children):
                break
            index += 1
            self.current_child = children[index]
        self.stop(SUCCESS)

    @override
    def stop(self, new_status: Status = Status.INVALID) -> None:
        """py_trees' ``Sequence.stop``: the composite's stop, its debug line only when printed."""
        if py_trees.logging.level < DEBUG_BELOW:  # py_trees prints debug lines
            self.logger.debug(f"{self.__class__.__name__}.stop()[{self.status}->{new_status}]")
        py_trees.composites.Composite.stop(self, new_status)


class Selector(py_trees.composites.Selector):
    """py_trees' selector (with or without memory)."""

    def tick_now(self) -> None:
        """py_trees' ``Selector.tick`` as a plain call: the children in turn from the first (or,
        with memory, from the remembered one, those before it stopped) until one runs or
        succeeds; that one is remembered and gives the selector its status, and when it is not
        the one remembered before, those after it are stopped; all failing, the selector fails
        and remembers the last."""
        if py_trees.logging.level < DEBUG_BELOW:  # py_trees prints debug lines
            self.logger.debug(f"{self.__class__.__name__}.tick()")
        children = self.children
        if self.status != RUNNING:
            if py_trees.logging.level < DEBUG_BELOW:  # py_trees prints debug lines
                self.logger.debug(f"{self.__class__.__name__}.tick() [!RUNNING->reset current_child]")
            self.current_child = children[0] if children else None
            self.initialise()
        if not children:
            self.current_child = None
            self.stop(FAILURE)
            return
        if self.memory:
            assert self.current_child is not None  # set above, or remembered from the last tick
            index = children.index(self.current_child)
            for child in children[:index]:
                if child.status != INVALID:
                    child.stop(INVALID)
        else:
            index = 0
        previous = self.current_child
        for child in children[index:]:
            tick_node(child)
            status = child.status
            if status == RUNNING or status == SUCCESS:
                self.current_child = child
                if previous is None or previous != child:  # an interrupt: the lower priorities stop
                    passed = False
                    for other in children:
                        if passed and other.status != INVALID:
                            other.stop(INVALID)
                        passed = passed or other == child
                if status == SUCCESS:
                    self.stop(status)
                else:
                    self.status = status
                return
        self.stop(FAILURE)
        self.current_child = children[-1]

    @override
    def stop(self, new_status: Status = Status.INVALID) -> None:
        """py_trees' ``Selector.stop``: the composite's stop, its debug line only when printed."""
        if py_trees.logging.level < DEBUG_BELOW:  # py_trees prints debug lines
            self.logger.debug(f"{self.__class__.__name__}.stop()[{self.status}->{new_status}]")
        py_trees.composites.Composite.stop(self, new_status)
