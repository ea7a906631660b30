"""The base of the robot's behaviours: :class:`RobotBehaviour`."""

from __future__ import annotations

import typing

import py_trees
from py_trees.common import Access, Status
from typing_extensions import override

from bt_robot.tree.board import attach_client
from bt_robot.tree.context import RobotContext

STATUSES = tuple(Status)
"""py_trees' statuses, listed once (py_trees' ``tick`` lists them at every tick of every leaf)."""


DEBUG_BELOW = py_trees.logging.Level.INFO
"""py_trees' logger prints debug lines while ``py_trees.logging.level`` is below this (read at each
line, inline: a call would cost more than the check)."""


class RobotBehaviour(py_trees.behaviour.Behaviour):
    """A behaviour with the robot's context and a blackboard client in the tree's namespace.

    Its :meth:`tick` and :meth:`stop` do what py_trees' do, in the same order, but format their
    debug lines only when py_trees' logger prints them (py_trees formats them at every tick and
    stop, its statuses through ``Enum.__format__``): the tree's statuses, calls and debug output
    are the same, a tick costs less."""

    def __init__(self, name: str, ctx: RobotContext, reads: tuple[str, ...] = (), writes: tuple[str, ...] = ()):
        super().__init__(name)
        self.ctx = ctx
        self.bb = attach_client(self, name, ctx.namespace)  # py_trees' client, its plain keys' names worked out once
        for key in reads:
            self.bb.register_key(key=key, access=Access.READ)
        for key in writes:
            self.bb.register_key(key=key, access=Access.WRITE)

    @override
    def tick(self) -> typing.Iterator[py_trees.behaviour.Behaviour]:
        """py_trees' ``Behaviour.tick``: :meth:`tick_now`, then yields itself."""
        self.tick_now()
        yield self

    def tick_now(self) -> None:
        """The tick itself, as py_trees' ``Behaviour.tick`` does it: initialise unless running,
        update, stop unless running (bt_robot.tree.ticking ticks by this when nothing visits)."""
        if py_trees.logging.level < DEBUG_BELOW:  # py_trees prints debug lines
            self.logger.debug(f"{self.__class__.__name__}.tick()")
        if self.status != Status.RUNNING:
            self.initialise()
        new_status = self.update()
        if new_status not in STATUSES:
            self.logger.error(f"A behaviour returned an invalid status, setting to INVALID [{new_status}][{self.name}]")
            new_status = Status.INVALID
        if new_status != Status.RUNNING:
            self.stop(new_status)
        self.status = new_status

    @override
    def stop(self, new_status: Status) -> None:
        """py_trees' ``Behaviour.stop``: terminate, take ``new_status``, a fresh iterator."""
        if py_trees.logging.level < DEBUG_BELOW:  # py_trees prints debug lines
            change = f"{self.status}->{new_status}" if self.status != new_status else f"{new_status}"
            self.logger.debug(f"{self.__class__.__name__}.stop({change})")
        self.terminate(new_status)
        self.status = new_status
        self.iterator = self.tick()
