"""The exams: no person teaches them, nothing of the prior is held out, a real run never trains on them."""

import json
import subprocess
import sys

import pytest

from bt_robot.exam import build_exam
from bt_robot.hri import SimulatedHuman, make_open, make_yes_no
from bt_robot.hri.truth import HouseholdTruth
from bt_robot.kge.triples import load_tsv
from bt_robot.ontology import default_ontology
from bt_robot.paths import SCENES_DIR, THOR_U_DIR
from bt_robot.robot import prior_subset
from bt_robot.world.scene_io import load_scene

SPLITS = {s: load_tsv(THOR_U_DIR / f"{s}.tsv") for s in ("train", "valid", "test")}


def _exam(scene="default", share=0.42, seed=0, prior_share=0.5):
    spec = load_scene(SCENES_DIR / f"{scene}.yaml")
    prior = prior_subset(SPLITS["train"], prior_share)
    exam = build_exam({o.cls for o in spec.objects}, spec.class_facts(), SPLITS["train"], SPLITS["valid"],
                      SPLITS["test"], prior, share, seed)
    return spec, prior, exam


def test_the_home_exam_holds_nothing_of_the_prior_and_has_a_fixed_size():
    spec, prior, exam = _exam()
    assert not set(exam.home) & set(prior)
    assert len(exam.home) == -(-42 * exam.home_pool // 100) >= 100  # ceil(0.42 * pool), and at least 100
    classes = {o.cls for o in spec.objects}
    assert all(h in classes for h, _, _ in exam.home)  # about the things of this home
    assert not set(exam.home) & (set(exam.general) | set(exam.valid))


def test_an_exam_triple_the_scene_shows_belongs_to_the_home():
    spec, _, exam = _exam()
    shown = spec.class_facts()
    assert exam.scene_shown == len((set(SPLITS["valid"]) | set(SPLITS["test"])) & shown) > 0
    assert not set(exam.general) & shown and not set(exam.valid) & shown
    assert len(exam.general) == len(set(SPLITS["test"]) - shown)


def test_the_home_exam_depends_on_the_seed_only():
    import os
    import random

    spec, prior, exam = _exam(seed=3)
    rng = random.Random(1)

    def shuffled(xs):
        xs = list(xs)
        return rng.sample(xs, len(xs))

    # the order its inputs come in does not count ...
    again = build_exam(shuffled({o.cls for o in spec.objects}), shuffled(spec.class_facts()), shuffled(SPLITS["train"]),
                       shuffled(SPLITS["valid"]), shuffled(SPLITS["test"]), shuffled(prior), 0.42, 3)
    assert again == exam
    # ... nor the process (another interpreter, its own string hashing, draws the same) ...
    code = ("import json, sys; sys.argv = ['x']; from tests.test_exam import _exam; "
            "print(json.dumps([list(t) for t in _exam(seed=3)[2].home]))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONHASHSEED": "12345"}, cwd=str(SCENES_DIR.parent))
    assert json.loads(out.stdout) == [list(t) for t in exam.home]
    # ... while the seed does
    other = _exam(seed=4)[2]
    assert other.home != exam.home and len(other.home) == len(exam.home)


@pytest.mark.parametrize("kind,error_rate", [("yes_no", 0.0), ("open", 0.0), ("yes_no", 0.3), ("open", 0.3)])
@pytest.mark.parametrize("closed_world", [True, False])
def test_the_simulated_person_never_tells_an_exam_triple(kind, error_rate, closed_world):
    """Every question the robot could ask about the home's classes, every candidate tail: she never
    names a withheld triple, nor confirms one but by mistake; and she answers a guess of one as a
    person who never heard of the exam answers it (the same seed, the same words), so no rule can
    tell where the exams lie from her answers (this fails when the person knows the exams again,
    or says "I don't know" to an exam triple only)."""
    from bt_robot.hri.truth import HouseholdTruth as T

    onto = default_ontology()
    spec, _, exam = _exam()
    truth = HouseholdTruth.household(spec, withheld=exam.withheld)
    blind = T(tails_of=truth.tails_of, primary=truth.primary)  # the same beliefs; the exam never heard of

    def person(t):
        return SimulatedHuman(t, onto, seed=1, closed_world=closed_world, dont_know_rate=0.0, correction_rate=1.0,
                              error_rate=error_rate)  # a wrong answer must not name an exam tail either

    she, other = person(truth), person(blind)
    withheld = exam.withheld
    told, named = set(), set()
    meant_on_exam: dict[str, int] = {}
    for cls in sorted({o.cls for o in spec.objects} & set(onto.entities)):
        for rel in onto.relations_with_domain(onto.kind_of(cls)):
            if kind == "open":
                questions = [make_open(cls, rel.name, onto)]
            else:
                questions = [make_yes_no(cls, rel.name, e.key, onto) for e in onto.entities_of_kind(rel.range)]
            for q in questions:
                a, b = she.answer_for(q), other.answer_for(q)
                if q.kind == "yes_no" and (q.head, q.relation, q.tail) in withheld:
                    meant_on_exam[a.meant] = meant_on_exam.get(a.meant, 0) + 1
                if error_rate == 0:
                    assert (a.text, a.meant, a.entity) == (b.text, b.meant, b.entity), q.text
                if a.entity is not None and a.truthful:  # confirmed, named, or given as the right answer after a no
                    told.add((q.head, q.relation, a.entity))
                if a.entity is not None and (q.kind == "open" or a.meant == "no"):
                    named.add((q.head, q.relation, a.entity))
    assert not told & withheld and not named & withheld
    if kind == "yes_no":
        assert sum(meant_on_exam.values()) > 50  # the check did meet exam triples
        assert meant_on_exam.get("no", 0) > 25  # answered as false guesses are, not "I don't know"
        if error_rate == 0:
            assert set(meant_on_exam) <= {"no", "unknown"}


@pytest.mark.slow
def test_a_real_run_never_teaches_nor_trains_on_an_exam(tmp_path):
    run_dir = tmp_path / "run"
    cmd = [sys.executable, "-m", "bt_robot.cli", "run", "--no-render", "--scene", "small", "--sessions", "2",
           "--facts-per-session", "6", "--seed", "5", "--run-dir", str(run_dir)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    facts = [json.loads(line) for line in (run_dir / "facts.jsonl").read_text().splitlines()]
    taught = {(f["head"], f["relation"], f["tail"]) for f in facts if f["source"] != "prior"}
    assert len(taught) >= 12
    exam = {t for name in ("home", "general", "valid") for t in load_tsv(run_dir / "exam" / f"{name}.tsv")}
    assert exam and not taught & exam
    shown = load_scene(SCENES_DIR / "small.yaml").class_facts()  # the home's own facts may be told
    assert taught & (set(SPLITS["valid"]) | set(SPLITS["test"])) <= shown
    triples = [(f["head"], f["relation"], f["tail"]) for f in facts]
    assert len(triples) == len(set(triples))  # each fact once: a known fact is an answer, not a new fact
    prior = {t for t, f in zip(triples, facts) if f["source"] == "prior"}
    assert not prior & set(load_tsv(run_dir / "exam" / "home.tsv"))
    records = [json.loads(line) for line in (run_dir / "sessions.jsonl").read_text().splitlines()]
    assert [r["session"] for r in records] == [0, 1, 2] and all(r["exam_taught"] == 0 for r in records)
    assert all(r["home_exam"]["n"] > 0 for r in records)
    qa = [json.loads(line) for line in (run_dir / "qa.jsonl").read_text().splitlines()]
    affirmed = [q for q in qa if q["fact"] and tuple(q["fact"]) in prior]
    assert sum(r.get("affirmed", 0) for r in records[1:]) >= len(affirmed)  # counted, not trained again


@pytest.mark.slow
def test_the_seed_protocol_trains_no_session_on_another_sessions_exam(tmp_path):
    out = tmp_path / "seed"
    cmd = [sys.executable, "-m", "bt_robot.cli", "experiment", "seed", "--scene", "small", "--facts", "8",
           "--seed", "2", "--out", str(out), "--quiet"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    from bt_robot.tsv import read_tsv  # a split may be empty

    split = {(i, name): {t for _, t in read_tsv(out / "splits" / f"S{i}_{name}.tsv")}
             for i in range(1, 7) for name in ("train", "valid", "test")}
    for i in range(1, 7):
        for j in range(1, 7):
            assert not split[(i, "train")] & (split[(j, "valid")] | split[(j, "test")]), (i, j)
    home = set(load_tsv(out / "robot_run" / "exam" / "home.tsv"))
    assert split[(1, "test")] and split[(1, "test")] <= home  # S1 is examined on the run's home exam
    assert "## Table 2: MRR" in (out / "tables.md").read_text()


@pytest.mark.slow
def test_a_real_run_with_a_noisy_household_holds_only_what_it_believes(tmp_path):
    """Two simulated people, each wrong one answer in five: what the robot holds true is what it
    believes; what it doubts is kept as answers with their belief; who said what is recorded."""
    run_dir = tmp_path / "run"
    cmd = [sys.executable, "-m", "bt_robot.cli", "run", "--no-render", "--scene", "small", "--sessions", "1",
           "--facts-per-session", "8", "--seed", "5", "--household", "2", "--human-error-rate", "0.2",
           "--run-dir", str(run_dir)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    facts = [json.loads(line) for line in (run_dir / "facts.jsonl").read_text().splitlines()]
    held = {(f["head"], f["relation"], f["tail"]) for f in facts if f["new"]}
    lines = [json.loads(line) for line in (run_dir / "beliefs.jsonl").read_text().splitlines()]
    rows = {(r["head"], r["relation"], r["tail"]): r for r in lines if "head" in r}
    people = {r["person"]: r for r in lines if "person" in r}
    assert len(held) >= 3  # the small apartment may run out of questions first: the session then trains on what it has
    assert held == {t for t, r in rows.items() if r["status"] == "held"}  # facts.jsonl: what it holds true
    assert all(rows[t]["belief"] >= 0.5 for t in held)
    doubted = [r for r in rows.values() if r["status"] in ("doubted", "disbelieved")]
    assert doubted and all(r["belief"] < 0.95 for r in doubted)
    qa = [json.loads(line) for line in (run_dir / "qa.jsonl").read_text().splitlines()]
    assert {q["person"] for q in qa} == {"person_1", "person_2"} == set(people)
    assert any(q["fact"] is None and any(c[3] for c in q["claims"]) for q in qa)  # a yes that made no fact
    assert "verify guess" in done.stdout  # a doubted answer asked again
    check = subprocess.run([sys.executable, "-m", "bt_robot.cli", "check", str(run_dir)], capture_output=True, text=True)
    assert check.returncode == 0, check.stdout[-2000:]


@pytest.mark.slow
def test_a_person_who_says_yes_to_everything_is_not_believed(tmp_path):
    """The issue's case: `yes | bt-robot run --human terminal ...` stored 15 of 15 guesses as facts."""
    run_dir = tmp_path / "run"
    # the default apartment (the small one can run out of questions: 15 to 21 said yes there, by
    # how the wall-clock answers fall between ticks), a tick budget the run always uses up
    cmd = [sys.executable, "-m", "bt_robot.cli", "run", "--no-render", "--scene", "default", "--sessions", "1",
           "--human", "terminal", "--max-ticks", "4000", "--seed", "3", "--run-dir", str(run_dir),
           "--relation-rule", "least_known"]  # guesses to say yes to (gain's open questions get "Sorry, ...")
    done = subprocess.run(cmd, input="yes\n" * 6000, capture_output=True, text=True, timeout=600)
    assert done.returncode in (0, 3), done.stdout[-2000:] + done.stderr[-2000:]
    lines = [json.loads(line) for line in (run_dir / "beliefs.jsonl").read_text().splitlines()]
    rows = [r for r in lines if "head" in r]
    (person,) = [r for r in lines if "person" in r]
    said_yes = [r for r in rows if r["support"] > 0]
    assert len(said_yes) >= 20
    from bt_robot.world import load_scene

    truth = {t for split in ("train", "valid", "test") for t in load_tsv(THOR_U_DIR / f"{split}.tsv")}
    truth |= set(load_scene(SCENES_DIR / "default.yaml").class_facts())
    held = [(r["head"], r["relation"], r["tail"]) for r in said_yes if r["status"] == "held"]
    false_said = [r for r in said_yes if (r["head"], r["relation"], r["tail"]) not in truth]
    assert len(false_said) >= len(said_yes) // 2  # most of what she said yes to is false ...
    assert not [t for t in held if t not in truth]  # ... and none of it is held (before: every one a fact)
    assert len(held) <= len(said_yes) // 3  # what is held, the robot's own evidence holds (its sightings)
    assert person["specificity"] < 0.4  # found out: says yes to what is false (a truthful person's is about 0.9)
