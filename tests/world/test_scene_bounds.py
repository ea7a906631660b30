"""Scene input a user can get wrong or an attacker can write: alias bombs, counts and sizes out of
bounds, inf / NaN, rooms the robot cannot reach; and scene names in `scene check`."""

from __future__ import annotations

from pathlib import Path

import pytest

from bt_robot.cli import main
from bt_robot.world import SMALL_SCENE, load_scene
from bt_robot.world.scene import SceneError
from bt_robot.world.scene_io import MAX_OBJECTS, MAX_VALUES

SMALL = SMALL_SCENE.read_text()


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "s.yaml"
    p.write_text(text)
    return p


def test_a_yaml_alias_bomb_is_refused_quickly(tmp_path):
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, 10):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    p = _write(tmp_path, "\n".join(lines) + "\nrooms: *a9\n")
    with pytest.raises(SceneError, match=f"more than {MAX_VALUES:,} values once its aliases"):
        load_scene(p)


def test_a_few_aliases_are_still_fine(tmp_path):
    text = SMALL.replace("size: [1.6, 0.6, 0.9]}", "size: &counter [1.6, 0.6, 0.9]}")
    assert load_scene(_write(tmp_path, text)).locations[0].size == (1.6, 0.6, 0.9)


@pytest.mark.parametrize("old, new, expected", [
    ("rect: [0, 0, 4, 4]", "rect: [0, 0, .inf, 4]", r"s.yaml:4: rooms\[0\].rect\[2\]: expected a finite number, got inf"),
    ("rect: [0, 0, 4, 4]", "rect: [0, 0, .nan, 4]", r"s.yaml:4: rooms\[0\].rect\[2\]: expected a finite number, got nan"),
    ("rect: [4, 0, 8, 4]", "rect: [4, 0, 100004, 4]", r"s.yaml:5: rooms\[1\].rect\[2\]: 100004 is out of bounds: at most 50 m"),
    ("size: [1.6, 0.6, 0.9]", "size: [1.6, 0.6, 900]", r"s.yaml:9: locations\[0\].size\[2\]: 900 is out of bounds"),
    ("pose: [5.0, 3.0, 180]", "pose: [5.0, .inf, 180]", r"dock.pose\[1\]: expected a finite number"),
    ("width: 1.0", "width: .nan", r"doors\[0\].width: expected a finite number, got nan"),
])
def test_numbers_out_of_bounds_say_file_line_and_key(tmp_path, old, new, expected):
    assert old in SMALL
    with pytest.raises(SceneError, match=expected):
        load_scene(_write(tmp_path, SMALL.replace(old, new, 1)))


def test_too_many_objects(tmp_path):
    many = "".join(f"  - {{name: mug_{i + 10}, class: mug.o, on: countertop_1}}\n" for i in range(MAX_OBJECTS + 1))
    text = SMALL.replace("objects:\n", "objects:\n" + many, 1)
    with pytest.raises(SceneError, match=f"s.yaml:12: objects: {MAX_OBJECTS + 6:,} objects; a scene may have at most {MAX_OBJECTS:,}"):
        load_scene(_write(tmp_path, text))


def test_a_scene_file_that_is_binary_or_a_directory(tmp_path):
    p = tmp_path / "b.yaml"
    p.write_bytes(b"name: x\n\xff\xfe")
    with pytest.raises(SceneError, match="b.yaml:2: not UTF-8 text"):
        load_scene(p)
    with pytest.raises(SceneError, match="is a directory"):
        load_scene(tmp_path)


BLOCKED = SMALL.replace(
    "  - {name: living_room_1, class: living_room.r, rect: [4, 0, 8, 4]}\n",
    "  - {name: living_room_1, class: living_room.r, rect: [4, 0, 8, 4]}\n"
    "  - {name: bedroom_1, class: bedroom.r, rect: [8, 0, 12, 4]}\n").replace(
    "  - {between: [kitchen_1, living_room_1], width: 1.0}\n",
    "  - {between: [kitchen_1, living_room_1], width: 1.0}\n  - {between: [living_room_1, bedroom_1], width: 1.0}\n").replace(
    "locations:\n",
    "locations:\n  - {name: shelf_1, class: shelf.l, room: living_room_1, pose: [7.6, 2.0, 90], size: [2.0, 0.6, 1.8]}\n"
    "  - {name: bed_1, class: bed.l, room: bedroom_1, pose: [11.0, 2.0, 90], size: [1.6, 1.0, 0.5]}\n")


def test_scene_check_names_the_rooms_and_furniture_the_robot_cannot_reach(tmp_path, capsys):
    p = _write(tmp_path, BLOCKED)
    load_scene(p)  # a valid file: only the robot cannot get there
    assert main(["scene", "check", str(p)]) == 2
    err = capsys.readouterr().err
    assert "2 of 8 places cannot be reached from the dock: bedroom_1, bed_1 (" in err, err
    assert len(err.strip().splitlines()) == 1
    assert "blocked by shelf_1" in err and "living_room_1-bedroom_1" in err


def test_scene_check_takes_a_name_and_says_every_place_is_reachable(capsys):
    assert main(["scene", "check", "small"]) == 0
    assert "5 places, each reachable from the dock" in capsys.readouterr().out


def test_scene_generate_refuses_negative_counts(tmp_path, capsys):
    assert main(["scene", "generate", "--objects", "-5", "-o", str(tmp_path / "g.yaml")]) == 2
    assert "--objects -5: give a number of objects from 0 to" in capsys.readouterr().err
    assert not (tmp_path / "g.yaml").exists()
