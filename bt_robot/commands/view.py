"""``bt-robot view RUN_DIR``: the live view of a finished or resumed run (or ``--demo``)."""

from __future__ import annotations

import argparse
import time

NAME = "view"
HELP = "show a run (or a scripted demo robot) in the browser, on viser"
DESCRIPTION = (
    "Serves a web page that shows a run directory written by 'bt-robot run': the apartment and "
    "the path the robot drove, the knowledge graph, the last behaviour-tree snapshot (with a "
    "slider to replay), the questions and answers, and the learning curves. With --demo, a "
    "scripted robot runs instead and the page is the human: answer its questions with a click. "
    "Binds 127.0.0.1 unless --host says otherwise; Ctrl-C stops."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``bt-robot view``."""
    parser.add_argument("run_dir", nargs="?", help="the run directory (scene.json, facts.jsonl, qa.jsonl, ...)")
    parser.add_argument("--demo", action="store_true", help="serve a scripted robot instead of a run directory")
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1; 0.0.0.0 for all)")
    from bt_robot.commands._bounds import number, port

    parser.add_argument("--port", type=port, default=8080, help="port (default 8080; 0 picks a free one; the next free one is used if taken)")
    parser.add_argument("--exit-after", type=number(0.0, 10**7, above=True), default=None, metavar="SECONDS",
                        help="stop after this many seconds (for tests and scripts)")


def run(args: argparse.Namespace) -> int:
    """Run ``bt-robot view``; the exit code."""
    from bt_robot.errors import UserError

    if args.demo == bool(args.run_dir):
        raise UserError("give either a run directory or --demo (e.g. 'bt-robot view runs/latest' or 'bt-robot view --demo')")
    if not 0 <= args.port <= 65535:
        raise UserError(f"--port {args.port} is not a port number; use 0..65535 (0 = a free port)")
    if args.exit_after is not None and args.exit_after < 0:
        raise UserError(f"--exit-after {args.exit_after} is negative; give seconds >= 0")
    from bt_robot.viz import load_recording, serve

    robot = None
    recording = None
    if args.demo:
        from bt_robot.live import LiveState
        from bt_robot.viz.demo import ScriptedRun

        live = LiveState()
        robot = ScriptedRun(live)
    else:
        recording = load_recording(args.run_dir)
        live = recording.live
        print(recording.summary(), flush=True)
    try:
        view = serve(live, host=args.host, port=args.port, recording=recording)
    except OSError as exc:
        raise UserError(f"cannot listen on {args.host}:{args.port}: {exc}") from None
    if robot is not None:
        robot.start()
    print(f"view: {view.url}  (Ctrl-C to stop)", flush=True)
    try:
        deadline = None if args.exit_after is None else time.monotonic() + args.exit_after
        while deadline is None or time.monotonic() < deadline:
            time.sleep(0.2)
    finally:
        view.stop()
        if robot is not None:
            robot.stop()
    return 0
