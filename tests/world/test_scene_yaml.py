"""A scene file is read with libyaml's parser when PyYAML has it: the same data and key lines as
PyYAML's own parser, and a broken file gets the same error."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from bt_robot.world import scene_io
from bt_robot.world.scene import SceneError

SCENES = sorted((Path(scene_io.__file__).resolve().parents[2] / "scenes").glob("*.yaml"))
needs_libyaml = pytest.mark.skipif(getattr(yaml, "CSafeLoader", None) is None, reason="PyYAML without libyaml")


def _pure(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(scene_io, "_compose", lambda text: yaml.compose(text, Loader=yaml.SafeLoader))


@needs_libyaml
@pytest.mark.parametrize("path", SCENES, ids=[p.name for p in SCENES])
def test_the_same_data_and_lines(path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    text = path.read_text()
    fast = scene_io._Doc(path, text)
    _pure(monkeypatch)
    slow = scene_io._Doc(path, text)
    assert fast.data == slow.data and fast.lines == slow.lines
    assert len(fast.lines) > 20  # a real scene: many keys


@needs_libyaml
@pytest.mark.parametrize("text", ["rooms: [a, b\nobjects: 1\n", "a: b: c\n", "rooms:\n  - x\n bad: 1\n", "a: *nowhere\n"])
def test_a_broken_file_gets_the_same_error(text: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "broken.yaml"
    with pytest.raises(SceneError) as fast:
        scene_io._Doc(path, text)
    _pure(monkeypatch)
    with pytest.raises(SceneError) as slow:
        scene_io._Doc(path, text)
    assert str(fast.value) == str(slow.value) and "not valid YAML" in str(fast.value)
