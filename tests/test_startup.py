"""The run's start-up holds the garbage collector off to its first tick, then freezes what it made
(bt_robot.startup); the command puts the collector back as it was."""

from __future__ import annotations

import gc
import logging
import re
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from bt_robot import startup
from bt_robot.cli import main


@pytest.fixture(autouse=True)
def gc_as_it_was() -> Iterator[None]:
    """The collector on and nothing frozen before and after each test, whatever the test did."""
    assert gc.isenabled() and gc.get_freeze_count() == 0
    yield
    startup.restore_collector()
    gc.unfreeze()
    gc.enable()


def test_held_then_over_then_restored() -> None:
    with startup.collector_held():
        assert not gc.isenabled() and startup.holding()
        garbage = [[]]
        garbage[0].append(garbage)  # a cycle made during start-up
        startup.start_up_over()
        assert gc.isenabled() and not startup.holding()
        assert gc.get_freeze_count() > 0  # start-up's objects are in the permanent generation
        startup.start_up_over()  # a second call changes nothing
        assert gc.isenabled()
    assert gc.isenabled() and gc.get_freeze_count() == 0


def test_restored_when_the_start_up_never_ends() -> None:
    with pytest.raises(RuntimeError), startup.collector_held():
        assert not gc.isenabled()
        raise RuntimeError("the run failed before its first tick")
    assert gc.isenabled() and gc.get_freeze_count() == 0


def test_a_collector_that_was_off_is_left_off() -> None:
    gc.disable()
    with startup.collector_held():
        assert not startup.holding()
        startup.start_up_over()
        assert not gc.isenabled() and gc.get_freeze_count() == 0  # not ours: neither turned on nor frozen
    assert not gc.isenabled()


def test_someone_elses_freeze_is_not_undone() -> None:
    gc.freeze()
    frozen = gc.get_freeze_count()
    with startup.collector_held():
        startup.start_up_over()
    assert gc.isenabled() and gc.get_freeze_count() >= frozen


def test_process_age_is_the_time_since_the_process_started() -> None:
    age = startup.process_age()
    if age is None:
        pytest.skip("no /proc/self/stat here")
    t0 = time.monotonic()
    time.sleep(0.05)
    later = startup.process_age()
    assert later is not None
    assert age > 0
    # the start time is counted in clock ticks (10 ms on most kernels): the ages differ by the sleep, to two ticks
    assert abs((later - age) - (time.monotonic() - t0)) < 0.03


def test_a_run_logs_its_first_tick_at_debug_level_and_leaves_the_collector_on(
        tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.DEBUG, logger="bt_robot.startup"):
        rc = main(["--log-level", "debug", "run", "--no-render", "--scene", "small", "--sessions", "1",
                   "--max-ticks", "2", "--seed", "1", "--run-dir", str(tmp_path / "run")])
    assert rc == 3  # stopped at --max-ticks
    [line] = [r.getMessage() for r in caplog.records if r.name == "bt_robot.startup"]
    m = re.fullmatch(r"first tick: (\d+\.\d{3}) s after the process started", line)
    assert m is not None and float(m.group(1)) > 0
    assert gc.isenabled() and gc.get_freeze_count() == 0  # the command put it back


def test_the_collector_is_back_on_before_session_0_is_trained(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from bt_robot.kge import ContinualLearner

    seen = []
    real = ContinualLearner.learn_session

    def learn_session(self, *a, **k):
        seen.append((gc.isenabled(), startup.holding()))
        return real(self, *a, **k)

    monkeypatch.setattr(ContinualLearner, "learn_session", learn_session)
    monkeypatch.setenv("BT_ROBOT_PRIOR_CACHE", "0")  # session 0 is trained, not read back
    rc = main(["run", "--no-render", "--scene", "small", "--sessions", "1", "--max-ticks", "1", "--seed", "1",
               "--run-dir", str(tmp_path / "run")])
    assert rc == 3
    assert seen and seen[0] == (True, False)  # on, and no longer held, while it trains
    assert gc.isenabled() and gc.get_freeze_count() == 0
