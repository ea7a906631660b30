"""The robot's long run: world, knowledge base, embedding, human and tree, in a run directory.

Run directory layout::

    RUN_DIR/config.toml      the run's configuration (a resumed run reads it back)
    RUN_DIR/exam/            the exams: home.tsv, general.tsv, valid.tsv (bt_robot.exam; never told, never trained on)
    RUN_DIR/kb/              the knowledge base (Oxigraph on disk)
    RUN_DIR/model/           embedding checkpoints: session_<n>/ and LATEST
    RUN_DIR/sessions.jsonl   per-session figures (see bt_robot.sessions)
    RUN_DIR/qa.jsonl         every question and answer, who gave it and what it says (from the KB, its source of truth)
    RUN_DIR/beliefs.jsonl    the robot's belief in each person-given triple (held, doubted, disbelieved,
                             retracted) and what it estimates of each person (bt_robot.belief)
    RUN_DIR/facts.jsonl      the class-level facts at the end, with source and session
    RUN_DIR/tree.jsonl       tree snapshots (one every ``record_every`` ticks, and at each change of tip)
    RUN_DIR/robot.jsonl      the robot's recorded states (pose, battery, clock)
    RUN_DIR/scene.json       the apartment as boxes (for the view)
    RUN_DIR/starts           how many times the run started (question ids carry it: q<session>-p<start>-<n>)
    RUN_DIR/state.json       what a resumed run needs beyond the KB and the model (clock, battery,
                             the session's measurement counters)
    RUN_DIR/report.md, RUN_DIR/plots/*.png
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bt_robot import atomic
from bt_robot.builders import (
    build_context,
    build_exams,
    build_household,
    build_learner,
    build_robot_tree,
    build_world,
    checked_settings,
    household_graph,
    open_kb,
    prior_subset,
)
from bt_robot.config import RunConfig, load_config
from bt_robot.errors import UserError
from bt_robot.live import LiveState, RobotState, graph_facts, scene_boxes
from bt_robot.ontology import default_ontology
from bt_robot.run_log import RobotLines
from bt_robot.sessions import HUMAN_SOURCES, SessionManager, curves, evaluate_known, latest_checkpoint
from bt_robot.world.config import world_config

__all__ = ["PageHandlers", "Recorder", "RobotRun", "prior_subset", "run_robot", "world_config"]

if TYPE_CHECKING:  # pragma: no cover
    import py_trees

    from bt_robot.hri.household import Household
    from bt_robot.hri.truth import HouseholdTruth
    from bt_robot.kb import KnowledgeBase
    from bt_robot.kb.safety import PageQueries
    from bt_robot.kge import ContinualLearner
    from bt_robot.ontology import Ontology
    from bt_robot.tree import RobotContext
    from bt_robot.tree.resting import Resting
    from bt_robot.tree.snapshot import TreeRecord

class Recorder:
    """What each tick did, recorded: a py_trees post-tick handler (with a pre-tick one that times
    the tick).

    Every tick's tree snapshot and robot state are published to ``live`` (when there is one);
    one line is appended to tree.jsonl and robot.jsonl at each change of tip and every ``every``
    ticks (the view replays them, see :mod:`bt_robot.viz.run_dir`), each holding what changed
    since the line before (:mod:`bt_robot.run_log`; tree.jsonl's first line from a recorder gives
    the tree's shape, its nodes, once). ``robot_state`` gives the
    robot's state at the end of a tick. :meth:`attach` it to the tree, :meth:`detach` and
    :meth:`close` it at the end."""

    def __init__(self, run_dir: Path, bb: Any, robot_state: Callable[[], RobotState], *,
                 live: LiveState | None = None, every: int = 50) -> None:
        self.bb = bb
        self.robot_state = robot_state
        self.live = live
        self.every = every
        self.tree_log = atomic.open_append(run_dir / "tree.jsonl")
        self.robot_log = atomic.open_append(run_dir / "robot.jsonl")
        self.last_tip: str | None = None
        self.last_cost = 0.0  # seconds: the last tick of the tree, its handlers left out
        self.hz = 0.0  # ticks per wall second, smoothed
        self._t_prev = time.perf_counter()
        self._t0 = self._t_prev
        self._shape: TreeRecord | None = None
        self._robot_lines = RobotLines()  # the first line whole: a resume appends a new recorder's

    def attach(self, tree: py_trees.trees.BehaviourTree) -> None:
        """Onto ``tree``: the pre-tick handler that times the tick, and this post-tick handler."""
        tree.add_pre_tick_handler(self.started)
        tree.add_post_tick_handler(self)

    def detach(self, tree: py_trees.trees.BehaviourTree) -> None:
        """Off the tree (py_trees has no call for it: its handler lists are public)."""
        if self.started in tree.pre_tick_handlers:
            tree.pre_tick_handlers.remove(self.started)
        if self in tree.post_tick_handlers:
            tree.post_tick_handlers.remove(self)

    def started(self, tree: py_trees.trees.BehaviourTree) -> None:
        """The pre-tick handler: the tick's start."""
        self._t0 = time.perf_counter()

    def __call__(self, tree: py_trees.trees.BehaviourTree) -> None:
        """The post-tick handler: publishes the tick, and records it at a change of tip or every ``every`` ticks."""
        now = time.perf_counter()
        self.last_cost = now - self._t0
        rate = 1.0 / max(now - self._t_prev, 1e-6)
        self.hz = 0.9 * self.hz + 0.1 * rate if self.hz else rate
        self._t_prev = now
        tick = tree.count + 1  # py_trees counts a tick after its post-tick handlers ran
        node = tree.tip()
        tip = node.name if node is not None else None
        record = tip != self.last_tip or tick % self.every == 0
        self.last_tip = tip
        if not record and self.live is None:
            return
        if self._shape is None or self._shape.tree is not tree:
            from bt_robot.tree.snapshot import TreeRecord

            self._shape = TreeRecord(tree, self.bb)  # the tree's nodes walked once, not at every record
        state = self.robot_state()
        if self.live is not None:
            self.live.publish_tree(self._shape.snapshot(tick, self.hz, self.last_cost * 1000))
            self.live.publish_robot(state)
        if record:
            self.tree_log.write(self._shape.line(tick, self.hz, self.last_cost * 1000) + "\n")
            self.robot_log.write(self._robot_lines.line(vars(state)) + "\n")  # plain values: asdict's copy is not needed

    def close(self) -> None:
        """Closes the two logs."""
        self.tree_log.close()
        self.robot_log.close()


class PageHandlers:
    """What the live page asks of a running robot, on the page's threads (:meth:`register` sets
    them on the run's :class:`~bt_robot.live.LiveState`): the chat box's questions, through the
    tree's answer branch; read-only SPARQL within the page's limits; the embedding's predictions
    for a node. ``ctx``, ``learner`` and ``ontology`` may be None where only SPARQL is served."""

    def __init__(self, kb: KnowledgeBase, ctx: RobotContext | None = None, learner: ContinualLearner | None = None,
                 ontology: Ontology | None = None) -> None:
        self.kb = kb
        self.ctx = ctx
        self.learner = learner
        self.ontology = ontology
        self._queries: PageQueries | None = None

    def register(self, live: LiveState) -> None:
        """Sets the page's three handlers on ``live``."""
        live.ask_handler = self.ask
        live.sparql_handler = self.sparql
        live.predict_handler = self.predictions

    def sparql(self, query: str) -> str:
        """A read-only query from the page, within the page's limits (bt_robot.kb.safety.PageQueries:
        size, nesting, no SERVICE / LOAD, rows, time, one at a time); errors come back as text."""
        if self._queries is None:
            from bt_robot.kb.safety import PageQueries

            self._queries = PageQueries(self.kb)
        return self._queries(query)

    def predictions(self, key: str) -> list[tuple[str, str, float, bool]]:
        """The embedding's best tails for each relation whose domain fits ``key``'s kind."""
        ctx, learner, ontology = self.ctx, self.learner, self.ontology
        if ctx is None or learner is None or ontology is None or ctx.trainer.busy or key not in set(learner.entities):
            return []
        from bt_robot.tree.phases import candidates

        out = []
        for rel in ontology.relations_with_domain(ontology.kind_of(key)):
            known = self.kb.known_tails(key, rel.name)
            share = learner.tail_probabilities(key, rel.name, candidates=candidates(ctx, rel))
            for tail in sorted(share, key=lambda t: -share[t])[:3]:  # the model's best by its share of belief
                out.append((rel.name, tail, float(share[tail]), tail in known))
        return out

    def ask(self, text: str, timeout: float = 30.0) -> str:
        """For the page's chat box: the question goes through the tree's answer branch."""
        import threading

        if self.ctx is None:
            return "Asking the robot is not available in this view."
        box: list[str] = []
        ev = threading.Event()

        def reply(answer: str) -> None:
            box.append(answer)
            ev.set()

        self.ctx.user_questions.put((text, reply))
        if not ev.wait(timeout):
            return "(the robot did not answer in time)"
        return box[0]


class RobotRun:
    """Builds everything for a run directory and ticks the tree until the sessions are done."""

    def __init__(self, config: RunConfig, run_dir: Path | str, *, resume: bool = False,
                 live: LiveState | None = None, log: Callable[[str], None] | None = None,
                 record_every: int = 50, pooled: Path | None = None) -> None:
        self.config = config
        self.pooled = Path(pooled) if pooled is not None else None  # a fleet's pooled facts (bt_robot.fleet.pool)
        self.run_dir = Path(run_dir)
        self.resume = resume
        self.live = live
        self.log = log or (lambda s: print(s, flush=True))
        self.record_every = record_every
        self.rest_ticks = True  # a tree at rest at the dock ticked by its resting leaf (see tick())
        self._resting: Resting | None = None  # the tree at rest after the last whole tick (bt_robot.tree.resting)
        self.ticks = 0
        self._opened = False
        self._recorder: Recorder | None = None
        self.ended_early: str | None = None  # why the run ended its sessions early (bt_robot.tree.conditions.nothing_left)
        self.stopped: str | None = None  # why the run stopped before its sessions ended (resumable): nobody left to answer

    # ------------------------------------------------------------------ set-up
    @classmethod
    def resume_from(cls, run_dir: Path | str, config: RunConfig | None = None, **kw) -> "RobotRun":
        """The run in ``run_dir`` continued, with its config.toml (or ``config``: that file's
        settings with what the resuming command honours, see bt_robot.commands.run)."""
        run_dir = Path(run_dir)
        cfg_path = run_dir / "config.toml"
        if not cfg_path.exists():
            raise UserError(f"{run_dir}: not a run directory (no config.toml); start one with `bt-robot run --run-dir {run_dir}`")
        return cls(config if config is not None else load_config(cfg_path), run_dir, resume=True, **kw)

    def open(self) -> "RobotRun":
        """Checks the configuration, then builds the KB, exams, embedding, world, household and
        tree (each part by its builder, bt_robot.builders); returns itself."""
        from bt_robot.hri import HouseholdTruth
        from bt_robot.tree.resting import resting
        from bt_robot.tree.ticking import tick_tree

        c = self.config
        d = self.run_dir
        prior = c.prior_knowledge
        # everything a user can get wrong is checked before the run directory is touched
        settings = checked_settings(c)
        self.scene_path, self.spec = settings.scene_path, settings.spec
        if not self.resume and (d / "kb").exists():
            raise UserError(f"{d}: a run is already there; continue it with `bt-robot run --resume {d}`, or choose another --run-dir")
        d.mkdir(parents=True, exist_ok=True)
        (d / "model").mkdir(exist_ok=True)
        if not self.resume:
            (d / "config.toml").write_text(c.to_toml())
        self.ontology = default_ontology()
        self.kb = open_kb(d, self.ontology)
        self._opened = True
        self._count_start()  # before any question: this start's question ids
        thor = household_graph()
        # what the run is examined on, for anyone to check: drawn and written, or a resume's read back
        self.exam, thor_train = build_exams(self.spec, c, thor, d / "exam", self.resume)
        self.log(self.exam.summary())
        known_true = sorted(set(thor["train"]) | self.spec.class_facts())  # beside the exams: filtered ranking
        if prior.general and self.kb.count_facts(source="prior") == 0:
            share = f" ({c.prior_share:.0%} of the split)" if c.prior_share < 1 else ""
            self.log(f"prior knowledge: {len(thor_train)} THOR_U training triples{share} into the prior graph")
            # a new run's KB: the quads an earlier new run's prior graph wrote, read back (bt_robot.prior_kb_cache)
            from bt_robot import prior_kb_cache

            kept = prior_kb_cache.key(thor_train, self.ontology) if (
                not self.resume and self.kb.kind == "oxigraph" and prior_kb_cache.enabled()) else None
            if not prior_kb_cache.load(self.kb, kept):
                self.kb.add_prior(thor_train)
                prior_kb_cache.store(self.kb, kept)  # the new KB holds the prior alone: kept for the next new run

        self.learner = build_learner(settings.kge, self.ontology, latest_checkpoint(d), self.log)
        self.world = build_world(self.spec, settings.world)
        state = self._restore_state()  # new classes are added when first seen (phase A), not before
        truth = HouseholdTruth.household(self.spec, withheld=self.exam.withheld)  # the exams: never told
        self.human = self._make_human(truth)
        ctx = build_context(c, self.ontology, self.world, self.kb, self.learner, self.human, live=self.live,
                            log=self.log)
        self.sessions = SessionManager(ctx, d, self.exam, known_true, use_valid=prior.general)
        ctx.sessions = self.sessions
        self.ctx = ctx
        self._restore_dialogue_memory()
        # the measurement counters of the session a resumed run continues (the KB holds its facts and answers)
        self.sessions.restore_counters(state.get("measurement") or {})
        self._reasoner = self._make_reasoner()
        ctx.reasoner = self._answer

        self._record_lost_sessions()  # a kill between a session's checkpoint and its record
        # session 0: the prior knowledge (and a fleet's pooled facts), trained before the robot starts
        took_pooled = self.pooled is not None and prior.general and self.learner.session == 0
        if took_pooled:  # a new home: they are trained with its prior
            self._take_pooled(0)
        if prior.general and self.learner.session == 0:
            self._train_prior(thor_train)
        elif not prior.general and not self.sessions.records():
            self._train_prior(None)
        if self.kb.current_session < 1:
            self.kb.begin_session(1)
        trained_robot = self.learner.session - prior.sessions_before_the_robot
        if trained_robot >= self.kb.current_session:  # crashed between checkpoint and KB update
            self.kb.begin_session(trained_robot + 1)
        n = self.kb.current_session
        if self.pooled is not None and not took_pooled:
            self._take_pooled(n)
        came = self.world.set_session(n)  # the household as it is in this session
        if came and n > 1:
            self.log(f"session {n}: in the home since sessions 2-{n}: {', '.join(came)}")
        self.sessions.on_arrivals = self._arrived
        self.tree, self.bb = build_robot_tree(ctx, self.kb, HUMAN_SOURCES)
        self._tick_tree = tick_tree  # py_trees' tick less its visitor passes (there are no visitors)
        self._find_resting = resting
        if self.live is not None:
            self._publish_static()
        self._write_scene_json()
        self.log(f"run {d}: scene {self.scene_path.name}, human {c.human}, condition {c.condition}, "
                 f"relation rule {c.relation_rule}, session {n} of {c.sessions}{' (resumed)' if self.resume else ''}")
        return self

    def _record_lost_sessions(self) -> None:
        """A kill after a session's checkpoint was saved but before its record was appended
        leaves model/session_<n> with no line in sessions.jsonl (the resumed run goes on from the
        checkpoint and would never record it). Such a session is measured again here, from its
        checkpoint (the model the session trained), and recorded with ``recovered`` set; its
        training curves and the answer counters of that moment are gone (empty)."""
        import types

        latest = latest_checkpoint(self.run_dir)
        if latest is None or not latest.name.startswith("session_") or not latest.name[8:].isdigit():
            return
        n = int(latest.name[8:])
        if any(r.get("session") == n for r in self.sessions.records()):
            return
        lost = types.SimpleNamespace(epochs_run=None, best_epoch=None, loss=[], valid_mrr=[], valid_hits10=[],
                                     n_new_entities=None)
        note = "measured again at a resume: the run was killed between this session's checkpoint and its record"
        sm = self.sessions
        filter_triples = sm.filter_triples()
        exams = sm.exam_now()
        if n == 0:
            home, general, taught = exams
            rec = {"session": 0, "prior": True, "train_facts": self.kb.count_facts(source="prior"), **curves(lost),
                   "home_exam": evaluate_known(self.learner, home, filter_triples),
                   "thor_u_test": evaluate_known(self.learner, general, filter_triples), "exam_taught": taught,
                   "train_seconds": None, "confirmed_share": None}
        else:
            rec = sm.measure(n, lost, sm.human_facts(n), exams, filter_triples, self.kb.answers(session=n), {})
            rec["train_seconds"] = None
        rec["recovered"] = note
        self.sessions.append(rec)
        self.log(f"== session {n}: its record was lost to a kill after its checkpoint; {note.split(': ', 1)[0]}")

    def _count_start(self) -> int:
        """This process's start of the run (1, then 2 at the first resume ...), kept durably in
        RUN_DIR/starts before the robot asks anything; question ids carry it, so a resumed run's
        ids never repeat the earlier ones, and the same run gives the same ids."""
        from bt_robot.hri.questions import start_ids

        path = self.run_dir / "starts"
        try:
            k = int(path.read_text().strip()) + 1 if path.exists() else 1
        except ValueError:
            raise UserError(f"{path}: damaged (it holds how many times the run started, a number); write the "
                            "number of earlier starts into it, or any number above it") from None
        atomic.write_text(path, f"{k}\n")
        start_ids(f"p{k}")
        return k

    def _take_pooled(self, session: int) -> None:
        """A fleet's pooled facts the run does not hold, less its exams, held from ``session``
        (0: a new home, trained with its prior) and trained on in it (bt_robot.fleet.pool)."""
        from bt_robot.fleet.pool import take_pooled

        assert self.pooled is not None
        self.log(take_pooled(self.kb, self.pooled, session, withheld=self.exam.withheld))

    def _make_human(self, truth: HouseholdTruth) -> Household:
        """The household of ``truth`` (bt_robot.builders.build_household)."""
        return build_household(self.config, truth, self.ontology, self.live)

    def _make_reasoner(self):
        from bt_robot.reasoner import Reasoner

        return Reasoner(self.kb, self.learner, self.ontology, now=lambda: self.world.clock.now)

    def _answer(self, text: str) -> str:
        if self.ctx.trainer.busy:  # the learner is locked by its session; the KB alone would answer half
            return "I am training right now; ask me again in a moment."
        return self._reasoner.answer(text).text

    def _train_prior(self, thor_train: list | None) -> None:
        """Session 0: the embedding trained on the prior knowledge (``None``: no prior; the
        untrained model is measured, so every run's learning curve starts at 0 questions)."""
        rows = self.kb.fact_rows()  # read once: training does not change them
        filter_triples = self.sessions.filter_triples(rows)
        t0 = time.perf_counter()
        res = None
        pooled = self.sessions.fleet_facts(0, rows, set(thor_train or []))
        if thor_train is not None:
            self.log(f"session 0: training the embedding on {len(thor_train)} prior facts"
                     + (f" and {len(pooled)} pooled by the fleet" if pooled else ""))
            res = self._learn_prior(list(thor_train) + pooled, list(self.exam.valid), filter_triples)
        home, general, taught = self.sessions.exam_now(rows)
        rec = {"session": 0, "prior": True, "train_facts": len(thor_train or []) + len(pooled),
               **({"fleet_facts": len(pooled)} if pooled else {}), **(curves(res) if res else {}),
               "home_exam": evaluate_known(self.learner, home, filter_triples),
               "thor_u_test": evaluate_known(self.learner, general, filter_triples), "exam_taught": taught,
               "train_seconds": round(time.perf_counter() - t0, 3), "confirmed_share": None}
        if res is not None:
            self.sessions.checkpoint(0)
        self.sessions.append(rec)
        what = f"trained: {res.epochs_run} epochs, {rec['train_seconds']:.1f} s" if res else "no prior, untrained"
        self.log(f"== session 0 (prior) {what} | home exam MRR {(rec['home_exam'] or {}).get('mrr', '-')} | "
                 f"THOR_U test MRR {(rec['thor_u_test'] or {}).get('mrr', '-')} "
                 f"Hits@10 {(rec['thor_u_test'] or {}).get('hits10', '-')}")

    def _learn_prior(self, train: list, valid: list, filter_triples: list):
        """Session 0's training, or the same training read back from the cache of an earlier run
        that trained exactly the same (bt_robot.prior_cache); its SessionResult."""
        from bt_robot import prior_cache

        fresh = self.learner.session == 0 and not self.learner.history
        digest = prior_cache.key(self.learner, train, valid, filter_triples) if fresh and prior_cache.enabled() else None
        trained = prior_cache.load(digest) if digest else None
        if trained is not None and trained.history:
            prior_cache.adopt(self.learner, trained)
            self.log(f"session 0: the same training as an earlier run's, read back from the prior cache ({str(digest)[:12]})")
            return self.learner.history[-1]
        from bt_robot.startup import resume_collector

        resume_collector()  # a training makes garbage, and may last: the collector back on (bt_robot.startup)
        res = self.learner.learn_session(train, valid=valid, filter_triples=filter_triples, progress=None)
        if digest:
            prior_cache.store(digest, self.learner)
        return res

    def _restore_state(self) -> dict:
        """A resumed run's clock and battery from state.json; returns the file's contents ({}
        for a new run) for what is restored later (the measurement counters)."""
        p = self.run_dir / "state.json"
        if not (self.resume and p.exists()):
            return {}
        try:
            s = json.loads(p.read_bytes().decode("utf-8"))
            if not isinstance(s, dict):
                raise ValueError("not a JSON object")
            self.world.clock.elapsed = float(s.get("clock_elapsed", 0.0))
            self.world.battery.level = float(s.get("battery", self.world.battery.level))
        except (ValueError, TypeError) as exc:  # JSONDecodeError and UnicodeDecodeError are ValueErrors
            raise UserError(f"{p}: damaged ({type(exc).__name__}: {str(exc)[:120]}); it holds only the clock, battery "
                            "and the session's counters: delete it to resume with those at their start") from None
        return s

    def _save_state(self) -> None:
        atomic.write_json(self.run_dir / "state.json", durable=False, data={
            "clock_elapsed": self.world.clock.elapsed, "battery": self.world.battery.level,
            "ticks": self.ticks, "session": self.kb.current_session,
            **({"ended_early": self.ended_early} if self.ended_early else {}),
            "measurement": self.sessions.counter_state(),
        })

    def _restore_dialogue_memory(self) -> None:
        """What the dialogue remembers (guesses a person rejected, (class, relation) pairs a person
        could not answer or answered with a tail already known), rebuilt from the KB's answers by
        the rules the live dialogue follows (bt_robot.tree.dialogue.DialogueMemory)."""
        from bt_robot.tree.dialogue import DialogueMemory

        self.ctx.memory = DialogueMemory.from_kb(self.kb, members=self.ctx.memory.members)

    # ------------------------------------------------------------------ the loop
    @property
    def done(self) -> bool:
        """Whether every session of the run is trained, or the run ended them early."""
        return self.kb.current_session > self.config.sessions or self.ended_early is not None

    def tick(self) -> float:
        """One step of simulated time and one tick of the tree; returns the tick's own cost (s).

        While a training session runs in the worker, simulated time stands still (the session is
        charged a fixed ``training_sim_seconds`` when it ends), so a run does not depend on how
        fast the machine trains. A tree at rest at the dock (charging, sleeping) is ticked by its
        resting leaf alone while the tick of the whole tree would change nothing else
        (bt_robot.tree.resting; ``rest_ticks = False`` ticks the whole tree every time)."""
        if not self.ctx.trainer.busy:
            self.world.step(self.config.tick_seconds)
        t0 = time.perf_counter()
        rest = self._resting if self.rest_ticks else None
        if rest is not None and rest.holds():  # at rest at the dock: the tick changes the resting leaf alone
            rest.tick()
        else:
            self._tick_tree(self.tree)
            self._resting = self._find_resting(self.tree) if self.rest_ticks else None
        cost = time.perf_counter() - t0
        self.ticks += 1
        recorder = self._recorder
        return recorder.last_cost if recorder is not None else cost  # the tree's own, not the recording's

    def run(self, max_ticks: int | None = None, pace: float | None = None) -> dict[str, Any]:
        """Ticks until every session is trained. ``pace``: wall seconds per tick (live runs).

        What each tick did is recorded by a :class:`Recorder`, the tree's post-tick handler while
        this runs."""
        limit = max_ticks or self.config.max_ticks
        t_start = time.perf_counter()
        sim_start = self.world.clock.elapsed
        tick_costs: list[float] = []
        recorder = Recorder(self.run_dir, self.bb, self._robot_state, live=self.live, every=self.record_every)
        recorder.attach(self.tree)
        self._recorder = recorder
        last_asked = self.ctx.counters.get("questions", 0)
        from bt_robot.startup import start_up_over
        from bt_robot.tree import context as K
        from bt_robot.tree.conditions import nothing_left

        start_up_over()  # the collector back on, what start-up made frozen (bt_robot.startup)
        wait_for_person = getattr(self.human, "wait", None)
        try:
            while not self.done and self.stopped is None and self.ticks < limit:
                tick_costs.append(self.tick())
                # not while the last look's detections wait to be asked about: the round ends with them
                self.ended_early = None if self.bb.get(K.DETECTIONS) else \
                    nothing_left(self.ctx, int(self.bb.get(K.NEW_FACTS) or 0))
                if self.ended_early:
                    self.log(self.ended_early)
                elif getattr(self.human, "gone", False):  # a terminal's input ended: waiting would be for nothing
                    self.stopped = (f"session {self.kb.current_session}: nobody is left to answer (the input ended); "
                                    "the run stops here, with everything answered stored (--resume goes on)")
                    self.log(self.stopped)
                asked = self.ctx.counters.get("questions", 0)
                if self.ticks % 200 == 0 or asked != last_asked:  # after every answer: a resume measures it
                    self._save_state()
                    last_asked = asked
                if self.ctx.trainer.busy:  # let the worker have the cores, 2 ms at most: the tick after it ends comes at once
                    self.ctx.trainer.wait(0.002)
                elif wait_for_person is not None:  # a terminal person's answer is read by another thread:
                    wait_for_person(0.002)  # let it run, 2 ms at most, the tick after it comes at once
                if pace:
                    time.sleep(pace)
        finally:
            self._recorder = None
            recorder.detach(self.tree)
            recorder.close()
            self._save_state()
        wall = time.perf_counter() - t_start
        costs = sorted(tick_costs) or [0.0]
        return {
            "ticks": self.ticks, "wall_seconds": wall,
            "sim_hours": (self.world.clock.elapsed - sim_start) / 3600,
            "tick_ms_median": 1000 * costs[len(costs) // 2], "tick_ms_p99": 1000 * costs[int(len(costs) * 0.99)],
            "questions": self.ctx.counters.get("questions", 0), "done": self.done,
        }

    def _robot_state(self) -> RobotState:
        p = self.world.robot_pose()
        return RobotState(p.x, p.y, p.yaw, self.world.battery.level, self.world.battery.charging,
                          self.world.clock.now.isoformat(), self.world.clock.is_night(), self.kb.current_session,
                          str(self.bb.get("activity")))

    # ------------------------------------------------------------------ outputs
    def _scene_boxes(self):
        return scene_boxes(self.spec, self.world.present)

    def _arrived(self, session: int, names: list[str]) -> None:
        """Objects that came into the home at the start of ``session``: said, drawn, recorded."""
        self.log(f"session {session}: new in the home: " + ", ".join(
            f"{n} ({self.spec.object(n).cls})" for n in names))
        self._write_scene_json()
        if self.live is not None:
            self.live.publish_scene(self._scene_boxes())

    def _write_scene_json(self) -> None:
        boxes = self._scene_boxes()
        atomic.write_json(self.run_dir / "scene.json", [dataclasses.asdict(b) for b in boxes])

    def _publish_static(self) -> None:
        assert self.live is not None
        self.live.publish_scene(self._scene_boxes())
        self.live.set_facts(graph_facts(self.kb, self.fact_rows()))
        self.live.publish_learning(self.sessions.records())
        self.page = PageHandlers(self.kb, self.ctx, self.learner, self.ontology)
        self.page.register(self.live)

    def fact_rows(self) -> list[tuple[str, str, str, str, int]]:
        """(head, relation, tail, source, session) of the prior and human-given facts."""
        return self.kb.fact_rows(sources=["prior", "human-confirmed", "human-corrected", "fleet"])

    def write_outputs(self) -> Path:
        """facts.jsonl, qa.jsonl (from the KB), report.md and plots/."""
        from bt_robot.report import write_report

        atomic.write_jsonl(self.run_dir / "facts.jsonl", (
            {"head": h, "relation": r, "tail": t, "source": src, "session": s, "new": src != "prior"}
            for h, r, t, src, s in self.fact_rows()))
        atomic.write_jsonl(self.run_dir / "qa.jsonl", (
            {
                    "time": qa.asked.isoformat() if qa.asked else None, "session": qa.session,
                    "question_id": qa.question_id, "kind": qa.kind, "question": qa.text, "answer": qa.answer,
                    "outcome": qa.outcome, "fact": list(qa.fact.triple) if qa.fact else None,
                    "statement": None, "person": qa.person,
                    "claims": [[qa.head, qa.relation, t, holds] for t, holds in qa.claims], "hedged": qa.hedged,
            } for qa in self.kb.answers()))
        # every person-given triple, believed or not, then what the robot estimates of each person
        atomic.write_jsonl(self.run_dir / "beliefs.jsonl", [dataclasses.asdict(row) for row in self.kb.beliefs()] + [
            {"person": person, "sensitivity": round(sens, 4), "specificity": round(spec, 4), "answers": n}
            for person, sens, spec, n in self.kb.reliabilities()])
        return write_report(self.run_dir, self.config, self.sessions.records())

    def close(self) -> None:
        """Stops the worker, closes the household, the world and the KB (safe to call twice)."""
        if getattr(self, "ctx", None) is not None:
            self.ctx.trainer.cancel()
        for name in ("human", "world"):
            obj = getattr(self, name, None)
            if obj is not None:
                try:
                    obj.close()
                except Exception as exc:  # noqa: BLE001 - close() runs in a finally: an error closing one part
                    # (SAPIEN's renderer, a person's thread) must neither stop the KB's closing nor hide the run's error
                    self.log(f"closing the {name}: {type(exc).__name__}: {exc}")
        if self._opened:
            self.kb.close()
            self._opened = False


def run_robot(config: RunConfig, run_dir: Path, *, resume: bool = False, live: LiveState | None = None,
              pace: float | None = None, log: Callable[[str], None] | None = None,
              pooled: Path | None = None) -> dict[str, Any]:
    """Runs ``config`` in ``run_dir`` (``resume``: continues it) to its end; returns the run's figures."""
    run = (RobotRun.resume_from(run_dir, config, live=live, log=log, pooled=pooled) if resume
           else RobotRun(config, run_dir, live=live, log=log, pooled=pooled))
    try:
        run.open()
        stats = run.run(pace=pace)
        report = run.write_outputs()
        stats["report"] = str(report)
        return stats
    finally:
        run.close()
