from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture
def default_world():
    """The default apartment in SAPIEN, noise off (tests marked ``sim``); closed after the test."""
    from bt_robot.world import DEFAULT_SCENE, NoiseConfig, WorldConfig, load_scene, make_world

    w = make_world(load_scene(DEFAULT_SCENE), WorldConfig(noise=NoiseConfig.none()))
    try:
        yield w
    finally:
        w.close()

WALLED = """
name: walled
rooms:
  - {name: kitchen_1, class: kitchen.r, rect: [0, 0, 4, 4]}
  - {name: living_room_1, class: living_room.r, rect: [4, 0, 8, 4]}
doors:
  - {between: [kitchen_1, living_room_1], offset: 3.4, width: 1.0}
locations:
  - {name: diningtable_1, class: diningtable.l, room: kitchen_1, pose: [2.0, 2.0, 0], size: [0.8, 0.6, 0.75]}
  - {name: diningtable_2, class: diningtable.l, room: living_room_1, pose: [6.0, 2.0, 0], size: [0.8, 0.6, 0.75]}
objects:
  - {name: mug_1, class: mug.o, on: diningtable_1, offset: [0.0, 0.0]}
  - {name: mug_2, class: mug.o, on: diningtable_2, offset: [0.0, 0.0], size: [0.16, 0.16, 0.2]}
dock:
  pose: [1.0, 1.0, 0]
"""

OPEN = """
name: open
rooms:
  - {name: kitchen_1, class: kitchen.r, rect: [0, 0, 8, 4]}
locations:
  - {name: diningtable_1, class: diningtable.l, room: kitchen_1, pose: [2.0, 2.0, 0], size: [0.8, 0.6, 0.75]}
  - {name: diningtable_2, class: diningtable.l, room: kitchen_1, pose: [6.0, 2.0, 0], size: [0.8, 0.6, 0.75]}
objects:
  - {name: mug_1, class: mug.o, on: diningtable_1, offset: [0.0, 0.0]}
  - {name: mug_2, class: mug.o, on: diningtable_2, offset: [0.0, 0.0], size: [0.16, 0.16, 0.2]}
dock:
  pose: [1.0, 1.0, 0]
"""


@pytest.fixture
def walled_scene(tmp_path: Path):
    from bt_robot.world.scene import load_scene

    p = tmp_path / "walled.yaml"
    p.write_text(WALLED)
    return load_scene(p)


@pytest.fixture
def open_scene(tmp_path: Path):
    from bt_robot.world.scene import load_scene

    p = tmp_path / "open.yaml"
    p.write_text(OPEN)
    return load_scene(p)
