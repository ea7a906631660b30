"""A simulated clock with day and night periods."""

from __future__ import annotations

import datetime as dt

from bt_robot.world.api import ClockConfig


class SimClock:
    """Simulated time: a start, the seconds elapsed since, day and night."""

    def __init__(self, config: ClockConfig | None = None) -> None:
        self.config = config or ClockConfig()
        start = self.config.start
        if start.tzinfo is None:
            start = start.replace(tzinfo=dt.timezone.utc)
        self._start = start
        self.elapsed = 0.0  # simulated seconds since start

    @property
    def now(self) -> dt.datetime:
        """The simulated time now (tz-aware)."""
        return self._start + dt.timedelta(seconds=self.elapsed)

    def advance(self, sim_seconds: float) -> None:
        """Let ``sim_seconds`` of simulated time pass (never negative)."""
        if sim_seconds < 0:
            raise ValueError("the clock does not run backwards")
        self.elapsed += sim_seconds

    def hour(self) -> float:
        """The hour of the day now, with its fraction (8.5 is half past eight)."""
        n = self.now
        return n.hour + n.minute / 60 + n.second / 3600

    def is_night(self) -> bool:
        """Whether it is night now (the night may wrap midnight)."""
        h, a, b = self.hour(), self.config.night_start_hour, self.config.night_end_hour
        return (a <= h or h < b) if a > b else (a <= h < b)

    def sim_seconds_for_wall(self, wall_seconds: float) -> float:
        """Simulated seconds that pass in ``wall_seconds`` under the time acceleration."""
        return wall_seconds * self.config.time_acceleration
