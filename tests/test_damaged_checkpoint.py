"""A model checkpoint damaged in each way a disk or a copy can damage it is one UserError naming
the file (integrity.load_checkpoint's narrowed handler catches what each of them raises)."""

from __future__ import annotations

import random
import sys
from pathlib import Path

import pytest

from bt_robot.errors import UserError

sys.path.insert(0, str(Path(__file__).parent / "kge"))


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory) -> tuple[bytes, bytes]:
    from kge_testdata import grid_graph, tiny_config

    from bt_robot.kge import ContinualLearner

    learner = ContinualLearner(tiny_config(epochs=1))
    learner.learn_session(grid_graph("a"))
    d = tmp_path_factory.mktemp("ck") / "session_0"
    learner.save(d)
    return (d / "state.pt").read_bytes(), (d / "config.json").read_bytes()


def _damage(kind: str, state: bytes) -> bytes:
    rng = random.Random(kind)
    if kind == "empty":
        return b""
    if kind == "cut":
        return state[: len(state) // 3]
    if kind == "random":
        return rng.randbytes(4096)
    if kind == "overwritten":
        b = bytearray(state)
        b[40:240] = bytes(rng.randrange(256) for _ in range(200))
        return bytes(b)
    if kind == "not utf-8 pickle":
        return b"\x80\x04\x95\xff\xfe"
    raise AssertionError(kind)


@pytest.mark.parametrize("kind", ["empty", "cut", "random", "overwritten", "not utf-8 pickle"])
def test_a_damaged_state_file_is_one_line_naming_it(tmp_path, checkpoint, kind):
    from bt_robot.integrity import load_checkpoint

    state, config = checkpoint
    d = tmp_path / "model" / "session_0"
    d.mkdir(parents=True)
    (d / "state.pt").write_bytes(_damage(kind, state))
    (d / "config.json").write_bytes(config)
    with pytest.raises(UserError) as err:
        load_checkpoint(d)
    assert f"{d / 'state.pt'}: the model checkpoint is damaged" in str(err.value)
    assert "\n" not in str(err.value)


def test_any_random_state_file_is_one_line_naming_it(tmp_path, checkpoint):
    """200 seeded random files, half of them opening as a pickle does: among them are ones whose
    length fields ask for more than there is (OverflowError, MemoryError in torch.load), which a
    single random file met only now and then."""
    from bt_robot.integrity import load_checkpoint

    _, config = checkpoint
    d = tmp_path / "model" / "session_0"
    d.mkdir(parents=True)
    (d / "config.json").write_bytes(config)
    for seed in range(200):
        rng = random.Random(seed)
        blob = rng.randbytes(rng.choice([16, 64, 512, 4096]))
        (d / "state.pt").write_bytes(b"\x80\x04" + blob if seed % 2 else blob)
        with pytest.raises(UserError) as err:
            load_checkpoint(d)
        assert f"{d / 'state.pt'}: the model checkpoint is damaged" in str(err.value), seed
        assert "\n" not in str(err.value)
