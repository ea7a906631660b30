"""``bt-robot ask``: ask the robot of a run a question ("where is the mug?")."""

from __future__ import annotations

import argparse
import json
from datetime import datetime, timezone
from pathlib import Path

NAME = "ask"
HELP = "ask a run's robot a question, e.g. bt-robot ask \"where is the mug?\" (experience or general knowledge)"
DESCRIPTION = (
    "Answers a question from a run's knowledge base (RUN_DIR/kb: what the robot saw, and the facts it "
    "holds) and its embedding (RUN_DIR/model: guesses, with scores). Specific questions (\"where is the "
    "mug?\", \"which mugs did you see in the kitchen today?\", \"what is on the counter?\") are answered "
    "from experience when there is some; general ones (\"where are mugs usually?\", \"what is a mug made "
    "of?\", \"what can a knife be used for?\", \"what can be done with an apple?\", \"what state can a "
    "laptop be in?\") from knowledge. Times are told against the run's simulated clock. Without --run the "
    "newest run under runs/ is used. A running robot holds its KB locked: ask it through the live view's "
    "chat instead."
)
RUNS_DIR = Path("runs")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``bt-robot ask``."""
    parser.add_argument("question", nargs="+", help="the question, in plain English (quote it)")
    parser.add_argument("--run", "--run-dir", dest="run", type=Path, metavar="RUN_DIR",
                        help="the run directory (default: the newest under runs/)")
    parser.add_argument("--now", metavar="ISO_TIME",
                        help="the time 'ago' is counted from (default: the run's last simulated time)")
    parser.add_argument("--json", action="store_true", help="print the answer, its route, facts and predictions as JSON")


def latest_run(runs: Path = RUNS_DIR) -> Path | None:
    """The newest directory under ``runs`` that holds a KB."""
    if not runs.is_dir():
        return None
    cands = [d for d in runs.iterdir() if d.is_dir() and (d / "kb").is_dir()]
    return max(cands, key=lambda d: (d / "kb").stat().st_mtime) if cands else None


def _run_dir(args: argparse.Namespace) -> Path:
    from bt_robot.errors import UserError

    if args.run is not None:
        d = args.run
        if not d.is_dir():
            raise UserError(f"{d}: no such run directory")
        if not (d / "kb").is_dir():
            raise UserError(f"{d} is not a run directory: it has no kb/ (start a run with `bt-robot run --run-dir {d}`)")
        return d
    d = latest_run()
    if d is None:
        raise UserError(f"no run to ask: {RUNS_DIR}/ holds no run with a kb/ directory; start one with "
                        f"`bt-robot run`, or give --run RUN_DIR")
    return d


class LazyLearner:
    """A run's checkpoint, loaded (torch and all) at the first use of one of its attributes: a
    question answered from experience never reads the embedding."""

    def __init__(self, path: Path) -> None:
        self._path = path
        self._learner = None
        self.error: Exception | None = None  # a damaged checkpoint's UserError, for the command to raise

    def __getattr__(self, name: str):
        if name.startswith("_"):
            raise AttributeError(name)
        if self._learner is None:
            from bt_robot.integrity import load_checkpoint

            try:
                self._learner = load_checkpoint(self._path)
            except Exception as exc:
                self.error = exc
                raise
        return getattr(self._learner, name)


def _load_learner(d: Path):
    """The run's newest embedding checkpoint (loaded when first used), or None when it has none."""
    from bt_robot.sessions import latest_checkpoint

    model = d / "model"
    latest = latest_checkpoint(d)
    if latest is not None:
        return LazyLearner(latest)
    if (model / "state.pt").is_file():
        return LazyLearner(model)
    return None


def _parse_time(text: str) -> datetime:
    from bt_robot.errors import UserError

    try:
        t = datetime.fromisoformat(text)
    except ValueError:
        raise UserError(f"--now {text!r}: expected an ISO 8601 time such as 2026-12-13T12:30:00+00:00") from None
    return t if t.tzinfo else t.replace(tzinfo=timezone.utc)


def run_time(d: Path, kb) -> datetime:
    """The run's last simulated time: robot.jsonl's last state, else the newest sighting, else now."""
    from bt_robot.errors import UserError

    log = d / "robot.jsonl"
    if log.is_file():
        with log.open("rb") as fh:  # only the end of the log: it grows by a line every few ticks
            start = max(0, fh.seek(0, 2) - 16384)
            fh.seek(start)
            tail = fh.read().decode("utf-8", errors="replace").splitlines()
        lines = [ln for ln in (tail[1:] if start else tail) if ln.strip()]  # the first may be cut
        for line in reversed(lines[-5:]):
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue
            for key in ("sim_time", "time", "clock"):
                if isinstance(rec.get(key), str):
                    try:
                        return _parse_time(rec[key])
                    except UserError:  # not an ISO time: the next key, or the KB's sightings
                        pass
    try:
        seen = kb.instances()
        if seen:
            return max(s.time for s in seen)
    except (UserError, OSError, ValueError):  # a KB that cannot say: the wall clock
        pass
    return datetime.now(timezone.utc)


def run(args: argparse.Namespace) -> int:
    """Run ``bt-robot ask``; the exit code."""
    from bt_robot.errors import UserError
    from bt_robot.kb import KnowledgeBase
    from bt_robot.ontology import default_ontology
    from bt_robot.reasoner import Reasoner

    question = " ".join(args.question).strip()
    if not question:
        raise UserError('an empty question: ask something, e.g. bt-robot ask "Where is the mug?"')
    d = _run_dir(args)
    ontology = default_ontology()
    learner = _load_learner(d)
    try:
        kb = KnowledgeBase.open(d / "kb", ontology, create=False, read_only=True)  # ask never writes
    except UserError as exc:
        if "in use" in str(exc):
            raise UserError(f"{exc}. While the robot runs, ask it in the live view's chat "
                            f"(bt-robot run --view).") from None
        raise
    with kb:
        now = _parse_time(args.now) if args.now else run_time(d, kb)
        reasoner = Reasoner(kb, learner, ontology, now=lambda: now)
        answer = reasoner.answer(question)
    if isinstance(learner, LazyLearner) and learner.error is not None:
        raise learner.error  # the answer needed the model and its checkpoint is damaged: say so, as an error
    if args.json:
        print(json.dumps({
            "run": str(d), "now": now.isoformat(), "route": answer.route, "text": answer.text,
            "facts": [f if isinstance(f, (list, tuple)) else {**vars(f), "time": f.time.isoformat()} for f in answer.facts],
            "predictions": [vars(p) for p in answer.predictions],
        }, indent=2, default=str))
    else:
        print(answer.text)
    return 0
