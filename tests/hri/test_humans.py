import io
import random
import time

import pytest

from bt_robot.errors import UserError
from bt_robot.hri import (
    HouseholdTruth,
    Human,
    SimulatedHuman,
    TerminalHuman,
    WebHuman,
    make_check_back,
    make_open,
    make_yes_no,
    parse_answer,
)
from bt_robot.live import LiveState
from bt_robot.ontology import default_ontology

ONT = default_ontology()
SCENE = [  # (object, cls, location, cls, on|in, room, cls)
    ("mug_2", "mug.o", "countertop_1", "countertop.l", "on", "kitchen_1", "kitchen.r"),
    ("mug_3", "mug.o", "shelf_1", "shelf.l", "on", "living_room_1", "living_room.r"),
    ("apple_1", "apple.o", "fridge_1", "fridge.l", "in", "kitchen_1", "kitchen.r"),
]


def test_scene_facts_lift_to_classes():
    t = HouseholdTruth.from_scene_facts(SCENE)
    assert t.tails("mug.o", "ObjInRoom") == {"kitchen.r", "living_room.r"}
    assert t.holds("mug.o", "ObjOnLoc", "countertop.l")
    assert t.holds("apple.o", "ObjInLoc", "fridge.l") and not t.holds("apple.o", "ObjOnLoc", "fridge.l")
    assert t.holds("countertop.l", "LocInRoom", "kitchen.r")


def test_bad_scene_fact_is_a_user_error():
    with pytest.raises(UserError, match="on' or 'in"):
        HouseholdTruth.from_scene_facts([("m", "mug.o", "c", "countertop.l", "under", "k", "kitchen.r")])


def test_household_truth_unites_scene_and_graph_and_prefers_the_scene():
    from bt_robot.kge.triples import load_tsv
    from bt_robot.paths import THOR_U_DIR

    t = HouseholdTruth.household() | HouseholdTruth.from_scene_facts(SCENE)
    assert len(t) > 1580  # the training split and the scene
    assert t.holds("mirror.o", "ObjInRoom", "living_room.r")  # from train.tsv
    exams = load_tsv(THOR_U_DIR / "valid.tsv") + load_tsv(THOR_U_DIR / "test.tsv")
    assert not any(HouseholdTruth.household().holds(*x) for x in exams)  # no person knows the exams
    assert t.preferred_tails("apple.o", "ObjInLoc")[0] == "fridge.l"


def test_from_scene_spec():
    from bt_robot.paths import SCENES_DIR
    from bt_robot.world.scene_io import load_scene

    spec = load_scene(SCENES_DIR / "small.yaml")
    t = HouseholdTruth.from_scene(spec)
    o = spec.objects[0]
    room_cls = spec.room(spec.location(o.location).room).cls
    assert t.holds(o.cls, "ObjInRoom", room_cls)


def _truth():
    return HouseholdTruth.household() | HouseholdTruth.from_scene_facts(SCENE)


def test_simulated_answers_after_its_delay_in_simulated_time():
    h = SimulatedHuman(_truth(), ONT, delay=(5.0, 5.0), seed=3)
    assert isinstance(h, Human)
    h.ask(make_yes_no("mug.o", "ObjInRoom", "kitchen.r", ONT), now=100.0)
    assert h.poll(104.9) is None
    text = h.poll(105.0)
    assert text is not None and parse_answer(text, make_yes_no("mug.o", "ObjInRoom", "kitchen.r", ONT), ONT).kind == "yes"
    assert h.poll(200.0) is None  # answered once


def test_silent_human_never_answers():
    h = SimulatedHuman(_truth(), ONT, silence_rate=1.0, delay=(0, 0))
    h.ask(make_open("mug.o", "ObjInRoom", ONT), 0.0)
    assert all(h.poll(t) is None for t in (0.0, 10.0, 1e6))
    assert h.log[-1].meant == "silent"


def test_same_seed_same_answers_other_seed_other_answers():
    def run(seed):
        h = SimulatedHuman(_truth(), ONT, seed=seed, delay=(0, 0), error_rate=0.3, dont_know_rate=0.2)
        out = []
        for head in ("mug.o", "apple.o", "book.o", "laptop.o", "pillow.o") * 4:
            h.ask(make_open(head, "ObjInRoom", ONT), 0)
            out.append(h.poll(0))
        return out
    assert run(1) == run(1)
    assert run(1) != run(2)


def test_rates_are_respected_roughly():
    h = SimulatedHuman(_truth(), ONT, seed=0, delay=(0, 0), error_rate=0.2, dont_know_rate=0.25)
    for _ in range(800):
        h.ask(make_yes_no("mug.o", "ObjInRoom", "kitchen.r", ONT), 0)
        h.poll(0)
    unknown = sum(a.meant == "unknown" for a in h.log) / len(h.log)
    wrong = sum(not a.truthful for a in h.log) / sum(a.meant != "unknown" for a in h.log)
    assert 0.2 < unknown < 0.3 and 0.15 < wrong < 0.25


def test_bad_rate_is_a_user_error():
    with pytest.raises(UserError, match="error_rate"):
        SimulatedHuman(_truth(), ONT, error_rate=1.5)


def test_every_simulated_phrasing_is_understood():
    """The parser and the simulated person agree on thousands of questions over all relations."""
    truth = _truth()
    h = SimulatedHuman(truth, ONT, seed=11, delay=(0, 0), dont_know_rate=0.1, error_rate=0.1)
    rng = random.Random(5)
    keys = sorted(truth.tails_of)
    wrong = []
    for _ in range(2000):
        head, rel = rng.choice(keys)
        cands = sorted(e.key for e in ONT.entities_of_kind(ONT.relation(rel).range))
        q = make_yes_no(head, rel, rng.choice(cands), ONT) if rng.random() < 0.5 else make_open(head, rel, ONT)
        h.ask(q, 0)
        text, meant = h.poll(0), h.log[-1]
        got = parse_answer(text, q, ONT)
        if (got.kind, got.entity) != (meant.meant, meant.entity):
            wrong.append((q.text, text, meant, got))
    assert not wrong, wrong[:5]


def test_typos_lead_to_a_check_back_that_the_person_confirms():
    truth = _truth()
    h = SimulatedHuman(truth, ONT, seed=2, delay=(0, 0), typo_rate=1.0)
    q = make_open("mug.o", "ObjInRoom", ONT)
    checked = 0
    for _ in range(30):
        h.ask(q, 0)
        got = parse_answer(h.poll(0), q, ONT)
        assert got.kind == "entity"
        if not got.sure:
            cb = make_check_back(got.entity, q, ONT)
            h.ask(cb, 0)
            assert parse_answer(h.poll(0), cb, ONT).kind == "yes"
            checked += 1
    assert checked > 0


def test_terminal_human_reads_a_line_without_blocking():
    inp, out = io.StringIO("no, it's in the bathroom\n"), io.StringIO()
    h = TerminalHuman(input=inp, output=out)
    q = make_yes_no("mug.o", "ObjInRoom", "kitchen.r", ONT)
    h.ask(q, 0)
    assert "Is the mug in the kitchen?" in out.getvalue()
    text = None
    for _ in range(200):
        text = h.poll(0)
        if text is not None:
            break
        time.sleep(0.01)
    assert text == "no, it's in the bathroom"
    h.close()


def test_terminal_human_at_end_of_input_stays_silent():
    h = TerminalHuman(input=io.StringIO(""), output=io.StringIO())
    h.ask(make_open("mug.o", "ObjInRoom", ONT), 0)
    for _ in range(100):
        if h.eof:
            break
        time.sleep(0.01)
    assert h.eof and h.poll(0) is None


def test_web_human_goes_through_the_live_state():
    live = LiveState()
    h = WebHuman(live)
    q = make_yes_no("mug.o", "ObjInRoom", "kitchen.r", ONT)
    h.ask(q, 0)
    assert live.question.id == q.id and live.question.kind == "yes_no"
    assert live.chat[-1].text == q.text
    assert h.poll(0) is None
    assert live.submit_answer(q.id, "yep")
    assert h.poll(1) == "yep"
    assert live.question is None and live.chat[-1].speaker == "human"
    assert h.poll(2) is None


def test_closed_world_says_no_where_the_open_world_does_not_know():
    q = make_yes_no("mug.o", "OperatesOn", "apple.o", ONT)
    truth = HouseholdTruth.from_scene_facts(SCENE)  # nothing about what a mug operates on
    open_ = SimulatedHuman(truth, ONT, delay=(0, 0))
    closed = SimulatedHuman(truth, ONT, delay=(0, 0), closed_world=True, correction_rate=1.0)
    open_.ask(q, 0)
    closed.ask(q, 0)
    assert parse_answer(open_.poll(0), q, ONT).kind == "unknown"
    assert parse_answer(closed.poll(0), q, ONT).kind == "no"
    closed.ask(make_open("mug.o", "OperatesOn", ONT), 0)
    assert closed.log[-1].meant == "unknown"


def test_web_human_without_echo_leaves_the_chat_to_the_caller():
    live = LiveState()
    h = WebHuman(live, echo=False)
    q = make_open("mug.o", "ObjInRoom", ONT)
    h.ask(q, 0)
    live.submit_answer(q.id, "kitchen")
    assert h.poll(0) == "kitchen" and live.chat == [] and live.question is None


def test_household_graph_file_skips_blank_and_comment_lines_and_names_a_bad_line(tmp_path):
    from bt_robot.errors import DataFileError

    good = tmp_path / "g.tsv"
    good.write_text("# a comment\nmug.o\tObjInRoom\tkitchen.r\n\ncountertop.l\tLocInRoom\tkitchen.r\n")
    t = HouseholdTruth.from_tsv(good)
    assert len(t) == 2 and t.holds("mug.o", "ObjInRoom", "kitchen.r") and t.primary == {}
    bad = tmp_path / "bad.tsv"
    bad.write_text("mug.o\tObjInRoom\tkitchen.r\nmug.o ObjInRoom kitchen.r\n")
    with pytest.raises(DataFileError) as err:
        HouseholdTruth.from_tsv(bad)
    assert err.value.line == 2 and "bad.tsv" in str(err.value)
    with pytest.raises(UserError, match="household graph file missing"):
        HouseholdTruth.from_tsv(tmp_path / "none.tsv")


def test_a_terminal_persons_wait_returns_when_the_answer_is_read_not_before():
    import os
    import threading

    from bt_robot.hri import make_yes_no

    r, w = os.pipe()
    human = TerminalHuman(input=os.fdopen(r, "r"), output=io.StringIO())
    t0 = time.monotonic()
    human.wait(5.0)  # no question yet: nothing to wait for
    assert time.monotonic() - t0 < 4.0
    q = make_yes_no("mug.o", "ObjInRoom", "kitchen.r", default_ontology(), id="q1")
    human.ask(q, 0.0)
    writer = threading.Timer(0.2, lambda: os.write(w, b"yes\n"))
    writer.start()
    t0 = time.monotonic()
    human.wait(5.0)  # blocks until the reader thread has the line, then returns at once
    waited = time.monotonic() - t0
    assert 0.1 < waited < 4.0 and human.poll(0.0) == "yes"
    writer.join()
    os.close(w)
    human.close()
