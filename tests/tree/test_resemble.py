"""A new class starts near the classes it resembles: the pure scores alone, then phase A's call
over a real in-memory KB and a real embedding."""

from __future__ import annotations

import pytest
import torch

from bt_robot.errors import UserError
from bt_robot.kb.records import Fact
from bt_robot.tree import phases
from bt_robot.tree.resemble import ClassEvidence, evidence, like_for, neighbours, resemblance
from bt_robot.world import Detection

from .fakes import FakeWorld, ScriptedHuman

KITCHEN = frozenset({"kitchen.r", "countertop.l"})


def test_resemblance_weighs_places_size_and_facts() -> None:
    new = ClassEvidence(KITCHEN, 0.10, frozenset({("ObjCanBe", "washed.a")}))
    same_place = ClassEvidence(frozenset({"kitchen.r", "countertop.l", "sink.l"}))
    half_place = ClassEvidence(frozenset({"kitchen.r"}))
    elsewhere = ClassEvidence(frozenset({"bathroom.r"}))
    assert resemblance(new, same_place) == pytest.approx(1.0)  # both of its places
    assert resemblance(new, half_place) == pytest.approx(0.5)
    assert resemblance(new, elsewhere) == 0.0
    assert resemblance(new, ClassEvidence(size=0.20)) == pytest.approx(0.5 * 0.5)  # size min/max, weight 0.5
    assert resemblance(new, ClassEvidence(facts=frozenset({("ObjCanBe", "washed.a")}))) == pytest.approx(1.0)
    assert resemblance(ClassEvidence(), same_place) == 0.0  # no evidence: resembles nothing


def test_neighbours_are_the_best_k_with_their_scores() -> None:
    new = ClassEvidence(KITCHEN, 0.10)
    known = {"a.o": ClassEvidence(KITCHEN, 0.10), "b.o": ClassEvidence(frozenset({"kitchen.r"})),
             "c.o": ClassEvidence(frozenset({"bathroom.r"})), "d.o": ClassEvidence(KITCHEN, 0.40)}
    got = neighbours(new, known, k=2)
    assert [n for n, _ in got] == ["a.o", "d.o"]
    assert got[0][1] == pytest.approx(1.5) and got[1][1] == pytest.approx(1.0 + 0.5 * 0.25)
    assert [n for n, _ in neighbours(new, known)] == ["a.o", "d.o", "b.o"]  # c.o shares nothing
    assert neighbours(ClassEvidence(), known) == []


def test_evidence_reads_places_from_facts_and_sightings() -> None:
    ev = evidence([("mug.o", "ObjOnLoc", "countertop.l"), ("mug.o", "ObjCanBe", "washed.a")],
                  [("mug.o", "kitchen.r", "table.l", 0.1), ("mug.o", "kitchen.r", "table.l", 0.3),
                   ("vase.o", "living_room.r", "sofa.l", None)])
    assert ev["mug.o"].places == {"countertop.l", "kitchen.r", "table.l"}
    assert ev["mug.o"].size == pytest.approx(0.2)
    assert ev["mug.o"].facts == {("ObjOnLoc", "countertop.l"), ("ObjCanBe", "washed.a")}
    assert ev["vase.o"].size is None and ev["vase.o"].facts == frozenset()


def _sighting(label: str) -> Detection:
    return Detection(label, "mug_1", (10, 10, 20, 20), 400, (1.5, 3.6, 0.95), 0.9, "countertop_1", "kitchen_1", "on")


@pytest.mark.parametrize("init", ["resemblance", "random"])
def test_phase_a_starts_a_new_class_at_its_neighbours_mean(make_robot, init: str) -> None:
    ctx, _, _ = make_robot(FakeWorld(), ScriptedHuman([]), new_class_init=init)
    ctx.kb.add_facts([Fact("mug.o", "ObjOnLoc", "countertop.l", "prior"), Fact("mug.o", "ObjInRoom", "kitchen.r", "prior"),
                      Fact("apple.o", "ObjInRoom", "kitchen.r", "prior"),
                      Fact("vase.o", "ObjOnLoc", "sofa.l", "prior")])
    det = _sighting("gadget.o")
    phases.observe(ctx, det, 1, "d1")
    like = like_for(ctx, "gadget.o", det)
    assert phases.ensure_entity(ctx, "gadget.o", det)
    ent, idx = ctx.learner.model.ent.detach(), ctx.learner.ent_vocab.index
    if init == "random":
        assert like is None
        return
    assert like is not None
    near = dict(like["gadget.o"])
    assert set(near) == {"mug.o", "apple.o"}  # on the counter in the kitchen; in the kitchen (the vase: on the sofa)
    assert near["mug.o"] > near["apple.o"]
    mean = sum(w * ent[idx[n]] for n, w in near.items()) / sum(near.values())
    assert torch.allclose(ent[idx["gadget.o"]], mean, atol=1e-6)


def test_the_setting_is_checked() -> None:
    from bt_robot.config import RunConfig

    with pytest.raises(UserError, match="run.new_class_init"):
        RunConfig(new_class_init="nearby").validate()
