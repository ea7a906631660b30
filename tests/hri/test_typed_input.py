"""Whatever a person types is read: escapes, control characters, bytes that are not text, code."""

from __future__ import annotations

import io
import time

from hypothesis import given, settings
from hypothesis import strategies as st

from bt_robot.hri import TerminalHuman, WebHuman, make_check_back, make_open, make_yes_no, parse_answer
from bt_robot.hri.answers import AnswerKind
from bt_robot.hri.terminal import MAX_LINE
from bt_robot.language.typed import MAX_CHARS, as_kept, looks_like_code
from bt_robot.live import LiveState
from bt_robot.ontology import default_ontology

ONT = default_ontology()
YES_NO = make_yes_no("mug.o", "ObjInRoom", "kitchen.r", ONT)
OPEN = make_open("mug.o", "ObjInRoom", ONT)
CHECK = make_check_back("garage.r", OPEN, ONT)
QUESTIONS = (YES_NO, OPEN, CHECK, make_open("mug.o", "HasMat", ONT), make_yes_no("pen.o", "ObjInLoc", "drawer.l", ONT))


def test_what_is_kept_of_a_typed_answer():
    assert as_kept("\x1b[31mno\x1b[0m") == "no"  # colours
    assert as_kept("\x1b]0;title\x07yes") == "yes"  # a window title
    assert as_kept("no\x00pe") == "nope" and as_kept("\u202eoN") == "oN" and as_kept("a\u200bb") == "ab"
    assert as_kept("\ud800yes") == "yes"  # an unpaired surrogate (a page's JSON may hold one)
    assert as_kept("in the\tkitchen\r\n") == "in the kitchen  "
    assert as_kept("the caf\u00e9, \U0001f642") == "the caf\u00e9, \U0001f642"  # printable text as it is
    assert len(as_kept("a" * 100_000)) == MAX_CHARS


def test_code_is_told_from_words():
    for code in ("SELECT * WHERE { ?s ?p ?o }", "<script>alert(1)</script>", "DROP GRAPH <urn:x>", "x = 1",
                 "ask where ?x"):
        assert looks_like_code(code), code
    for words in ("no, it's in the kitchen", "where?", "maybe... the bathroom?", "yes!", "I don't know :-)"):
        assert not looks_like_code(words), words


def test_hostile_answers_are_not_understood_and_say_why():
    for text in ("", "\x00", "\x1b[0m", "SELECT * WHERE { ?s ?p ?o }", "<script>alert(1)</script>", "a" * 5000):
        for q in QUESTIONS:
            got = parse_answer(text, q, ONT)
            assert got.kind is AnswerKind.UNPARSED and got.note, (text[:30], q.text)
            assert len(got.note) < 200


def test_an_escaped_no_is_still_a_no():
    assert parse_answer("\x1b[1mno\x1b[0m", YES_NO, ONT).kind is AnswerKind.NO


@settings(max_examples=300, deadline=None)
@given(text=st.text(alphabet=st.characters(exclude_categories=()), max_size=80),
       q=st.sampled_from(QUESTIONS))
def test_any_text_is_read_as_some_kind_of_answer(text, q):
    got = parse_answer(text, q, ONT)
    assert got.kind in tuple(AnswerKind)
    if got.new:  # a word the robot does not know is checked back, never taken surely
        assert not got.sure and got.entity not in ONT.entities


def _answer(h: TerminalHuman) -> str:
    for _ in range(300):
        text = h.poll(0)
        if text is not None:
            return text
        time.sleep(0.01)
    raise AssertionError("no answer read")


def test_the_terminal_reads_bytes_that_are_not_text_and_goes_on():
    stream = io.TextIOWrapper(io.BytesIO(b"\xff\xfe no\nyes\n"), encoding="utf-8")
    h = TerminalHuman(input=stream, output=io.StringIO())
    h.ask(YES_NO, 0)
    assert _answer(h) == "\ufffd\ufffd no"
    h.ask(make_yes_no("mug.o", "ObjInRoom", "bathroom.r", ONT), 0)
    assert _answer(h) == "yes"  # the reader is alive
    h.close()


def test_the_terminal_reads_a_long_line_only_so_far():
    h = TerminalHuman(input=io.StringIO("x" * (3 * MAX_LINE + 5) + "\nyes\n"), output=io.StringIO())
    h.ask(YES_NO, 0)
    assert _answer(h) == "x" * MAX_LINE
    h.ask(make_yes_no("mug.o", "ObjInRoom", "bathroom.r", ONT), 0)
    assert _answer(h) == "yes"  # the rest of the long line was no answer to this
    h.close()


def test_the_page_answer_is_kept_clean_in_the_chat():
    live = LiveState()
    h = WebHuman(live)
    h.ask(YES_NO, 0)
    assert live.submit_answer(YES_NO.id, "\x1b[31mno\x00")
    assert h.poll(0) == "no"
    assert [line.text for line in live.chat][-1] == "no"
