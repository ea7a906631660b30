"""The integrity check of a run directory (``bt-robot check RUN_DIR``; ``bt-robot report`` runs it too).

What it verifies, each a count of what is wrong (0 when the run is whole):

* **merged answers**: every question node has one id, one text, one kind, one time asked, one
  outcome, one session and at most one answer, one time answered and one person, and lives in
  one graph (two questions given the same id merge into one node with two of each; an answer
  that lists several tails produces a fact of each one believed);
* **provenance**: every person-given fact names one question, that question exists, gave
  a "confirmed" or "corrected" answer, and links to the fact (``bt:produced``);
* **doubled facts**: every fact node has one head, relation, tail, source and session, at most
  one time, person and question, and lives in one graph;
* **sessions**: ``sessions.jsonl`` is readable, records each learning session once, and agrees
  with the model checkpoints (``model/session_<n>`` for each record and a record for each,
  ``model/LATEST`` the newest) and with the KB's current session;
* **store**: the Oxigraph store's write-ahead logs and MANIFEST are whole (a file cut short ends
  inside a record), read before the store is opened (an open replays and then drops them), and
  the KB still holds every answer ``qa.jsonl`` (the run's last export of its answers) lists.

Problems a resume repairs itself (a checkpoint a kill left unrecorded; the prior's checkpoint
gone, trained again) are listed in :attr:`CheckResult.repairable`; ``bt-robot run --resume``
refuses a run with any other.

The KB is opened read-only (nothing is written, no store is created).
"""

from __future__ import annotations

import json
import pickle
from collections import defaultdict
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from bt_robot.errors import UserError
from bt_robot.kb.terms import INSTANCE_NS
from bt_robot.kb.terms import PROV as _PROV
from bt_robot.kge.config import MEMBERS_DIR
from bt_robot.ontology import BT_NS as _BT

_RDF_TYPE = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"

# property -> (least, most) distinct values (most None: any number)
QUESTION_CARDINALITY: dict[str, tuple[int, int | None]] = {
    _RDF_TYPE: (1, 1),
    _BT + "questionId": (1, 1), _BT + "text": (1, 1), _BT + "questionKind": (1, 1), _BT + "askedAt": (1, 1),
    _BT + "outcome": (1, 1), _BT + "session": (1, 1),
    _BT + "answerText": (0, 1), _BT + "answeredAt": (0, 1), _PROV + "wasAttributedTo": (0, 1),
    _BT + "aboutHead": (0, 1), _BT + "aboutRelation": (0, 1), _BT + "aboutTail": (0, 1),
    # an answer that lists several tails ("the bedroom and the bathroom") produces a fact of each
    # one believed: no most (two questions merged into one node still show two ids, texts, times)
    _BT + "produced": (0, None),
}
FACT_CARDINALITY = {
    _BT + "head": (1, 1), _BT + "relation": (1, 1), _BT + "tail": (1, 1), _BT + "source": (1, 1),
    _BT + "session": (1, 1),
    _PROV + "generatedAtTime": (0, 1), _PROV + "wasAttributedTo": (0, 1), _BT + "questionId": (0, 1),
    _BT + "detectionId": (0, 1), _BT + "confidence": (0, 1),
}


@dataclass
class CheckResult:
    """What the check found: counts of what was looked at, and one line per problem by kind."""

    questions: int = 0
    facts: int = 0
    human_facts: int = 0
    sessions: list[int] = field(default_factory=list)
    problems: dict[str, list[str]] = field(default_factory=lambda: defaultdict(list))
    repairable: set[str] = field(default_factory=set)

    KINDS = ("merged", "provenance", "doubled", "sessions", "store")

    def add(self, kind: str, message: str) -> None:
        """Records a problem of ``kind`` (one of :attr:`KINDS`)."""
        self.problems[kind].append(message)

    def blocking(self) -> list[str]:
        """The problems a resume cannot repair (every problem not in :attr:`repairable`)."""
        kinds = ("store",) + tuple(k for k in self.KINDS if k != "store")  # a damaged store explains the rest
        return [m for kind in kinds for m in self.problems.get(kind, []) if m not in self.repairable]

    def count(self, kind: str) -> int:
        """How many problems of ``kind`` were found."""
        return len(self.problems.get(kind, []))

    @property
    def ok(self) -> bool:
        """Whether no problem was found."""
        return not any(self.problems.values())

    def summary(self) -> str:
        """One line: ok or not, what was looked at, and the problems' count per kind."""
        counts = ", ".join(f"{k} {self.count(k)}" for k in self.KINDS)
        state = "ok" if self.ok else "PROBLEMS"
        return (f"check: {state}: {self.questions} answer records, {self.human_facts} person-given facts of "
                f"{self.facts}, sessions {self.sessions or '-'} | problems: {counts}")

    def lines(self, limit: int = 20) -> list[str]:
        """The summary, then each problem, at most ``limit`` per kind."""
        out = [self.summary()]
        for kind in self.KINDS:
            msgs = self.problems.get(kind, [])
            out += [f"  {kind}: {m}" for m in msgs[:limit]]
            if len(msgs) > limit:
                out.append(f"  {kind}: ... and {len(msgs) - limit} more")
        return out


def _short(iri: str) -> str:
    for ns in (INSTANCE_NS, _BT, _PROV):
        if iri.startswith(ns):
            return iri[len(ns):]
    return iri.rsplit("#", 1)[-1] if iri == _RDF_TYPE else iri


def _cardinality(res: CheckResult, kind: str, what: str, rows, graphs,
                 expected: Mapping[str, tuple[int, int | None]]) -> int:
    counts: dict[str, dict[str, int]] = defaultdict(dict)
    for node, prop, n in rows:
        counts[str(node)][str(prop)] = int(n.toPython())
    for node, n in graphs:
        if int(n.toPython()) != 1:
            res.add(kind, f"{what} {_short(str(node))} is stored in {int(n.toPython())} graphs (expected 1)")
    for node, props in sorted(counts.items()):
        bad = []
        for prop, (least, most) in expected.items():
            n = props.get(prop, 0)
            if n < least or (most is not None and n > most):
                bad.append(f"{n} {_short(prop)}")
        if bad:
            res.add(kind, f"{what} {_short(node)} has {', '.join(bad)} (expected one of each, at most one answer)")
    return len(counts)


def check_kb(kb, res: CheckResult | None = None) -> CheckResult:
    """The KB-level checks (merged answers, provenance, doubled facts) on an open KnowledgeBase."""
    from bt_robot.kb import queries as Q
    from bt_robot.kb.terms import key_of, question_iri

    res = res or CheckResult()
    sel = kb._select
    res.questions = _cardinality(res, "merged", "answer record", sel(Q.QUESTION_PROPERTY_COUNTS),
                                 sel(Q.QUESTION_GRAPH_COUNTS), QUESTION_CARDINALITY)
    res.facts = _cardinality(res, "doubled", "fact", sel(Q.FACT_PROPERTY_COUNTS), sel(Q.FACT_GRAPH_COUNTS),
                             FACT_CARDINALITY)
    questions: dict[str, dict] = {}
    for q, qid, outcome, f in sel(Q.QUESTION_PRODUCED):
        entry = questions.setdefault(str(q), {"outcomes": set(), "produced": set()})
        entry["outcomes"].add(str(outcome))
        if f is not None:
            entry["produced"].add(str(f))
    facts: dict[str, dict] = {}
    for f, src, qid, h, r, t in sel(Q.HUMAN_FACT_PROVENANCE):
        entry = facts.setdefault(str(f), {"qids": set(), "triple": (key_of(h), key_of(r), key_of(t)), "src": str(src)})
        if qid is not None:
            entry["qids"].add(str(qid))
    res.human_facts = len(facts)
    for f, entry in sorted(facts.items()):
        what = f"{entry['src']} fact ({', '.join(entry['triple'])})"
        if len(entry["qids"]) != 1:
            res.add("provenance", f"{what} names {len(entry['qids'])} questions (expected 1)")
            continue
        (qid,) = entry["qids"]
        try:
            q = questions.get(str(question_iri(qid)))
        except UserError:
            q = None
        if q is None:
            res.add("provenance", f"{what} names question {qid!r}, which is not stored")
        elif f not in q["produced"]:
            res.add("provenance", f"{what} names question {qid!r}, which did not produce it")
        elif not q["outcomes"] & {"confirmed", "corrected"}:
            res.add("provenance", f"{what} names question {qid!r}, whose outcome is {sorted(q['outcomes'])}")
    return res


def _read_sessions(run_dir: Path, res: CheckResult) -> list[int]:
    path = run_dir / "sessions.jsonl"
    if not path.exists():
        return []
    seen: list[int] = []
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        res.add("sessions", f"{path}: not UTF-8 text (byte {exc.start})")
        return []
    for i, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
            seen.append(int(rec["session"]))
        except (ValueError, KeyError, TypeError):
            res.add("sessions", f"{path}:{i}: not a session record (JSON with an integer 'session')")
    for n in sorted(set(seen)):
        if seen.count(n) > 1:
            res.add("sessions", f"{path}: session {n} is recorded {seen.count(n)} times")
    return sorted(set(seen))


def _ensemble_size(checkpoint: Path) -> int:
    """The members of the ensemble a checkpoint's config.json names (1 when it names none or cannot be read)."""
    try:
        return max(1, int(json.loads((checkpoint / "config.json").read_text()).get("ensemble", 1)))
    except (OSError, ValueError, TypeError, AttributeError):
        return 1


def _check_models(run_dir: Path, sessions: list[int], res: CheckResult) -> None:
    model = run_dir / "model"
    saved = sorted(int(p.name.split("_", 1)[1]) for p in model.glob("session_*")
                   if p.is_dir() and p.name.split("_", 1)[1].isdigit()) if model.is_dir() else []
    for n in saved:
        d = model / f"session_{n}"
        missing = [name for name in ("state.pt", "config.json") if not (d / name).is_file()]
        if missing:
            res.add("sessions", f"{d}: checkpoint without {', '.join(missing)}")
        members = _ensemble_size(d)
        for i in range(1, members):  # an ensemble's other members (bt_robot.kge.learner.MEMBERS_DIR)
            m = d / MEMBERS_DIR / str(i)
            lacks = [name for name in ("state.pt", "config.json") if not (m / name).is_file()]
            if lacks:
                res.add("sessions", f"{m}: member {i} of the checkpoint's ensemble of {members} without {', '.join(lacks)}")
        if n not in sessions:
            msg = f"{d}: checkpoint of session {n}, which sessions.jsonl does not record (resume the run to record it)"
            res.add("sessions", msg)
            res.repairable.add(msg)
    for n in sessions:
        if n not in saved:
            msg = f"sessions.jsonl records session {n}, but {model / f'session_{n}'} is missing"
            res.add("sessions", msg)
            if n == 0 and sessions == [0]:  # only the prior was trained: a resume trains it again
                res.repairable.add(msg)
    latest = model / "LATEST"
    if saved:
        name = latest.read_text().strip() if latest.is_file() else None
        if name != f"session_{max(saved)}":
            res.add("sessions", f"{latest} names {name!r}, expected 'session_{max(saved)}' (the newest checkpoint)")


def check_run(run_dir: Path | str) -> CheckResult:
    """Every check on a run directory; raises UserError when it is not one."""
    from bt_robot.kb import KnowledgeBase
    from bt_robot.kb.store import FORMAT_FILE

    run_dir = Path(run_dir)
    if not (run_dir / "config.toml").is_file():
        raise UserError(f"{run_dir}: not a run directory (no config.toml); give a directory made by `bt-robot run`")
    if not (run_dir / "kb" / FORMAT_FILE).is_file():
        raise UserError(f"{run_dir / 'kb'}: no knowledge base in this run directory; nothing to check")
    from bt_robot.kb.store import store_damage

    res = CheckResult()
    res.sessions = _read_sessions(run_dir, res)
    _check_models(run_dir, res.sessions, res)
    for problem in store_damage(run_dir / "kb"):  # before the open
        res.add("store", problem)
    with KnowledgeBase.open(run_dir / "kb", create=False, read_only=True) as kb:
        check_kb(kb, res)
        current = kb.current_session
        _check_answers_kept(run_dir, kb, res)
    if res.sessions:
        want = max(res.sessions) + 1
        if current != want:
            msg = (f"the KB's current session is {current}, but sessions.jsonl's last is "
                   f"{max(res.sessions)} (expected {want})")
            res.add("sessions", msg)
            if res.repairable:  # an unrecorded checkpoint: the resume records it, and the sessions agree again
                res.repairable.add(msg)
    return res


def _check_answers_kept(run_dir: Path, kb, res: CheckResult) -> None:
    """Every answer the run's last ``qa.jsonl`` export lists is still in the KB (answers are never
    removed, so one missing was lost: a store log cut short, or a store restored from an older copy)."""
    from bt_robot.capped import read_text

    path = run_dir / "qa.jsonl"
    if not path.is_file():
        return
    listed = []
    for i, line in enumerate(read_text(path).splitlines(), 1):
        try:
            listed.append(str(json.loads(line)["question_id"]))
        except (ValueError, KeyError, TypeError):
            res.add("store", f"{path}:{i}: not an answer record (JSON with a 'question_id')")
    held = {qa.question_id for qa in kb.answers()}
    lost = [q for q in listed if q not in held]
    if lost:
        res.add("store", f"the KB lacks {len(lost)} of the {len(listed)} answers {path} lists (first: {lost[0]}); "
                         "its store lost writes: restore kb/ from a backup")


def load_checkpoint(directory: Path):
    """``ContinualLearner.load(directory)``, with a damaged checkpoint (cut short by a full disk
    or a copy, or overwritten) reported as a one-line UserError naming the file and what to do."""
    from bt_robot.kge import ContinualLearner

    directory = Path(directory)
    try:
        return ContinualLearner.load(directory)
    except UserError:
        raise
    except (RuntimeError, OSError, EOFError, ValueError, pickle.UnpicklingError, KeyError, TypeError, AttributeError,
            IndexError, OverflowError, MemoryError) as exc:
        # what torch.load and the learner's own reading raise on a damaged state.pt / config.json, measured on
        # 60 cut, overwritten, bit-flipped and random files: RuntimeError (torch's zip reader), EOFError and
        # UnpicklingError (the pickle), UnicodeDecodeError (a ValueError), OSError; KeyError / TypeError /
        # AttributeError / IndexError from a whole file of another shape; and, in 2,000 seeded random files,
        # OverflowError and MemoryError (a pickle's length field asking for more than there is: 13 and 15 of them)
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0][:200]
        older = sorted((p for p in directory.parent.glob("session_*") if p != directory and p.name[8:].isdigit()),
                       key=lambda p: int(p.name[8:]))
        hint = (f"write {older[-1].name} into {directory.parent / 'LATEST'} to go on from the session before, "
                if older and directory.name.startswith("session_") else "")
        raise UserError(f"{directory / 'state.pt'}: the model checkpoint is damaged ({type(exc).__name__}: {first}); "
                        f"{hint}restore it from a backup, or start a new run") from None
