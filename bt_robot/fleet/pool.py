"""A fleet's pooled facts, from the shared server into one home's knowledge base and training.

Before each of a home's sessions, ``bt-robot fleet`` writes ``D/home_<i>/pooled.jsonl``: the
general facts of the shared graph that people in *other* homes confirmed or corrected, one JSON
object a line (``head``, ``relation``, ``tail``, ``contributors``: ``["home_1/ana", ...]``). The
home's run (``bt-robot run --pooled FILE``) takes in, at the start of the session, those facts it
does not hold yet, less its exams: they are held with source ``fleet`` (attributed to their first
contributor) in that session's graph, so the robot does not ask about them, and the session
trains on them beside its own people's facts (:class:`bt_robot.sessions.SessionManager`).

A home's exams never enter through the pool. Another home's people may well have taught a
triple this home is examined on (what a mug is made of is the same everywhere); it is left out,
so every exam figure stays one on facts the robot was never taught.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path

from bt_robot import atomic
from bt_robot.errors import UnknownNameError, UserError
from bt_robot.fleet.shared import PooledFact, is_general

Triple = tuple[str, str, str]


def write_pooled(path: Path, facts: Iterable[PooledFact]) -> int:
    """Writes the pooled facts atomically (one JSON line each); returns how many."""
    rows = [f.to_json() for f in facts]
    atomic.write_jsonl(path, rows)
    return len(rows)


def read_pooled(path: Path) -> list[PooledFact]:
    """The facts of a pooled file; a damaged or non-general line is an error naming file and line."""
    from bt_robot.capped import DATA_BYTES, read_text

    if not Path(path).exists():
        raise UserError(f"--pooled {path}: no such file")
    try:
        text = read_text(path, DATA_BYTES, "pooled-facts file (JSON lines)")
    except UserError as exc:
        raise UserError(f"--pooled {exc}") from None
    out = []
    for i, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
            fact = PooledFact(str(row["head"]), str(row["relation"]), str(row["tail"]),
                              tuple(str(c) for c in row.get("contributors") or ()))
        except (ValueError, KeyError, TypeError) as exc:
            raise UserError(f"{path}:{i}: not a pooled fact ({type(exc).__name__}: {str(exc)[:80]}); expected "
                            '{"head": ..., "relation": ..., "tail": ..., "contributors": [...]}') from None
        try:
            general = is_general(fact.relation)
        except UnknownNameError as exc:  # its text names the relation and the nearest known ones
            raise UserError(f"{path}:{i}: {exc}") from None
        if not general:
            raise UserError(f"{path}:{i}: {fact.relation} says where a home keeps something; a fleet pools "
                            "general facts only")
        out.append(fact)
    return out


def take_pooled(kb, path: Path, session: int, withheld: Iterable[Triple]) -> str:
    """Holds the pooled facts of ``path`` that ``kb`` does not hold, less ``withheld`` (the run's
    exams), as source ``fleet`` in ``session``; returns a line for the run's log."""
    from bt_robot.kb.records import HELD_SOURCES, Fact

    pooled = read_pooled(path)
    exam = set(withheld)
    held = {(h, r, t) for h, r, t, _, _ in kb.fact_rows(sources=HELD_SOURCES)}
    left_out = sum(1 for p in pooled if p.triple in exam)
    new = [p for p in pooled if p.triple not in exam and p.triple not in held]
    kb.add_facts(Fact(p.head, p.relation, p.tail, "fleet", session=session,
                      person=p.contributors[0] if p.contributors else None) for p in new)  # one write
    return (f"fleet: {len(pooled)} pooled facts from other homes in {path.name}: {len(new)} new, held and trained on "
            f"in session {session}; {len(pooled) - len(new) - left_out} already held; {left_out} left out (exam)")
