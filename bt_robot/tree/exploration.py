"""Behaviours that move and look: go to the next place, look around, go to the dock, rest."""

from __future__ import annotations

from py_trees.common import Status
from typing_extensions import override

from bt_robot.tree import context as K
from bt_robot.tree.behaviour import RobotBehaviour
from bt_robot.tree.context import RobotContext


class GoToNextPlace(RobotBehaviour):
    """Drives to the next place of a seeded tour of the apartment; RUNNING while driving."""

    def __init__(self, ctx: RobotContext, name: str = "GoToNextPlace"):
        super().__init__(name, ctx, writes=(K.PLACE, K.ACTIVITY))
        self._tour: list[str] = []
        self.unreachable: set[str] = set()

    @override
    def initialise(self) -> None:
        from bt_robot.errors import UserError

        if not self._tour:
            places = [p for p in self.ctx.world.places() if p != "dock" and p not in self.unreachable]
            self.ctx.rng.shuffle(places)
            self._tour = places
        self._target = self._tour.pop(0) if self._tour else None
        self._failed = self._target is None
        if self._target is not None:
            try:
                self.ctx.world.start_navigation(self._target)
            except UserError as exc:  # no path from here: skip that place from now on
                self.unreachable.add(self._target)
                self.ctx.log(f"navigation: {exc}; skipping {self._target}")
                self._failed = True
        self.bb.set(K.PLACE, self._target)
        self.bb.set(K.ACTIVITY, "exploring")

    @override
    def update(self) -> Status:
        if self._failed:
            self.feedback_message = f"cannot reach {self._target}"
            return Status.FAILURE
        if self.ctx.world.navigating:
            self.feedback_message = f"driving to {self._target}"
            return Status.RUNNING
        self.feedback_message = f"at {self._target}"
        return Status.SUCCESS


class LookAround(RobotBehaviour):
    """Looks with the head camera and queues the confident detections, one per instance."""

    def __init__(self, ctx: RobotContext, name: str = "LookAround"):
        super().__init__(name, ctx, writes=(K.DETECTIONS,))

    @override
    def update(self) -> Status:
        dets = self.ctx.world.look()
        if self.ctx.live is not None:
            self.ctx.live.publish_frame(self.ctx.world.last_frame(), [
                {"label": d.label, "instance": d.instance, "bbox": d.bbox, "confidence": d.confidence} for d in dets
            ])
        seen: set[str] = set()
        keep = []
        for d in sorted(dets, key=lambda d: -d.confidence):
            ident = d.instance or d.label
            if d.confidence < self.ctx.config.min_confidence or ident in seen:
                continue
            seen.add(ident)
            keep.append(d)
        self.ctx.count("looks")
        self.ctx.count("detections", len(keep))
        self.bb.set(K.DETECTIONS, keep)
        self.feedback_message = f"{len(keep)} detections"
        return Status.SUCCESS


class GoToDock(RobotBehaviour):
    """Drives to the docking station; SUCCESS once docked."""

    def __init__(self, ctx: RobotContext, name: str = "GoToDock"):
        super().__init__(name, ctx, writes=(K.PLACE, K.ACTIVITY))

    @override
    def initialise(self) -> None:
        if not self.ctx.world.at_dock():
            self.ctx.world.start_navigation("dock")
        self.bb.set(K.PLACE, "dock")
        self.bb.set(K.ACTIVITY, "docking")

    @override
    def update(self) -> Status:
        if self.ctx.world.navigating or not self.ctx.world.at_dock():
            if not self.ctx.world.navigating:  # pushed off the path: plan again
                self.ctx.world.start_navigation("dock")
            return Status.RUNNING
        return Status.SUCCESS


class ChargeUntil(RobotBehaviour):
    """Stays at the dock until the battery is above ``level``."""

    def __init__(self, ctx: RobotContext, level: float, name: str = "ChargeUntil"):
        super().__init__(name, ctx, writes=(K.ACTIVITY,))
        self.level = level

    @override
    def update(self) -> Status:
        if self.ctx.world.battery.level >= self.level:
            return Status.SUCCESS
        self.bb.set(K.ACTIVITY, "charging")
        self.feedback_message = f"battery {self.ctx.world.battery.level:.0%}"
        return Status.RUNNING

    def rests(self) -> bool:
        """Whether :meth:`update` would now return RUNNING, changing nothing but its feedback line
        (the activity it sets is "charging" already): bt_robot.tree.resting."""
        return self.ctx.world.battery.level < self.level and self.bb.get(K.ACTIVITY) == "charging"


class SleepUntilMorning(RobotBehaviour):
    """Rests (at the dock) while it is night."""

    def __init__(self, ctx: RobotContext, name: str = "SleepUntilMorning"):
        super().__init__(name, ctx, writes=(K.ACTIVITY, K.TRAINED_THIS_NIGHT))

    @override
    def update(self) -> Status:
        if self.ctx.world.clock.is_night():
            self.bb.set(K.ACTIVITY, "sleeping")
            return Status.RUNNING
        self.bb.set(K.TRAINED_THIS_NIGHT, False)
        return Status.SUCCESS

    def rests(self) -> bool:
        """Whether :meth:`update` would now return RUNNING and change nothing (the activity it sets
        is "sleeping" already): bt_robot.tree.resting."""
        return self.ctx.world.clock.is_night() and self.bb.get(K.ACTIVITY) == "sleeping"


class BatteryLow(RobotBehaviour):
    """SUCCESS when the battery is below ``level`` (or the robot is already recharging)."""

    def __init__(self, ctx: RobotContext, level: float, resume: float, name: str = "BatteryLow?"):
        super().__init__(name, ctx)
        self.level, self.resume = level, resume
        self._recharging = False

    @override
    def update(self) -> Status:
        b = self.ctx.world.battery.level
        if b < self.level:
            self._recharging = True
        elif b >= self.resume:
            self._recharging = False
        self.feedback_message = f"battery {b:.0%}"
        return Status.SUCCESS if self._recharging else Status.FAILURE
