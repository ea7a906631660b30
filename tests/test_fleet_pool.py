"""A fleet's pooled facts in one home: what is taken in, what is left out, what is trained on."""

from __future__ import annotations

import json
from types import SimpleNamespace

import pytest

from bt_robot.errors import UserError
from bt_robot.fleet.pool import read_pooled, take_pooled, write_pooled
from bt_robot.fleet.shared import PooledFact, is_general
from bt_robot.kb import KnowledgeBase
from bt_robot.kb.records import Fact
from bt_robot.sessions import SessionManager


def test_only_general_relations_are_shared_where_a_home_keeps_things_is_not():
    assert is_general("HasMat") and is_general("ObjUsedTo") and is_general("ObjhasState")
    assert not any(is_general(r) for r in ("ObjInRoom", "ObjInLoc", "ObjOnLoc", "LocInRoom"))


def test_a_pooled_file_reads_back_what_was_written(tmp_path):
    facts = [PooledFact("mug.o", "HasMat", "ceramic.m", ("home_1/ana",)),
             PooledFact("book.o", "HasMat", "paper.m", ("home_1/ana", "home_2/bo"))]
    assert write_pooled(tmp_path / "pooled.jsonl", facts) == 2
    assert read_pooled(tmp_path / "pooled.jsonl") == facts


@pytest.mark.parametrize("line, says", [
    ('{"head": "mug.o", "relation": "HasMat"}', "pooled.jsonl:2: not a pooled fact (KeyError"),
    ("{not json", "pooled.jsonl:2: not a pooled fact (JSONDecodeError"),
    ('{"head": "mug.o", "relation": "ObjInRoom", "tail": "kitchen.r"}', "pooled.jsonl:2: ObjInRoom says where a home"),
    ('{"head": "mug.o", "relation": "IsBlue", "tail": "kitchen.r"}', "pooled.jsonl:2:"),
])
def test_a_damaged_or_private_pooled_line_is_an_error_naming_file_and_line(tmp_path, line, says):
    path = tmp_path / "pooled.jsonl"
    path.write_text(json.dumps({"head": "mug.o", "relation": "HasMat", "tail": "ceramic.m"}) + "\n" + line + "\n")
    with pytest.raises(UserError) as err:
        read_pooled(path)
    assert says in str(err.value)


def test_a_home_holds_the_new_pooled_facts_as_fleet_facts_less_its_exam_and_what_it_holds(tmp_path):
    pooled = tmp_path / "pooled.jsonl"
    write_pooled(pooled, [PooledFact("mug.o", "HasMat", "ceramic.m", ("home_1/ana",)),  # new
                          PooledFact("book.o", "HasMat", "paper.m", ("home_1/ana",)),  # held already (prior)
                          PooledFact("knife.o", "ObjUsedTo", "slice.a", ("home_2/bo",)),  # an exam triple
                          PooledFact("pot.o", "ObjhasState", "clean.s", ("home_2/bo", "home_1/ana"))])  # new
    with KnowledgeBase.open(tmp_path / "kb") as kb:
        kb.add_prior([("book.o", "HasMat", "paper.m")])
        kb.begin_session(2)
        line = take_pooled(kb, pooled, 2, withheld=[("knife.o", "ObjUsedTo", "slice.a")])
        assert "4 pooled facts" in line and "2 new" in line and "1 already held" in line and "1 left out (exam)" in line
        held = kb.fact_rows(sources=["fleet"])
        assert [(h, r, t, s) for h, r, t, _, s in held] == [("mug.o", "HasMat", "ceramic.m", 2),
                                                             ("pot.o", "ObjhasState", "clean.s", 2)]
        assert kb.known_tails("mug.o", "HasMat") == {"ceramic.m"}  # held: the robot will not ask about it
        assert {f.person for f in kb.facts_about("pot.o") if f.source == "fleet"} == {"home_2/bo"}
        again = take_pooled(kb, pooled, 3, withheld=[("knife.o", "ObjUsedTo", "slice.a")])  # a resume
        assert "0 new" in again and "3 already held" in again  # nothing twice
        # the session trains on them beside its people's facts; the exams count them as taught
        kb.add_fact(Fact("apple.o", "HasMat", "food.m", "human-confirmed", session=2))
        exam = SimpleNamespace(home=(("pot.o", "ObjhasState", "clean.s"),), general=(), valid=(),
                               withheld=frozenset({("pot.o", "ObjhasState", "clean.s")}))
        sm = SessionManager(SimpleNamespace(kb=kb), tmp_path, exam, [], use_valid=False)
        rows = kb.fact_rows()
        own = set(sm.human_facts(2, rows))
        assert own == {("apple.o", "HasMat", "food.m")}
        assert sm.fleet_facts(2, rows, own) == [("mug.o", "HasMat", "ceramic.m"), ("pot.o", "ObjhasState", "clean.s")]
        home, _, taught = sm.exam_now(rows)
        assert home == [] and taught == 1


def test_a_resume_knows_the_pooled_facts_the_live_dialogue_knew(tmp_path):
    """A correction naming a tail a fleet pooled closes its (class, relation) live (the robot knew
    it); the memory a resume rebuilds from the KB must close it too: both sides are checked, the
    live one through the tree's own write (phases.store_answer) and the resumed one from the KB."""
    import random
    from datetime import datetime, timezone

    from bt_robot.config import RunConfig
    from bt_robot.hri.questions import make_yes_no
    from bt_robot.ontology import default_ontology
    from bt_robot.tree import RobotContext, phases
    from bt_robot.tree.context import Guess
    from bt_robot.tree.dialogue import DialogueMemory

    t0 = datetime(2026, 1, 5, 8, tzinfo=timezone.utc)
    onto = default_ontology()
    with KnowledgeBase.open(tmp_path / "kb", onto) as kb:
        kb.begin_session(1)
        kb.add_facts([Fact("mug.o", "HasMat", "ceramic.m", "fleet", session=1, person="home_1/ana")])
        ctx = RobotContext(config=RunConfig(), ontology=onto, world=SimpleNamespace(clock=SimpleNamespace(now=t0)),
                           kb=kb, learner=SimpleNamespace(), human=SimpleNamespace(name="bo"),
                           trainer=SimpleNamespace(), log=lambda s: None, rng=random.Random(0))
        q = make_yes_no("mug.o", "HasMat", "plastic.m", onto)  # "Is a mug made of plastic?" "no, ceramic"
        phases.store_answer(ctx, q, "no, ceramic", "corrected", ("mug.o", "HasMat", "ceramic.m"), t0,
                            Guess("mug.o", "HasMat", "plastic.m", 0.3, "embedding", None, None))
        assert kb.fact_rows(sources=["human-corrected"]) == []  # held already: kept as an answer, not a new fact
        live = ctx.memory
        resumed = DialogueMemory.from_kb(kb)
    for memory in (live, resumed):  # the live dialogue knew the pooled tail, and so does the resume
        assert ("mug.o", "HasMat") in memory.complete
        assert ("mug.o", "HasMat", "plastic.m") in memory.rejected
    # the rest alike too ("asked" is counted live when phase A chooses the question, not run here)
    state = ("rejected", "undecided", "unanswerable", "complete", "dont_know", "retries", "retries_answered")
    assert {k: getattr(resumed, k) for k in state} == {k: getattr(live, k) for k in state}
