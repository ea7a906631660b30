"""Property tests (hypothesis) of what people type and what files hold: answers, `ask` questions,
scene files, TSV files, config files, SPARQL. The property: a correct result, or a clear one-line
error (exit status 2 from the CLI); never a traceback, never a hang, never a change to stored data.
Example counts are modest, so the suite stays within minutes."""

from __future__ import annotations

import contextlib
import io
import math
import string

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bt_robot.cli import main
from bt_robot.errors import UserError

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                            HealthCheck.too_slow])
# people's text: letters, digits, punctuation, spaces, and the odd control or non-ASCII character
TEXT = st.text(alphabet=st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=120)
WORDY = st.text(alphabet=string.ascii_letters + string.digits + " ,.'?!-_\"", max_size=80)


def _cli(args: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(args)
        except SystemExit as exc:  # argparse: a text that looks like an option
            rc = exc.code
    return rc, out.getvalue(), err.getvalue()


def _clear_error(rc: int, err: str) -> None:
    assert rc in (0, 2), (rc, err)
    assert "Traceback" not in err
    if rc == 2 and err.strip():
        assert len([ln for ln in err.strip().splitlines() if ln.startswith("bt-robot")]) >= 1


# ---- answers -----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def ontology():
    from bt_robot.ontology import default_ontology

    return default_ontology()


@SETTINGS
@given(text=st.one_of(TEXT, WORDY, st.sampled_from(["yes", "no", "nope, the bathroom", "I don't know", "the kitchen",
                                                     "yes yes no", "no no", "", "   ", "kitchen?!"])),
       which=st.integers(0, 2))
def test_any_answer_parses_to_a_known_kind(ontology, text, which):
    from bt_robot.hri import make_check_back, make_open, make_yes_no, parse_answer
    from bt_robot.hri.answers import ANSWER_KINDS

    yes_no = make_yes_no("mug.o", "ObjInRoom", "kitchen.r", ontology, id="q1")
    q = [yes_no, make_open("mug.o", "HasMat", ontology, id="q2"), make_check_back("bathroom.r", yes_no, ontology, id="q3")][which]
    got = parse_answer(text, q, ontology)
    assert got.kind in ANSWER_KINDS
    assert got.text == text
    if got.entity is not None and not got.new:
        assert got.entity in ontology.entities


# ---- ask ---------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    from datetime import datetime, timezone

    from bt_robot.kb import Fact, KnowledgeBase, Observation

    d = tmp_path_factory.mktemp("props") / "run"
    with KnowledgeBase.open(d / "kb") as kb:
        kb.add_prior([("mug.o", "ObjInRoom", "kitchen.r"), ("mug.o", "HasMat", "ceramic.m")])
        kb.begin_session(1)
        t = datetime(2026, 3, 1, 9, 0, tzinfo=timezone.utc)
        kb.record_observation(Observation("mug_1", "mug.o", "countertop_1", "countertop.l", "kitchen_1", "kitchen.r",
                                          "on", t, (1.0, 2.0, 0.9), "head_camera", 0.9, None, "det-1"))
        kb.add_fact(Fact("mug.o", "ObjOnLoc", "countertop.l", "human-confirmed", time=t, person="Anna"))
    return d


def _count(run_dir) -> int:
    from bt_robot.kb import KnowledgeBase

    with KnowledgeBase.open(run_dir / "kb", create=False, read_only=True) as kb:
        return int(kb.query("SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?s ?p ?o } }").rows[0][0])


@SETTINGS
@given(text=st.one_of(WORDY, TEXT, st.sampled_from(["where is the mug?", "where did you see my keys?",
                                                     "what is a mug made of?", "mug\"} ; DROP ALL ; #",
                                                     "where is the <script>?", "what is a kettle used for?"])))
def test_any_question_to_ask_gets_an_answer_or_a_clear_error(run_dir, text):
    before = _count(run_dir)
    rc, out, err = _cli(["ask", "--run", str(run_dir), "--", text] if text.startswith("-") else
                        ["ask", "--run", str(run_dir), text])
    _clear_error(rc, err)
    if rc == 0:
        assert out.strip()
    assert _count(run_dir) == before


# ---- SPARQL ------------------------------------------------------------------------------------
SPARQL_PARTS = st.sampled_from(["SELECT", "ASK", "CONSTRUCT", "DESCRIBE", "WHERE", "{", "}", "(", ")", "?s", "?p",
                                "?o", "GRAPH", "?g", ".", "FILTER", "BIND", "AS", "SERVICE", "LOAD", "DROP", "ALL",
                                "INSERT", "DATA", "DELETE", "<http://x/y>", '"lit"', "'q'", "#", "\n", "LIMIT", "5",
                                "bt:ObjInRoom", "ent:mug.o", "COUNT(*)", "OPTIONAL", "UNION", "SELEC", "ORDER BY"])


@SETTINGS
@given(text=st.one_of(st.lists(SPARQL_PARTS, max_size=30).map(" ".join), TEXT,
                      st.integers(0, 200).map(lambda d: "SELECT * WHERE { " + "{ " * d + "?s ?p ?o " + "} " * d + "}")),
       fmt=st.sampled_from(["table", "json", "csv"]))
def test_any_sparql_text_gives_a_result_or_a_clear_error_and_changes_nothing(run_dir, text, fmt):
    before = _count(run_dir)
    args = ["sparql", str(run_dir), "--format", fmt, "--timeout", "20"]
    rc, out, err = _cli(args + ["--", text])
    _clear_error(rc, err)
    assert _count(run_dir) == before


def test_page_queries_never_raise(run_dir):
    from bt_robot.kb import KnowledgeBase
    from bt_robot.kb.safety import PageQueries

    with KnowledgeBase.open(run_dir / "kb", create=False) as kb:
        page = PageQueries(kb, seconds=10)

        @SETTINGS
        @given(text=st.one_of(st.lists(SPARQL_PARTS, max_size=30).map(" ".join), TEXT))
        def check(text):
            assert isinstance(page(text), str)

        check()


# ---- scene files -------------------------------------------------------------------------------
def _small() -> str:
    from bt_robot.world import SMALL_SCENE

    return SMALL_SCENE.read_text()


VALUES = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr), st.integers(-10**9, 10**9).map(str),
                   WORDY.map(lambda s: '"' + s.replace('"', "") + '"'), st.sampled_from(["[]", "{}", "null", "*x", "&x 1",
                                                                                           "[1, 2", "~", "- a"]))


@SETTINGS
@given(data=st.data())
def test_any_edited_scene_loads_or_says_file_and_line(tmp_path, data):
    import re

    from bt_robot.world import load_scene
    from bt_robot.world.scene import SceneError

    text = _small()
    numbers = list(re.finditer(r"-?\d+(\.\d+)?", text))
    for _ in range(data.draw(st.integers(1, 3))):
        m = data.draw(st.sampled_from(numbers))
        text = text[:m.start()] + data.draw(VALUES) + text[m.end():]
        numbers = list(re.finditer(r"-?\d+(\.\d+)?", text))
        if not numbers:
            break
    p = tmp_path / "s.yaml"
    p.write_text(text, encoding="utf-8")
    try:
        spec = load_scene(p)
    except SceneError as exc:
        assert str(exc).startswith(str(p)) and "\n" not in str(exc).strip()
        return
    for r in spec.rooms:
        assert all(math.isfinite(v) for v in r.rect)
    for loc in spec.locations:
        assert all(math.isfinite(v) and v > 0 for v in loc.size)


@SETTINGS
@given(text=TEXT)
def test_any_text_as_a_scene(tmp_path, text):
    from bt_robot.world.scene import SceneError
    from bt_robot.world.scene_io import parse_scene

    try:
        parse_scene(text, tmp_path / "t.yaml")
    except SceneError:
        pass


# ---- TSV ---------------------------------------------------------------------------------------
@SETTINGS
@given(text=st.text(alphabet=st.sampled_from(list("ab.o\t \n\r#\u2028\x85\x0c") + ["R", "é"]), max_size=200))
def test_any_tsv_text_reads_or_says_file_and_line(tmp_path, text):
    from bt_robot.errors import DataFileError
    from bt_robot.tsv import read_tsv

    p = tmp_path / "x.tsv"
    p.write_bytes(text.encode("utf-8"))
    try:
        rows = read_tsv(p)
    except DataFileError as exc:
        assert str(exc).startswith(f"{p}:") and exc.line is not None
        assert exc.line <= text.count("\n") + 1  # a line number of the file, counted at newlines
        return
    lines = text.split("\n")
    for lineno, triple in rows:
        assert len(triple) == 3 and all(triple)
        assert all(field in lines[lineno - 1] for field in triple)


# ---- config files ------------------------------------------------------------------------------
def _toml(v) -> str:
    from bt_robot.checks import toml_value as _toml_value

    if isinstance(v, float) and math.isnan(v):
        return "nan"
    if isinstance(v, float) and math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return _toml_value(v)


CONFIG_VALUES = st.one_of(st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
                          WORDY, st.lists(st.floats(-10, 10), max_size=3))


@SETTINGS
@given(values=st.dictionaries(st.sampled_from(["sessions", "tick_seconds", "seed", "scene", "human_delay", "prior_share",
                                               "human_closed_world", "condition", "facts_per_session", "max_ticks",
                                               "holdout", "answer_timeout", "relation_rule", "sesions"]),
                              CONFIG_VALUES, max_size=4),
       world=st.dictionaries(st.sampled_from(["render", "camera_width", "max_speed"]), CONFIG_VALUES, max_size=2))
def test_any_config_loads_with_its_types_or_says_file_key_and_type(tmp_path, values, world):
    import dataclasses
    import typing

    from bt_robot.config import RunConfig, load_config

    p = tmp_path / "c.toml"
    p.write_text("[run]\n" + "".join(f"{k} = {_toml(v)}\n" for k, v in values.items())
                 + "[world]\n" + "".join(f"{k} = {_toml(v)}\n" for k, v in world.items()), encoding="utf-8")
    try:
        cfg = load_config(p)
    except UserError as exc:
        assert str(exc).startswith(str(p)) and "\n" not in str(exc)
        return
    hints = typing.get_type_hints(RunConfig)
    for f in dataclasses.fields(RunConfig):
        v = getattr(cfg, f.name)
        tp = hints[f.name]
        if tp is int:
            assert isinstance(v, int) and not isinstance(v, bool)
        elif tp is float:
            assert isinstance(v, float) and math.isfinite(v)
        elif tp is bool:
            assert isinstance(v, bool)
        elif tp is str:
            assert isinstance(v, str)
    assert isinstance(cfg.world.get("render", True), bool)
