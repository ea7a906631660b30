"""A tree at rest ticked by its resting leaf (bt_robot.tree.resting) is the tree ticked whole."""

from __future__ import annotations

import json
import re

import py_trees
import pytest

from bt_robot.tree import context as K
from bt_robot.tree.resting import resting
from bt_robot.tree.ticking import tick_tree

from .conftest import statuses
from .fakes import FakeWorld, ScriptedHuman


def _state(ctx, tree, bb) -> dict:
    """Everything a tick could change that the tree and its run show."""
    nodes = {n.name: (n.status.value, n.feedback_message, getattr(getattr(n, "current_child", None), "name", None))
             for n in tree.root.iterate()}
    board = {k: re.sub(r"id='q[^']*'", "id=", repr(bb.get(k))) for k in K.KEYS}  # question ids: one counter for both robots
    return {"nodes": nodes, "board": board, "count": tree.count, "tip": tree.tip().name if tree.tip() else None,
            "battery": ctx.world.battery.level, "clock": ctx.world.clock.elapsed, "asked": ctx.user_questions.qsize()}


def _charging_pair(make_robot):
    """Two robots alike at a critical battery, charging slowly at the dock."""
    pair = []
    for _ in range(2):
        world = FakeWorld([], battery=0.1)
        world.battery.config.charge_per_hour = 3.6  # 0.05 % a tick of 0.5 s: a long charge
        pair.append(make_robot(world, ScriptedHuman([])))
    return pair


def _tick(ctx, tree, rest_ticks: bool, state: dict, dt: float = 0.5) -> bool:
    """One tick as RobotRun.tick does it; True when the resting leaf alone was ticked."""
    ctx.world.step(dt)
    rest = state.get("rest")
    if rest_ticks and rest is not None and rest.holds():
        rest.tick()
        return True
    tick_tree(tree)
    state["rest"] = resting(tree)
    return False


def test_a_charging_tree_ticked_at_rest_equals_it_ticked_whole_and_sees_a_question_at_the_same_tick(make_robot):
    (ctx_a, tree_a, bb_a), (ctx_b, tree_b, bb_b) = _charging_pair(make_robot)
    whole, fast = {}, {}
    answered = []
    rested = 0

    def reply(answer: str) -> None:  # one for both robots: the blackboards hold the same question
        answered.append((t, answer))

    for t in range(1200):
        if t == 700:  # a person types a question while the robot charges
            ctx_a.user_questions.put(("where is the mug?", reply))
            ctx_b.user_questions.put(("where is the mug?", reply))
        _tick(ctx_a, tree_a, False, whole)
        rested += _tick(ctx_b, tree_b, True, fast)
        assert _state(ctx_a, tree_a, bb_a) == _state(ctx_b, tree_b, bb_b), t
    assert statuses(tree_b)["ChargeUntil (recharge)"] == "RUNNING"  # still charging at the end
    assert rested > 1000  # the resting path was taken (all but the ticks that docked and the question's)
    assert len(answered) == 2 and answered[0] == answered[1] and answered[0][0] == 700  # both at the tick it came


def test_a_tree_that_is_not_at_rest_has_no_resting_tick(make_robot):
    ctx, tree, _ = make_robot(FakeWorld([]), ScriptedHuman([]))
    tips = set()
    for _ in range(20):
        ctx.world.step(0.5)
        tick_tree(tree)
        tips.add(tree.tip().name)
        assert resting(tree) is None  # driving, looking: the whole tree
    assert {"GoToNextPlace", "LookAround"} <= tips


def test_rest_ends_when_the_battery_is_full_a_question_waits_or_py_trees_prints_debug_lines(make_robot):
    (ctx, tree, _), _ = _charging_pair(make_robot)
    for _ in range(50):
        ctx.world.step(0.5)
        tick_tree(tree)
    rest = resting(tree)
    assert rest is not None and rest.holds()
    ctx.user_questions.put(("hello", None))
    assert not rest.holds()
    ctx.user_questions.get_nowait()
    assert rest.holds()
    level = py_trees.logging.level
    py_trees.logging.level = py_trees.logging.Level.DEBUG
    try:
        assert not rest.holds()
    finally:
        py_trees.logging.level = level
    ctx.world.battery.level = 0.99  # above resume_battery (0.8): ChargeUntil would succeed
    assert not rest.holds()


def _train_within_tick(monkeypatch) -> None:
    """TrainingWorker.start patched to join its thread: training ends within the tick that starts it."""
    from bt_robot.tree.training import TrainingWorker

    start = TrainingWorker.start

    def start_and_finish(self, job):
        start(self, job)
        self._thread.join()

    monkeypatch.setattr(TrainingWorker, "start", start_and_finish)


def _norm(line: str) -> dict:
    """A tree.jsonl / robot.jsonl line less its timing fields and its nodes' random ids."""
    d = json.loads(line)
    d.pop("tick_hz", None)
    d.pop("tick_ms", None)
    for node in d.get("nodes") or d.get("shape") or []:  # format 1's nodes, format 2's shape line
        node.pop("id")
        node.pop("parent")
    return d


@pytest.mark.parametrize("condition", ["facts", "battery"])
def test_a_run_with_resting_ticks_writes_what_a_run_of_whole_ticks_writes(tmp_path, monkeypatch, condition):
    from bt_robot.config import load_config
    from bt_robot.robot import RobotRun
    from bt_robot.tree import resting as resting_module

    _train_within_tick(monkeypatch)  # the runs' ticks comparable
    rested = []
    tick = resting_module.Resting.tick
    monkeypatch.setattr(resting_module.Resting, "tick", lambda self: (rested.append(1), tick(self))[1])
    out = {}
    for rest_ticks in (False, True):
        cfg = load_config(None, {"scene": "small", "sessions": 1, "facts_per_session": 4, "seed": 3,
                                 "condition": condition, "critical_battery": 0.3})
        cfg.world = {"render": False, "battery": {"initial_level": 0.28}}  # to the dock first, a long charge
        run = RobotRun(cfg, tmp_path / f"run_{rest_ticks}", log=lambda s: None).open()
        run.rest_ticks = rest_ticks
        try:
            stats = run.run()
            run.write_outputs()
        finally:
            run.close()
        d = run.run_dir
        out[rest_ticks] = {
            "ticks": stats["ticks"], "rested": len(rested),
            **{f: [_norm(x) for x in (d / f).read_text().splitlines()] for f in ("tree.jsonl", "robot.jsonl")},
            **{f: (d / f).read_text() for f in ("facts.jsonl", "qa.jsonl", "beliefs.jsonl")},
            "state": json.loads((d / "state.json").read_text()),
        }
        rested.clear()
    slow, fast = out[False], out[True]
    assert slow.pop("rested") == 0 and fast.pop("rested") > 5000  # most of the run's ticks charge
    assert slow == fast


def test_the_worker_s_wait_returns_when_its_job_ends_and_at_once_with_no_job():
    import threading

    from bt_robot.tree.training import TrainingWorker

    worker, go = TrainingWorker(), threading.Event()
    assert worker.wait(0.0)  # nothing running
    worker.start(lambda should_stop: go.wait(10) and "trained")
    assert not worker.wait(0.01) and worker.busy  # still training: the wait ran out
    go.set()
    assert worker.wait(10) and not worker.busy
    assert worker.poll() == (True, "trained", None)


def test_a_sleeping_tree_ticked_at_rest_equals_it_ticked_whole_until_morning(make_robot, monkeypatch):
    import datetime as dt

    from bt_robot.world import ClockConfig

    from .fakes import mug_on_counter

    _train_within_tick(monkeypatch)  # the two robots tick alike
    night = dt.datetime(2026, 1, 5, 21, 59, 50, tzinfo=dt.timezone.utc)  # night from 22:00 to 07:00
    robots = [make_robot(FakeWorld([mug_on_counter()], clock=ClockConfig(start=night)), ScriptedHuman(["yes"] * 10),
                         condition="night", training_sim_seconds=60.0) for _ in range(2)]
    (ctx_a, tree_a, bb_a), (ctx_b, tree_b, bb_b) = robots
    whole, fast = {}, {}
    rested, slept = 0, False
    for t in range(1500):
        _tick(ctx_a, tree_a, False, whole, 30.0)
        rested += _tick(ctx_b, tree_b, True, fast, 30.0)
        assert _state(ctx_a, tree_a, bb_a) == _state(ctx_b, tree_b, bb_b), t
        slept = slept or statuses(tree_a)["SleepUntilMorning"] == "RUNNING"
        if slept and statuses(tree_a)["GoToNextPlace"] == "RUNNING":
            break
    assert slept and not ctx_b.world.clock.is_night() and bb_b.get(K.SESSIONS_DONE) == 1  # trained, slept, morning
    assert rested > 900  # the night's ticks (9 h of 30 s ticks) at rest
