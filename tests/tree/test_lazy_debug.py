"""The robot's leaves and composites tick, stop and log as py_trees' own do (ticked by plain calls
when nothing visits), with debug lines formatted only when py_trees prints them
(bt_robot.tree.behaviour, bt_robot.tree.composites, bt_robot.tree.ticking)."""

from __future__ import annotations

import random
import types

import py_trees
import pytest
from py_trees.common import Status

from bt_robot.tree import composites
from bt_robot.tree.behaviour import RobotBehaviour
from bt_robot.tree.ticking import tick_tree

CHOICES = [Status.SUCCESS, Status.FAILURE, Status.RUNNING, Status.RUNNING, None]  # None: an invalid status


class _Scripted:
    """A leaf's update returns the next status of its script; its calls go to a shared log."""

    def setup_script(self, script: list, log: list) -> None:
        self.script, self.log, self.k = script, log, 0

    def initialise(self) -> None:
        self.log.append((self.name, "initialise", self.status))

    def update(self):
        s = self.script[self.k % len(self.script)]
        self.k += 1
        self.log.append((self.name, "update", self.status))
        return s

    def terminate(self, new_status: Status) -> None:
        self.log.append((self.name, "terminate", self.status, new_status))


class PyTreesLeaf(_Scripted, py_trees.behaviour.Behaviour):
    """The leaf on py_trees' own tick and stop."""

    def __init__(self, name: str, script: list, log: list) -> None:
        py_trees.behaviour.Behaviour.__init__(self, name)
        self.setup_script(script, log)


class RobotLeaf(_Scripted, RobotBehaviour):
    """The same leaf on the robot's tick and stop."""

    def __init__(self, name: str, script: list, log: list) -> None:
        RobotBehaviour.__init__(self, name, types.SimpleNamespace(namespace=f"/lazy-{name}"))
        self.setup_script(script, log)


def shape(seq, sel, leaf, decorators: bool = True):
    """A tree of the robot's tree's kinds: a selector without memory over guarded sequences with
    memory, a nested selector without memory, a selector with memory, py_trees' decorators over
    a sequence of the robot's, a sequence without memory."""
    return sel("Life", memory=False, children=[
        seq("Answer", memory=True, children=[leaf("Pending?"), leaf("Answer")]),
        seq("Learn", memory=True, children=[leaf("Condition?"), leaf("Dock"), leaf("Train")]),
        sel("Explore", memory=False, children=[
            seq("Interact", memory=True, children=[
                leaf("Next"), sel("Dialogue", memory=True, children=[leaf("Nothing?"), leaf("Ask")]),
                *([py_trees.decorators.FailureIsSuccess("More", py_trees.decorators.Repeat(
                    "MoreLoop", seq("Once", memory=True, children=[leaf("Pays?"), leaf("More")]), num_success=-1))]
                  if decorators else []),
            ]),
            seq("GoLook", memory=False, children=[leaf("Go"), leaf("Look")]),
        ]),
    ])


def twins(seed: int, decorators: bool = True):
    """The same tree and scripts twice: py_trees' classes, and the robot's."""
    rng = random.Random(seed)
    names = ["Pending?", "Answer", "Condition?", "Dock", "Train", "Next", "Nothing?", "Ask", "Pays?", "More", "Go", "Look"]
    scripts = {}
    for n in names:  # each leaf ends now and then, either way
        scripts[n] = [rng.choice(CHOICES) for _ in range(rng.randint(1, 5))] + [Status.SUCCESS, Status.FAILURE]
        rng.shuffle(scripts[n])
    logs: tuple[list, list] = ([], [])
    ours = shape(composites.Sequence, composites.Selector, lambda n: RobotLeaf(n, scripts[n], logs[1]), decorators)
    theirs = shape(py_trees.composites.Sequence, py_trees.composites.Selector,
                   lambda n: PyTreesLeaf(n, scripts[n], logs[0]), decorators)
    return py_trees.trees.BehaviourTree(theirs), py_trees.trees.BehaviourTree(ours), logs


def state(tree) -> list:
    tip = tree.tip()
    return [tip.name if tip else None] + [(n.name, n.status, getattr(getattr(n, "current_child", None), "name", None))
                                          for n in tree.root.iterate()]


@pytest.mark.parametrize("seed", range(16))
def test_ticks_and_stops_as_py_trees_does(seed):
    theirs, ours, (log_theirs, log_ours) = twins(seed, decorators=seed % 2 == 0)
    statuses = set()
    for t in range(60):
        theirs.tick()
        tick_tree(ours)
        assert state(ours) == state(theirs), t
        assert log_ours == log_theirs, t
        statuses |= {n.status for n in ours.root.iterate()}
    statuses |= {entry[3] for entry in log_ours if entry[1] == "terminate"}
    assert len(log_ours) > 100 and statuses == set(Status)


def test_an_interrupt_stops_as_py_trees_does():
    theirs, ours, (log_theirs, log_ours) = twins(3)
    for _ in range(5):
        theirs.tick()
        tick_tree(ours)
    theirs.root.stop(Status.INVALID)
    ours.root.stop(Status.INVALID)
    assert state(ours) == state(theirs) and log_ours == log_theirs
    assert {n.status for n in ours.root.iterate()} == {Status.INVALID}


def test_debug_lines_are_py_trees_own_when_it_prints_them(capsys, monkeypatch):
    theirs, ours, _ = twins(5)
    monkeypatch.setattr(py_trees.logging, "level", py_trees.logging.Level.DEBUG)
    out = []
    for tree in (theirs, ours):
        for _ in range(25):
            tree.tick() if tree is theirs else tick_tree(tree)
        out.append(capsys.readouterr().out.replace("PyTreesLeaf", "Leaf").replace("RobotLeaf", "Leaf"))
    assert out[0] == out[1]
    assert ".stop(Status.RUNNING->Status.INVALID)" in out[1] and "Sequence.stop()[" in out[1]
    assert "A behaviour returned an invalid status" in out[1]
    monkeypatch.setattr(py_trees.logging, "level", py_trees.logging.Level.INFO)
    tick_tree(ours)
    quiet = capsys.readouterr().out
    assert ".stop(" not in quiet and ".stop()[" not in quiet and ".tick()" not in quiet  # not printed at INFO


def test_no_status_is_formatted_for_an_unprinted_debug_line(monkeypatch):
    theirs, ours, _ = twins(1, decorators=False)  # py_trees' decorators format theirs
    formatted = []
    plain = Status.__format__
    monkeypatch.setattr(Status, "__format__", lambda self, spec: formatted.append(self) or plain(self, spec))
    for _ in range(25):
        theirs.tick()
    assert formatted  # py_trees' own tick formats them
    formatted.clear()
    for _ in range(25):
        tick_tree(ours)
    assert formatted == []
