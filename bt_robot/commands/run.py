"""bt-robot run: the robot's long run in simulation."""

from __future__ import annotations

import argparse
import datetime as dt
from pathlib import Path

NAME = "run"
HELP = "run the robot's long run in the simulated apartment (explore, ask, learn in sessions)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``bt-robot run``."""
    from bt_robot.commands._bounds import integer, number, port, seed

    p.add_argument("--config", type=Path, help="a TOML file with [run], [world], [kge] tables")
    p.add_argument("--run-dir", type=Path, help="where the run keeps its KB, model, logs and report (default runs/<time>)")
    p.add_argument("--resume", type=Path, metavar="RUN_DIR", help="continue a run that stopped or was killed")
    p.add_argument("--sessions", type=integer(1, 10_000), help="learning sessions to complete (default 6)")
    p.add_argument("--scene", help="scene file or name in scenes/ (default: default)")
    from bt_robot.config import PRIOR_KNOWLEDGE

    p.add_argument("--prior", choices=list(PRIOR_KNOWLEDGE), help="prior knowledge (default thor_u)")
    from bt_robot.tree.conditions import TRAINING_CONDITIONS

    p.add_argument("--condition", choices=list(TRAINING_CONDITIONS), help="when to train (default facts): "
                   + "; ".join(f"{k.name}: {k.help}" for k in TRAINING_CONDITIONS.values()))
    from bt_robot.tree.rules import RELATION_RULES

    p.add_argument("--relation-rule", choices=list(RELATION_RULES),
                   help="which relation to ask about (default gain; see docs/robot.md)")
    p.add_argument("--facts-per-session", type=integer(1, 1_000_000), help="'facts' condition: new facts per session (default 15)")
    from bt_robot.hri.kinds import HUMANS

    p.add_argument("--human", choices=list(HUMANS), help="who answers (default simulated): "
                   + "; ".join(f"{k.name}: {k.help}" for k in HUMANS.values()))
    p.add_argument("--human-error-rate", type=number(0.0, 1.0), help="simulated human: share of wrong answers")
    p.add_argument("--household", type=integer(1, 100), metavar="N",
                   help="N simulated people in the home, each with --human-error-rate (default 1; [[members]] in a "
                        "config names them one by one)")
    from bt_robot.config import BELIEFS

    p.add_argument("--belief", choices=BELIEFS, help="how answers become facts: dawid_skene (by evidence, the "
                   "default) or trust (every answer is a fact)")
    p.add_argument("--seed", type=seed, help="seed of everything random")
    p.add_argument("--no-render", action="store_true", help="physics-only world: no rendering, ray-cast detector")
    p.add_argument("--view", action="store_true", help="serve the live view while the robot runs")
    p.add_argument("--host", default="127.0.0.1", help="live view address (default 127.0.0.1)")
    p.add_argument("--port", type=port, default=8080, help="live view port (0: a free one)")
    p.add_argument("--pace", type=number(0.0, MAX_PACE), default=None, help="wall seconds per tick (default: as fast as possible; 0.05 with --view)")
    p.add_argument("--max-ticks", type=integer(1, 10**12), help="stop after this many ticks (the run can be resumed)")
    p.add_argument("--pooled", type=Path, metavar="FILE",
                   help="a fleet's pooled facts (JSON lines, as `bt-robot fleet` writes them): the general facts "
                        "people in other homes confirmed. Those the run does not hold, less its exams, are held as "
                        "source 'fleet' and trained on in this session (docs/fleet.md)")


MAX_PACE = 10.0
"""The slowest --pace taken: wall seconds per tick (a tick is half a simulated second)."""

# With --resume the run's config.toml is the run's own: these flags change the run's course, so
# they are honoured (--sessions is written into config.toml, the others hold for this process) ...
RESUME_HONOURED = ("sessions", "max_ticks", "human", "no_render", "view", "host", "port", "pace", "pooled")
# ... and these would make it another run: refused, with what to do instead.
RESUME_REFUSED = ("config", "run_dir", "scene", "prior", "condition", "facts_per_session", "human_error_rate",
                  "seed", "relation_rule", "household", "belief")
# What a run that got past its start-up leaves; with these and no kb/, resuming would lose data.
PROGRESS_FILES = ("sessions.jsonl", "state.json", "qa.jsonl", "facts.jsonl", "model/LATEST")


def _resume_config(args: argparse.Namespace):
    """The resumed run's config: its config.toml with the honoured flags; refuses the others,
    a run directory that is not one, and one whose knowledge base is gone."""
    from bt_robot.atomic import write_text
    from bt_robot.config import load_config
    from bt_robot.errors import UserError

    run_dir = args.resume
    cfg_path = run_dir / "config.toml"
    try:
        cfg_path.is_file()
    except OSError as exc:  # a name too long, a loop of links
        raise UserError(f"--resume {str(run_dir)[:120]}: cannot be read ({exc.strerror})") from None
    if not cfg_path.exists():
        raise UserError(f"--resume {run_dir}: not a run directory (no config.toml)")
    given = [name for name in RESUME_REFUSED if getattr(args, name, None) is not None]
    if given:
        flags = ", ".join("--" + n.replace("_", "-") for n in given)
        raise UserError(f"--resume {run_dir}: {flags} cannot change a run under way (its settings are in "
                        f"{cfg_path}); start a new run with --run-dir for other settings")
    done = [name for name in PROGRESS_FILES if (run_dir / name).exists()]
    if not (run_dir / "kb" / "FORMAT").exists() and done:
        raise UserError(f"--resume {run_dir}: its knowledge base {run_dir / 'kb'} is missing (deleted?), though the run "
                        f"has {', '.join(done)}; resuming would rebuild it from the prior alone and lose what people "
                        "said. Restore kb/ from a backup, or start a new run")
    stored = load_config(cfg_path)
    _refuse_damage(run_dir)
    _refuse_another_scene(run_dir, stored.scene, cfg_path)
    config = load_config(cfg_path, {"sessions": args.sessions, "max_ticks": args.max_ticks, "human": args.human})
    if args.sessions is not None and args.sessions != stored.sessions:
        print(f"resume: {args.sessions} sessions in all ({cfg_path} said {stored.sessions}; it now says "
              f"{args.sessions})", flush=True)
        stored.sessions = args.sessions  # the run's goal changes for good: later resumes keep it
        write_text(cfg_path, stored.to_toml())
    return config


def _repair_latest(run_dir: Path) -> None:
    """``model/LATEST`` gone or naming a checkpoint that is not there: written again, naming the
    newest whole checkpoint (what the run last saved), and said."""
    from bt_robot.atomic import write_text

    model = run_dir / "model"
    whole = sorted((p for p in model.glob("session_*") if p.name[8:].isdigit() and (p / "state.pt").is_file()),
                   key=lambda p: int(p.name[8:])) if model.is_dir() else []
    latest = model / "LATEST"
    named = latest.read_text(errors="replace").strip() if latest.is_file() else None
    if whole and (named is None or not (model / named / "state.pt").is_file()):
        write_text(latest, whole[-1].name)
        print(f"resume: repaired {latest} (it {'named ' + repr(named) if named else 'was missing'}; "
              f"now {whole[-1].name}, the newest checkpoint)", flush=True)


def _refuse_damage(run_dir: Path) -> None:
    """``bt-robot check`` before a resume: a problem the resume cannot repair is refused, named."""
    from bt_robot.errors import UserError
    from bt_robot.integrity import check_run

    if not (run_dir / "kb" / "FORMAT").exists():
        return  # a run killed before its KB was made: nothing to check
    _repair_latest(run_dir)
    blocking = check_run(run_dir).blocking()
    if blocking:
        more = f" (and {len(blocking) - 1} more: bt-robot check {run_dir})" if len(blocking) > 1 else ""
        raise UserError(f"--resume {run_dir}: the run is damaged and was not resumed: {blocking[0]}{more}")


def _refuse_another_scene(run_dir: Path, scene: str, cfg_path: Path) -> None:
    """A config.toml edited to another scene than the one the run began in (its rooms in
    scene.json) is refused, as ``--scene`` is on a resume."""
    import json

    from bt_robot.capped import read_text
    from bt_robot.errors import UserError
    from bt_robot.world.scene import load_scene, resolve_scene

    saved = run_dir / "scene.json"
    if not saved.is_file():
        return
    try:
        boxes = json.loads(read_text(saved, what="scene record"))
        began = sorted({b["name"] for b in boxes if b.get("kind") == "floor"})
    except (ValueError, KeyError, TypeError, AttributeError):
        raise UserError(f"{saved}: not the run's scene record (JSON boxes); restore it, or start a new run") from None
    rooms = sorted(r.name for r in load_scene(resolve_scene(scene)).rooms)
    if began and rooms != began:
        raise UserError(f"--resume {run_dir}: {cfg_path} names scene {scene!r} (rooms {', '.join(rooms)}), but the run "
                        f"began in another (rooms {', '.join(began)}, {saved}); a run keeps its scene: put its scene "
                        "back in config.toml, or start a new run with --run-dir")


def _check_run_dir(run_dir: Path, resume: bool) -> None:
    """The run directory can be one this process makes and writes in: one line otherwise (nothing
    is made here; the run makes it once its settings are checked)."""
    import os

    from bt_robot.errors import UserError

    flag = "--resume" if resume else "--run-dir"
    shown = str(run_dir)[:120] + ("..." if len(str(run_dir)) > 120 else "")
    try:
        if run_dir.exists() and not run_dir.is_dir():
            raise UserError(f"{flag} {shown}: a file, not a directory; give a directory (new or a run's)")
        ancestor = run_dir.absolute()
        while not ancestor.exists():
            ancestor = ancestor.parent
        name_max = os.pathconf(ancestor, "PC_NAME_MAX")
    except OSError as exc:
        raise UserError(f"{flag} {shown}: cannot be used ({exc.strerror}); give a writable directory with a "
                        "shorter name") from None
    too_long = [part for part in run_dir.parts if len(os.fsencode(part)) > name_max]
    if too_long:
        raise UserError(f"{flag} {shown}: a name in it has {len(os.fsencode(too_long[0])):,} bytes; at most "
                        f"{name_max} are allowed here")
    if not ancestor.is_dir():
        raise UserError(f"{flag} {shown}: {ancestor} is a file, so the run directory cannot be made under it")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise UserError(f"{flag} {shown}: {ancestor} is not writable; give a directory this user can write in")


def run(args: argparse.Namespace) -> int:
    """Run ``bt-robot run`` (a new run, or ``--resume`` one); the exit code. The garbage collector
    is held off through the run's start-up, to its first tick, and put back as it was when the
    command returns (bt_robot.startup)."""
    from bt_robot.startup import collector_held

    with collector_held():
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    from bt_robot.config import load_config
    from bt_robot.hri.kinds import HUMANS
    from bt_robot.robot import run_robot
    from bt_robot.tree.context import check_settings

    if args.resume is not None:
        run_dir = args.resume
        config = _resume_config(args)
    else:
        overrides = {
            "sessions": args.sessions, "scene": args.scene, "prior": args.prior, "condition": args.condition,
            "facts_per_session": args.facts_per_session, "human": args.human,
            "human_error_rate": args.human_error_rate, "seed": args.seed, "max_ticks": args.max_ticks,
            "relation_rule": args.relation_rule, "household": args.household,
        }
        config = load_config(args.config, overrides)
        check_settings(config, str(args.config) if args.config is not None else "defaults")
        if args.belief is not None:
            config.belief = {**config.belief, "model": args.belief}
        run_dir = args.run_dir or Path("runs") / dt.datetime.now().strftime("run-%Y%m%d-%H%M%S")
    _check_run_dir(run_dir, resume=args.resume is not None)
    if args.pooled is not None:
        from bt_robot.fleet.pool import read_pooled

        read_pooled(args.pooled)  # a file that is not one is said before the run starts
    if args.no_render:
        config.world = {**config.world, "render": False}
    live = server = None
    pace = args.pace
    if args.view or HUMANS[config.human].needs_view:
        from bt_robot.live import LiveState
        from bt_robot.viz import serve

        live = LiveState()
        server = serve(live, host=args.host, port=args.port)
        print(f"live view: {server.url}", flush=True)
        pace = 0.05 if pace is None else pace
    try:
        stats = run_robot(config, run_dir, resume=args.resume is not None, live=live, pace=pace, pooled=args.pooled)
    finally:
        if server is not None:
            server.stop()
    print(f"done: {stats['ticks']} ticks, {stats['wall_seconds']:.1f} s wall, {stats['sim_hours']:.2f} simulated hours, "
          f"tick median {stats['tick_ms_median']:.3f} ms; report: {stats['report']}")
    return 0 if stats["done"] else 3
