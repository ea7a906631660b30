"""The world's data types and the protocol the behaviour tree drives (pure Python, no sapien).

The tree ticks, never blocking; each tick calls :meth:`World.step` with a little simulated time.
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from bt_robot.checks import within

if TYPE_CHECKING:  # pragma: no cover
    import numpy as np

    from bt_robot.world.battery import Battery
    from bt_robot.world.clock import SimClock
    from bt_robot.world.detector import Detector
    from bt_robot.world.scene import SceneSpec


@dataclass(frozen=True)
class Pose2D:
    """A planar pose in the world frame: metres and radians (yaw 0 = +x)."""

    x: float
    y: float
    yaw: float


@dataclass(frozen=True)
class Detection:
    """One detected object in one camera frame."""

    label: str  # class as in the household graph, e.g. "mug.o" (may be wrong under label noise)
    instance: str | None  # scene instance name, e.g. "mug_2"
    bbox: tuple[int, int, int, int]  # x, y, w, h in pixels
    pixel_area: int
    position: tuple[float, float, float]  # world frame, metres
    confidence: float
    location: str | None  # furniture instance it rests on/in, inferred from geometry
    room: str | None  # room instance containing `position`
    relation: str | None  # "on" or "in" with respect to `location`, inferred from geometry


@dataclass
class NoiseConfig:
    """The seeded noise model of the default detector (stands in for a learned detector)."""

    miss_rate: float = field(default=0.05, metadata=within(0, 1))  # probability that a visible object is not reported
    confusion_rate: float = field(default=0.05, metadata=within(0, 1))  # probability that the label is swapped for a similar class
    bbox_jitter_px: float = field(default=1.5, metadata=within(0))  # std-dev of box corner jitter, pixels
    position_jitter_m: float = field(default=0.01, metadata=within(0))  # std-dev of the 3D position jitter, metres
    confidence_mean: float = field(default=0.85, metadata=within(0, 1))  # mean confidence of a correct detection
    confidence_std: float = field(default=0.08, metadata=within(0))
    min_pixel_area: int = field(default=30, metadata=within(0))  # blobs smaller than this are dropped
    max_range_m: float = field(default=6.0, metadata=within(0, lo_open=True))  # objects farther than this are not reported

    @staticmethod
    def none() -> "NoiseConfig":
        """A perfect detector: no misses, no confusions, no jitter, confidence 1."""
        return NoiseConfig(0.0, 0.0, 0.0, 0.0, 1.0, 0.0)


@dataclass
class BatteryConfig:
    """How the battery drains with distance and time and charges at the dock."""

    capacity_wh: float = field(default=100.0, metadata=within(0, lo_open=True))
    drain_per_metre: float = field(default=0.004, metadata=within(0))  # fraction of full charge per metre driven
    drain_per_hour: float = field(default=0.05, metadata=within(0))  # fraction of full charge per simulated hour (idle load)
    charge_per_hour: float = field(default=0.5, metadata=within(0))  # fraction of full charge gained per simulated hour at the dock
    initial_level: float = field(default=1.0, metadata=within(0, 1))


@dataclass
class ClockConfig:
    """The simulated clock: when it starts, when night is, how fast it runs in live runs."""

    start: _dt.datetime = field(
        default_factory=lambda: _dt.datetime(2026, 1, 5, 8, 0, tzinfo=_dt.timezone.utc)
    )
    night_start_hour: float = field(default=22.0, metadata=within(0, 24, hi_open=True))  # night from this hour ...
    night_end_hour: float = field(default=7.0, metadata=within(0, 24, hi_open=True))  # ... to this hour (wraps midnight)
    time_acceleration: float = field(default=1.0, metadata=within(0, 1e6, lo_open=True))  # simulated seconds per wall-clock second, for live runs


@dataclass
class WorldConfig:
    """Everything that chooses how a world is simulated (the scene is separate)."""

    render: bool = True  # False: physics-only, detector from camera frustum + ray casts
    robot: str = "tiago_pro"  # "tiago_pro" | "tiago" | "none"
    camera_width: int = field(default=320, metadata=within(16, 4096))
    camera_height: int = field(default=240, metadata=within(16, 4096))
    camera_fovy_deg: float = field(default=58.0, metadata=within(10, 150))
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    battery: BatteryConfig = field(default_factory=BatteryConfig)
    clock: ClockConfig = field(default_factory=ClockConfig)
    max_speed: float = field(default=0.5, metadata=within(0, 10, lo_open=True))  # m/s, base linear speed
    max_turn_rate: float = field(default=1.2, metadata=within(0, 10, lo_open=True))  # rad/s, base turning speed
    seed: int = 0


@runtime_checkable
class World(Protocol):
    """What the behaviour tree drives: navigation, the head camera, battery, clock and the household."""

    spec: "SceneSpec"  # the parsed scene (ground truth included)
    clock: "SimClock"  # .now -> tz-aware datetime, .is_night() -> bool, .advance(sim_seconds)
    battery: "Battery"  # .level in [0, 1], .charging: bool
    present: set[str]  # instance names of the objects in the home now (see set_session)

    def places(self) -> list[str]:
        """Named places: room centres (room names), furniture fronts (location names), "dock"."""
        ...

    def start_navigation(self, place: str) -> None:
        """Plan a collision-free path to ``place``; UnknownNameError if there is no such place."""
        ...

    @property
    def navigating(self) -> bool:
        """Whether the base is still driving or turning towards its goal."""
        ...

    def step(self, sim_seconds: float) -> None:
        """Advance: drive along the path at bounded speed, battery, clock."""
        ...

    def robot_pose(self) -> Pose2D:
        """Where the base is now."""
        ...

    def look(self) -> list[Detection]:
        """Render the head camera (or frustum/raycast in physics-only mode) and detect."""
        ...

    def last_frame(self) -> "np.ndarray | None":
        """The last RGB frame, HxWx3 uint8 (None before the first look or without rendering)."""
        ...

    def at_dock(self) -> bool:
        """Whether the base stands at the dock (where it charges)."""
        ...

    def set_session(self, session: int) -> list[str]:
        """The household at the start of learning session ``session``: the objects whose scene
        ``arrives`` is at most ``session`` are in the home; returns those that came with this call."""
        ...

    def close(self) -> None:
        """Free the simulator's resources; the world is not used after."""
        ...


def make_world(spec: "SceneSpec", config: WorldConfig | None = None, detector: "Detector | None" = None) -> World:
    """Build a simulated world for ``spec``: SAPIEN rendering by default (imported lazily),
    or, with ``config.render=False``, the physics-only world with ray-cast visibility.

    ``detector``: a :class:`bt_robot.world.detector.Detector` replacing the default noisy one.
    """
    config = config or WorldConfig()
    if not config.render:
        from bt_robot.world.base import GeometricWorld

        return GeometricWorld(spec, config, detector)
    from bt_robot.world.sim import SapienWorld

    return SapienWorld(spec, config, detector)
