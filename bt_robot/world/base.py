"""What every world shares: places, kinematic driving along planned paths, battery, clock.

:class:`BaseWorld` implements :class:`~bt_robot.world.api.World` except seeing;
:class:`GeometricWorld` sees through camera-frustum + ray-cast visibility (no renderer) and
:class:`~bt_robot.world.sim.SapienWorld` renders the head camera with SAPIEN.
"""

from __future__ import annotations

import math

import numpy as np

from bt_robot.checks import check_ranges
from bt_robot.errors import UserError
from bt_robot.world.api import Detection, Pose2D, WorldConfig
from bt_robot.world.battery import Battery
from bt_robot.world.camera import CameraPose, Intrinsics, Occluders, visible_blobs
from bt_robot.world.clock import SimClock
from bt_robot.world.detector import Detector, Frame, NoisyDetector
from bt_robot.world.layout import location_boxes, object_boxes, wall_boxes
from bt_robot.world.nav import NavGrid
from bt_robot.world.robot import robot_model
from bt_robot.world.scene import SceneSpec

HEAD_TILT = 0.35  # radians down: sees table tops near, basins, and up to about 9 degrees above the horizon
PAN_LIMIT = 1.3


class NavigationError(UserError):
    """No collision-free path to the requested place."""


def _check_config(c: WorldConfig) -> None:
    """The ranges WorldConfig's fields declare (bt_robot.world.api), for a config built in code."""
    check_ranges(c, "world")


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


class BaseWorld:
    """What both worlds share: the scene, navigation, the base's motion, head, battery, clock and
    detector; a subclass says how a frame is captured (:meth:`_capture`)."""

    def __init__(self, spec: SceneSpec, config: WorldConfig, detector: Detector | None = None) -> None:
        self.spec, self.config = spec, config
        _check_config(config)
        self.model = robot_model(config.robot)
        self.grid = NavGrid(spec, self.model.radius)
        self.clock = SimClock(config.clock)
        self.battery = Battery(config.battery)
        self.intrinsics = Intrinsics(config.camera_width, config.camera_height, math.radians(config.camera_fovy_deg))
        self.walls = wall_boxes(spec)
        self.furniture = [b for loc in spec.locations for b in location_boxes(loc)]
        self.present = {o.name for o in spec.objects if o.arrives <= 1}  # in the home now (see set_session)
        self.object_boxes = object_boxes(spec, self.present)
        self.detector: Detector = detector or NoisyDetector(spec, config.noise, config.seed)
        dock = self.grid.places["dock"].pose
        self._pose = Pose2D(dock.x, dock.y, dock.yaw)
        self._path: list[tuple[float, float]] = []
        self._final_yaw: float | None = None
        self.goal: str | None = None
        self.head_pan = 0.0
        self.head_tilt = HEAD_TILT
        self.odometer = 0.0
        self.trajectory: list[tuple[float, float]] = [(dock.x, dock.y)]
        self._frame: np.ndarray | None = None
        self.last_detections: list[Detection] = []
        self.closed = False

    # -- places and navigation --------------------------------------------------------
    def places(self) -> list[str]:
        """Named places: room centres, furniture fronts and "dock"."""
        return list(self.grid.places)

    def place_pose(self, place: str) -> Pose2D:
        """Where the base stops at ``place`` and which way it faces."""
        return self.grid.place(place).pose

    def start_navigation(self, place: str) -> None:
        """Plan a path to ``place`` and start driving it; NavigationError when none is free."""
        target = self.grid.place(place).pose  # UnknownNameError for a bad name
        path = self.grid.plan((self._pose.x, self._pose.y), (target.x, target.y))
        if path is None:
            raise NavigationError(f"no collision-free path from ({self._pose.x:.2f}, {self._pose.y:.2f}) to {place!r}")
        self._path = path[1:]
        self._final_yaw = target.yaw
        self.goal = place

    def turn_by(self, angle: float) -> None:
        """Start turning the base in place by ``angle`` radians (``navigating`` until done)."""
        self._path = []
        self._final_yaw = _wrap(self._pose.yaw + angle)
        self.goal = None

    def set_head_pan(self, angle: float) -> None:
        """Pan the head (radians, left positive), clamped to the joint's range."""
        self.head_pan = max(-PAN_LIMIT, min(PAN_LIMIT, angle))
        self._sync_robot()

    # -- aiming the head at furniture -------------------------------------------------
    def _levels(self, location: str) -> list[float]:
        """Heights where things rest on/in a piece of furniture (its top, its inner floor)."""
        from bt_robot.world.layout import inner_floor

        loc = self.spec.location(location)
        levels = [loc.size[2] + 0.05]
        if loc.container is not None:
            levels.append(inner_floor(loc) + 0.05)
        return levels

    def tilts_for(self, location: str) -> list[float]:
        """Head tilts that together see every level of ``location`` from where the robot stands."""
        loc = self.spec.location(location)
        cam = self.camera_pose()
        d = max(0.2, math.hypot(loc.pose[0] - cam.position[0], loc.pose[1] - cam.position[1]))
        tilts = sorted(math.atan2(cam.position[2] - h, d) for h in self._levels(location))
        half = self.intrinsics.fovy / 2 - 0.12
        if tilts[-1] - tilts[0] <= 2 * half:
            return [max(-0.3, min(1.0, (tilts[0] + tilts[-1]) / 2))]
        return [max(-0.3, min(1.0, t)) for t in tilts]

    def _arrived(self, place: str) -> None:
        """At a furniture front the head looks at the furniture; elsewhere straight ahead and down."""
        if place in {loc.name for loc in self.spec.locations}:
            self.set_head_tilt(min(self.tilts_for(place), key=lambda t: abs(t - HEAD_TILT)))
        else:
            self.set_head_tilt(HEAD_TILT)

    def set_head_tilt(self, angle: float) -> None:
        """Tilt the head (radians, down positive), clamped to [-0.3, 1.0]."""
        self.head_tilt = max(-0.3, min(1.0, angle))
        self._sync_robot()

    def cancel_navigation(self) -> None:
        """Stop where the base is: no path, no final turn, no goal."""
        self._path, self._final_yaw, self.goal = [], None, None

    @property
    def navigating(self) -> bool:
        """Whether the base is still driving or turning towards its goal."""
        return bool(self._path) or self._final_yaw is not None

    @property
    def path(self) -> list[tuple[float, float]]:
        """The waypoints still ahead (a copy)."""
        return list(self._path)

    def step(self, sim_seconds: float) -> None:
        """Advance ``sim_seconds``: drive and turn along the path at bounded speed, then battery and clock."""
        if sim_seconds < 0:
            raise ValueError("sim_seconds must be >= 0")
        dt_max = 0.1
        remaining = sim_seconds
        moved = 0.0
        cfg = self.config
        while remaining > 1e-9 and self.navigating and not self.battery.empty:
            dt = min(dt_max, remaining)
            remaining -= dt
            moved += self._drive(dt, cfg.max_speed, cfg.max_turn_rate)
        self.odometer += moved
        self.clock.advance(sim_seconds)
        self.battery.update(sim_seconds, moved, self.at_dock())
        self._sync_robot()

    def _drive(self, dt: float, v: float, w: float) -> float:
        p = self._pose
        if self._path:
            tx, ty = self._path[0]
            dx, dy = tx - p.x, ty - p.y
            dist = math.hypot(dx, dy)
            if dist < 1e-4:
                self._path.pop(0)
                return 0.0
            err = _wrap(math.atan2(dy, dx) - p.yaw)
            turn = max(-w * dt, min(w * dt, err))
            yaw = _wrap(p.yaw + turn)
            if abs(err) > 0.35:  # turn in place first
                self._pose = Pose2D(p.x, p.y, yaw)
                return 0.0
            step = min(dist, v * dt)
            # move straight towards the waypoint (the segment is collision-free)
            nx, ny = p.x + dx / dist * step, p.y + dy / dist * step
            self._pose = Pose2D(nx, ny, yaw)
            self.trajectory.append((nx, ny))
            if step >= dist - 1e-9:
                self._path.pop(0)
            return step
        if self._final_yaw is not None:
            err = _wrap(self._final_yaw - p.yaw)
            turn = max(-w * dt, min(w * dt, err))
            self._pose = Pose2D(p.x, p.y, _wrap(p.yaw + turn))
            if abs(err - turn) < 1e-3:
                self._final_yaw = None
                if self.goal is not None:
                    self._arrived(self.goal)
                self.goal = None
        return 0.0

    def robot_pose(self) -> Pose2D:
        """Where the base is now."""
        return self._pose

    def teleport(self, pose: Pose2D) -> None:
        """Put the base somewhere directly (tests, set-up); cancels navigation, restarts the trajectory."""
        self.cancel_navigation()
        self._pose = pose
        self.trajectory = [(pose.x, pose.y)]
        here = self.at_place(1e-6)
        if here is not None:
            self._arrived(here)
        self._sync_robot()

    def relocate_object(self, name: str, location: str, relation: str = "on") -> None:
        """Move an object (a person tidying up): updates ``spec`` (so its ground truth) and the world."""
        self.spec.relocate(name, location, relation)
        self.object_boxes = object_boxes(self.spec, self.present)
        self._objects_moved()

    def set_session(self, session: int) -> list[str]:
        """The household at the start of learning session ``session``: every object whose
        ``arrives`` is at most ``session`` is in the home (the others wait in storage, unseen).
        Returns the objects that came in with this call, in scene order (none twice; a resumed run
        calls it with its current session)."""
        now = {o.name for o in self.spec.objects if o.arrives <= session}
        came = [o.name for o in self.spec.objects if o.name in now - self.present]
        if now != self.present:
            self.present = now
            self.object_boxes = object_boxes(self.spec, self.present)
            self._objects_moved()
        return came

    def _objects_moved(self) -> None:
        pass

    def at_dock(self) -> bool:
        """Whether the base stands within 15 cm of the dock."""
        d = self.grid.places["dock"].pose
        return math.hypot(self._pose.x - d.x, self._pose.y - d.y) < 0.15

    def at_place(self, tolerance: float = 0.05) -> str | None:
        """The place the base stands at (within ``tolerance`` metres), if any."""
        p = self._pose
        for name, pl in self.grid.places.items():
            if math.hypot(p.x - pl.pose.x, p.y - pl.pose.y) <= tolerance:
                return name
        return None

    def current_room(self) -> str | None:
        """The room the base stands in (None outside every room)."""
        r = self.spec.room_at(self._pose.x, self._pose.y)
        return r.name if r else None

    # -- camera -----------------------------------------------------------------------
    def camera_pose(self) -> CameraPose:
        """The head camera's pose: in front of the head, turned by the head's pan and tilt."""
        p = self._pose
        fwd = 0.12  # the camera sits in front of the head
        yaw = p.yaw + self.head_pan
        return CameraPose((p.x + fwd * math.cos(yaw), p.y + fwd * math.sin(yaw), self.model.camera_height),
                          yaw, self.head_tilt)

    def look(self) -> list[Detection]:
        """Capture one frame with the head camera and detect what is in it."""
        dets = self.detector.detect(self._capture())
        self.last_detections = dets
        return dets

    def scan(self, pans: tuple[float, ...] = (-0.9, 0.0, 0.9), tilts: tuple[float, ...] | None = None) -> list[Detection]:
        """Look with the head at each pan (and tilt) in turn; one detection per instance (most confident).

        ``tilts`` default: at a furniture front, the tilts that cover its top and its inside
        (:meth:`tilts_for`); elsewhere the current tilt.
        """
        best: dict[str, Detection] = {}
        others: list[Detection] = []
        keep_pan, keep_tilt = self.head_pan, self.head_tilt
        if tilts is None:
            here = self.at_place()
            tilts = tuple(self.tilts_for(here)) if here in {loc.name for loc in self.spec.locations} else (self.head_tilt,)
        for tilt in tilts:
            self.set_head_tilt(tilt)
            for pan in pans:
                self.set_head_pan(pan)
                for d in self.look():
                    if d.instance is None:
                        others.append(d)
                    elif d.instance not in best or d.confidence > best[d.instance].confidence:
                        best[d.instance] = d
        self.head_tilt = keep_tilt
        self.set_head_pan(keep_pan)
        out = list(best.values()) + others
        self.last_detections = out
        return out

    def last_frame(self) -> np.ndarray | None:
        """The last RGB frame (None before the first look or without rendering)."""
        return self._frame

    def _capture(self) -> Frame:  # pragma: no cover - abstract
        raise NotImplementedError

    def _sync_robot(self) -> None:
        pass

    def close(self) -> None:
        """Mark the world closed (a subclass frees its simulator too); the paths it searched go
        to the path cache (bt_robot.world.nav)."""
        self.closed = True
        if getattr(self, "grid", None) is not None:
            self.grid.save_paths()

    def __enter__(self) -> "BaseWorld":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class GeometricWorld(BaseWorld):
    """Physics-only mode without rendering: visibility from the camera frustum and ray casts."""

    def __init__(self, spec: SceneSpec, config: WorldConfig, detector: Detector | None = None) -> None:
        super().__init__(spec, config, detector)
        self.occluders = Occluders(self.walls + self.furniture + self.object_boxes)
        self.classes = {o.name: o.cls for o in spec.objects}

    def _objects_moved(self) -> None:
        self.occluders = Occluders(self.walls + self.furniture + self.object_boxes)

    def _capture(self) -> Frame:
        k = self.intrinsics
        blobs = visible_blobs(self.camera_pose(), k, self.object_boxes, self.classes, self.occluders,
                              self.config.noise.max_range_m)
        return Frame(k.width, k.height, blobs=blobs)
