"""The simulated apartment: scene files, SAPIEN world, navigation, camera and detector,
battery and clock. The behaviour tree talks to :class:`bt_robot.world.api.World`."""

from __future__ import annotations

from bt_robot.paths import SCENES_DIR
from bt_robot.world.api import (
    BatteryConfig,
    ClockConfig,
    Detection,
    NoiseConfig,
    Pose2D,
    World,
    WorldConfig,
    make_world,
)
from bt_robot.world.scene import Fact, SceneSpec, generate_scene, load_scene, save_scene


def __getattr__(name: str):  # lazy: these pull numpy in
    if name in ("Detector", "Frame", "Blob", "NoisyDetector"):
        from bt_robot.world import detector

        return getattr(detector, name)
    if name in ("NavigationError", "GeometricWorld"):
        from bt_robot.world import base

        return getattr(base, name)
    raise AttributeError(name)

DEFAULT_SCENE = SCENES_DIR / "default.yaml"
SMALL_SCENE = SCENES_DIR / "small.yaml"

__all__ = [
    "DEFAULT_SCENE", "SMALL_SCENE", "Pose2D", "Detection", "World", "WorldConfig",
    "NoiseConfig", "BatteryConfig", "ClockConfig", "make_world", "SceneSpec", "Fact",
    "load_scene", "save_scene", "generate_scene", "Detector", "Frame", "Blob", "NoisyDetector",
    "NavigationError", "GeometricWorld",
]
