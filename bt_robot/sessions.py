"""The robot's learning sessions: what each trains on, how it is measured, what is kept.

A session collects human-given facts (confirmed or corrected); when the training condition
holds, :meth:`SessionManager.prepare` gathers them on the tick thread and returns the job the
worker thread runs (train, evaluate, checkpoint); :meth:`SessionManager.finish` then advances
the KB's session counter and records the figures, on the tick thread again.

Every human-given fact the robot did not already hold is trained on; nothing a person says is
examined. Measurements after each session (the figures of the report), on the run's exams
(:mod:`bt_robot.exam`), which no person teaches and no training set or replay buffer contains:
- the share of the robot's yes/no guesses the person confirmed during the session;
- filtered MRR / Hits@10 on the home exam (``home_exam``): a held-out share of this home's facts
  that the prior lacks;
- filtered MRR / Hits@10 on the general exam (``thor_u_test``): THOR_U's test split less what
  this home's scene shows;
- ``exam_taught``: exam triples a person taught all the same (0 with the simulated person, who
  does not know them; a terminal or web person might): they are dropped from the exam and counted.
"""

from __future__ import annotations

import json
import os
import shutil
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from bt_robot import atomic
from bt_robot.kb.records import HUMAN_SOURCES
from bt_robot.vocabulary import OUTCOMES, Outcome, QuestionKind

TAUGHT_SOURCES = HUMAN_SOURCES + ("fleet",)
"""What a session trains on: its people's new facts, and a fleet's pooled facts (bt_robot.fleet)."""


def _share(counters: dict[str, int], sources: tuple[str, ...]) -> float | None:
    """Confirmed share of the guesses from ``sources`` (counters ``<source>_confirmed`` / ``_other``)."""
    yes = sum(counters.get(f"{s}_confirmed", 0) for s in sources)
    total = yes + sum(counters.get(f"{s}_other", 0) for s in sources)
    return round(yes / total, 4) if total else None


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The run's newest embedding checkpoint (``model/<LATEST>``, as :meth:`SessionManager.checkpoint`
    writes it), or None before the first."""
    latest = Path(run_dir) / "model" / "LATEST"
    return latest.parent / latest.read_text().strip() if latest.is_file() else None


def evaluate_known(learner, triples, filter_triples) -> dict[str, float] | None:
    """Filtered MRR / Hits@10 on the triples whose names the model knows (None: none does)."""
    vocab, rels = set(learner.entities), set(learner.relations)
    usable = [t for t in triples if t[0] in vocab and t[2] in vocab and t[1] in rels]
    if not usable:
        return None
    m = learner.evaluate(usable, filter_triples)
    return {"mrr": round(float(m.mrr), 4), "hits10": round(float(m.hits10), 4), "n": int(m.n)}


def curves(result) -> dict[str, Any]:
    """A session's learning curves and stopping point, rounded for the records."""
    return {
        "epochs": result.epochs_run,
        "best_epoch": result.best_epoch,
        "loss": [round(float(x), 5) for x in result.loss],
        "valid_mrr": [round(float(x), 4) for x in result.valid_mrr],
        "valid_hits10": [round(float(x), 4) for x in result.valid_hits10],
    }


class SessionManager:
    """Prepares, measures, checkpoints and records the robot's learning sessions."""

    def __init__(self, ctx, run_dir: Path, exam, known_true: list, use_valid: bool) -> None:
        self.ctx = ctx
        self.run_dir = Path(run_dir)
        self.exam = exam  # bt_robot.exam.Exam
        self.known_true = known_true  # every true triple known beforehand (filtered ranking)
        self.prior_valid = list(exam.valid) if use_valid else None
        self.records_path = self.run_dir / "sessions.jsonl"
        self._counters_at_start: dict[str, int] = {}  # ctx.counters when the session being gathered began
        self._counters_at_end: dict[str, int] | None = None
        self.on_arrivals: Callable[[int, list[str]], None] | None = None  # called with (session, object names) when objects come into the home

    # ---- a session's facts ----------------------------------------------------------------------
    def human_facts(self, session: int, rows: list | None = None) -> list[tuple[str, str, str]]:
        """The facts people gave in ``session`` that the robot did not hold before (a known fact
        is kept as an answer affirming it, and is not stored again). ``rows``: the KB's
        ``fact_rows()``, when the caller has read them already."""
        rows = self.ctx.kb.fact_rows() if rows is None else rows
        return sorted({(h, r, t) for h, r, t, src, s in rows if s == session and src in HUMAN_SOURCES})

    def fleet_facts(self, session: int, rows: list, beside: set) -> list[tuple[str, str, str]]:
        """The general facts other homes of a fleet pooled, taken into ``session`` (source
        "fleet"), less those in ``beside`` (the session's own)."""
        return sorted({(h, r, t) for h, r, t, src, s in rows if s == session and src == "fleet"} - beside)

    def exam_now(self, rows: list | None = None) -> tuple[list, list, int]:
        """(home exam, general exam, exam triples taught): the exams less anything a person
        taught all the same."""
        rows = self.ctx.kb.fact_rows() if rows is None else rows
        taught = {(h, r, t) for h, r, t, src, _ in rows if src in TAUGHT_SOURCES}
        home = [t for t in self.exam.home if t not in taught]
        general = [t for t in self.exam.general if t not in taught]
        return home, general, len(taught & self.exam.withheld)

    def filter_triples(self, rows: list | None = None) -> list:
        """Every triple known true, from the household's truth and the exams, never the KB
        (bt_robot.exam.truth_filter; ``rows`` is not read)."""
        from bt_robot.exam import truth_filter

        return sorted(truth_filter(self.known_true, self.exam))

    # ---- the job ------------------------------------------------------------------------------------
    def prepare(self):
        """Gathers the session's data (tick thread) and returns the worker's job."""
        ctx = self.ctx
        n = ctx.kb.current_session
        rows = ctx.kb.fact_rows()  # read once for the session's facts, its exams and the filter
        train = self.human_facts(n, rows)
        fleet = self.fleet_facts(n, rows, set(train))
        if fleet:
            train = sorted(set(train) | set(fleet))
        exams = self.exam_now(rows)
        filter_triples = self.filter_triples(rows)
        answers = ctx.kb.answers(session=n)
        counters = {k: v - self._counters_at_start.get(k, 0) for k, v in ctx.counters.items()}
        beliefs = self.belief_summary()  # on the tick thread, which alone changes the beliefs
        self._counters_at_end = dict(ctx.counters)  # the next session's start, once this one is recorded
        valid = self.prior_valid if ctx.config.validation.on_prior else None
        for member in [ctx.learner, *getattr(ctx.learner, "others", [])]:  # an ensemble's members alike
            member.config.epochs = ctx.config.session_epochs  # without validation: a fixed number
            if valid is None:
                member.config.valid_scope = "session"  # no early stopping on earlier sessions' validation either

        def job(should_stop):
            t0 = time.perf_counter()
            result = ctx.learner.learn_session(train, valid=valid, filter_triples=filter_triples,
                                               progress=None, should_stop=should_stop)
            train_s = time.perf_counter() - t0
            record = self.measure(n, result, train, exams, filter_triples, answers, counters)
            record["train_seconds"] = round(train_s, 3)
            record.update(beliefs)
            if fleet:
                record["fleet_facts"] = len(fleet)
            self.checkpoint(n)
            return record

        return job

    def belief_summary(self) -> dict[str, Any]:
        """How many person-given triples the robot holds, doubts, disbelieves and has retracted, and
        what it estimates of each person (bt_robot.tree.believing); {} when it trusts every answer."""
        b = getattr(self.ctx, "beliefs", None)
        if b is None or b.trust:
            return {}
        status: dict[str, int] = {}
        for t in b.model.beliefs():
            st = b.status_of(t)
            status[st] = status.get(st, 0) + 1
        return {"beliefs": status, "people": {r.person: {"sensitivity": round(r.sensitivity, 4),
                                                        "specificity": round(r.specificity, 4), "answers": r.answers}
                                             for r in b.model.reliabilities()}}

    def measure(self, n: int, result, train, exams, filter_triples, answers, counters) -> dict[str, Any]:
        """A session's record: its answers' figures, what it trained on, and the exams after it."""
        from bt_robot.tree.context import GUESS_SOURCES

        learner = self.ctx.learner
        home, general, taught = exams

        def ev(triples):
            return evaluate_known(learner, triples, filter_triples)

        judged = (Outcome.CONFIRMED, Outcome.REJECTED, Outcome.CORRECTED)  # the person judged the guess
        asked = sum(1 for a in answers if a.kind == QuestionKind.YES_NO)
        yes_no = [a for a in answers if a.kind == QuestionKind.YES_NO and a.outcome in judged]
        confirmed = sum(1 for a in yes_no if a.outcome == Outcome.CONFIRMED)
        return {
            "session": n,
            "questions": len(answers),  # every row of qa.jsonl: yes/no, open, "Anything else?", corrections
            "yes_no_questions": asked,
            "answered_yes_no": len(yes_no),
            "confirmed": confirmed,
            "confirmed_share": round(confirmed / len(yes_no), 4) if yes_no else None,
            "confirmed_of_asked": round(confirmed / asked, 4) if asked else None,
            "outcomes": {o: sum(1 for a in answers if a.outcome == o) for o in OUTCOMES},
            "guess_sources": {k: v for k, v in counters.items() if k.split("_", 1)[0] in GUESS_SOURCES},
            "embedding_confirmed_share": _share(counters, ("embedding", "untrained")),
            # simulated person only: questions about a (class, relation) the person could answer,
            # and those of them where the robot already knew every tail the person knows
            "answerable_questions": counters.get("guesses_answerable"),
            "nothing_left_questions": counters.get("guesses_nothing_left"),
            # ... and the share confirmed of the questions that had something to find (the person
            # knew a tail the robot did not): how well the robot guesses where guessing right was possible
            "findable_questions": counters.get("findable_questions"),
            "confirmed_of_findable": (round(counters.get("findable_confirmed", 0) / counters["findable_questions"], 4)
                                      if counters.get("findable_questions") else None),
            "experience_confirmed_share": _share(counters, ("experience",)),
            "train_facts": len(train),
            # answers that named a fact the robot already held (kept as answers, not trained again)
            "affirmed": sum(1 for a in answers if a.fact is not None and a.fact.question_id != a.question_id),
            "home_exam": ev(home),
            "thor_u_test": ev(general),
            "exam_taught": taught,
            **curves(result),
            "entities": len(learner.entities),
            "new_entities": result.n_new_entities,
        }

    def checkpoint(self, n: int) -> None:
        """Saves the model for session ``n`` atomically: model/session_<n>, then model/latest."""
        model_dir = self.run_dir / "model"
        from bt_robot import atomic

        tmp = model_dir / f".session_{n}.tmp"
        if tmp.exists():
            shutil.rmtree(tmp)
        self.ctx.learner.save(tmp)
        final = model_dir / f"session_{n}"
        atomic.replace_dir(tmp, final)
        atomic.write_text(model_dir / "LATEST", final.name)

    # ---- after the job --------------------------------------------------------------------------
    def finish(self, record: dict[str, Any]) -> dict[str, Any]:
        """After the job (tick thread): the clock, the KB's next session, the record, the view."""
        ctx = self.ctx
        ctx.world.step(ctx.config.training_sim_seconds)  # the session's simulated duration
        ctx.kb.begin_session(record["session"] + 1)
        self.append(record)
        if self._counters_at_end is not None:
            self._counters_at_start, self._counters_at_end = self._counters_at_end, None
        if ctx.live is not None:
            ctx.live.publish_learning(self.records())
            ctx.live.mark_session_done()
        home, thor = record.get("home_exam") or {}, record.get("thor_u_test") or {}
        share = record["confirmed_share"]
        ctx.log(
            f"== session {record['session']} trained: {record['train_facts']} facts, {record['epochs']} epochs, "
            f"{record['train_seconds']:.1f} s | guesses confirmed {share if share is not None else '-'} "
            f"({record['confirmed']}/{record['answered_yes_no']}) | home exam MRR {home.get('mrr', '-')} "
            f"Hits@10 {home.get('hits10', '-')} | THOR_U test MRR {thor.get('mrr', '-')} Hits@10 {thor.get('hits10', '-')}"
        )
        came = ctx.world.set_session(record["session"] + 1)  # a household that changes between sessions
        if came and self.on_arrivals is not None:
            self.on_arrivals(record["session"] + 1, came)
        return record

    # ---- the run's counters across a resume ----------------------------------------------------------
    def counter_state(self) -> dict[str, Any]:
        """What a resumed run needs to measure the session it resumes: the counters so far and
        their values when the session began (saved in the run's state.json)."""
        return {"counters": dict(self.ctx.counters), "at_session_start": dict(self._counters_at_start)}

    def restore_counters(self, state: dict[str, Any]) -> None:
        """The counters a resumed run continues from (see :meth:`counter_state`)."""
        self.ctx.counters.update({str(k): int(v) for k, v in (state.get("counters") or {}).items()})
        self._counters_at_start = {str(k): int(v) for k, v in (state.get("at_session_start") or {}).items()}

    def append(self, record: dict[str, Any]) -> None:
        """Appends one record to sessions.jsonl, flushed to disk before it returns; a session it
        already records (its checkpoint was lost and it was trained again) is not recorded twice."""
        if self.records_path.exists() and record["session"] in {r["session"] for r in self.records()}:
            self.ctx.log(f"session {record['session']} trained again (its checkpoint was gone); its record is kept")
            return
        with atomic.open_append(self.records_path) as f:  # a record a kill cut short is cut off, not glued onto
            f.write(json.dumps(record) + "\n")
            f.flush()
            os.fsync(f.fileno())

    def records(self) -> list[dict[str, Any]]:
        """Per-session records, the last one of each session (a resumed session may repeat)."""
        from bt_robot.report import read_records

        return read_records(self.run_dir)
