"""py_trees' sequence and selector, with their stop's debug line formatted only when it is printed.

py_trees' ``Sequence.stop`` and ``Selector.stop`` format ``"<kind>.stop()[<status>-><status>]"``
at every stop (two ``Enum.__format__`` calls), though py_trees' logger prints it only at its
DEBUG level; a tick of the robot's tree stops two or three sequences. These subclasses keep the
class names (the tree's snapshots record them as the kinds) and everything else of py_trees'.
"""

from __future__ import annotations

import py_trees
from py_trees.common import Status
from typing_extensions import override

from bt_robot.tree.behaviour import debugging


class Sequence(py_trees.composites.Sequence):
    """py_trees' sequence (with or without memory)."""

    @override
    def stop(self, new_status: Status = Status.INVALID) -> None:
        """py_trees' ``Sequence.stop``: the composite's stop, its debug line only when printed."""
        if debugging():
            self.logger.debug(f"{self.__class__.__name__}.stop()[{self.status}->{new_status}]")
        py_trees.composites.Composite.stop(self, new_status)


class Selector(py_trees.composites.Selector):
    """py_trees' selector (with or without memory)."""

    @override
    def stop(self, new_status: Status = Status.INVALID) -> None:
        """py_trees' ``Selector.stop``: the composite's stop, its debug line only when printed."""
        if debugging():
            self.logger.debug(f"{self.__class__.__name__}.stop()[{self.status}->{new_status}]")
        py_trees.composites.Composite.stop(self, new_status)
