"""A battery that drains with distance and time and charges at the dock."""

from __future__ import annotations

from bt_robot.world.api import BatteryConfig


class Battery:
    """The robot's battery: ``level`` in [0, 1], ``charging`` while at the dock and not full."""

    def __init__(self, config: BatteryConfig | None = None) -> None:
        self.config = config or BatteryConfig()
        self.level = min(1.0, max(0.0, self.config.initial_level))
        self.charging = False
        self.distance = 0.0  # metres driven in total

    def update(self, sim_seconds: float, metres: float, at_dock: bool) -> None:
        """Drain by the time passed and the metres driven, or charge at the dock."""
        c = self.config
        self.distance += metres
        self.charging = at_dock and self.level < 1.0
        hours = sim_seconds / 3600.0
        if at_dock:
            self.level += c.charge_per_hour * hours
        else:
            self.level -= c.drain_per_hour * hours
        self.level -= c.drain_per_metre * metres
        self.level = min(1.0, max(0.0, self.level))
        if at_dock and self.level >= 1.0:
            self.charging = False

    @property
    def empty(self) -> bool:
        """Whether the battery has run flat."""
        return self.level <= 0.0
