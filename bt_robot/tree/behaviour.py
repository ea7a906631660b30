"""The base of the robot's behaviours: :class:`RobotBehaviour`."""

from __future__ import annotations

import py_trees
from py_trees.common import Access

from bt_robot.tree.context import RobotContext


class RobotBehaviour(py_trees.behaviour.Behaviour):
    """A behaviour with the robot's context and a blackboard client in the tree's namespace."""

    def __init__(self, name: str, ctx: RobotContext, reads: tuple[str, ...] = (), writes: tuple[str, ...] = ()):
        super().__init__(name)
        self.ctx = ctx
        self.bb = self.attach_blackboard_client(name=name, namespace=ctx.namespace)
        for key in reads:
            self.bb.register_key(key=key, access=Access.READ)
        for key in writes:
            self.bb.register_key(key=key, access=Access.WRITE)
