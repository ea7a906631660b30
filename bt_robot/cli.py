"""The ``bt-robot`` command: discovers the sub-commands in :mod:`bt_robot.commands`."""

from __future__ import annotations

import argparse
import atexit
import importlib
import logging
import os
import pkgutil
import sys
import threading
from collections.abc import Sequence
from types import ModuleType
from typing import NoReturn

from bt_robot import __version__, commands
from bt_robot.errors import UserError


def _command_modules() -> list[ModuleType]:
    mods = []
    for info in pkgutil.iter_modules(commands.__path__):
        if info.name.startswith("_"):
            continue
        mod = importlib.import_module(f"{commands.__name__}.{info.name}")
        if hasattr(mod, "NAME") and hasattr(mod, "run"):
            mods.append(mod)
    order = getattr(commands, "ORDER", [])
    mods.sort(key=lambda m: (order.index(m.NAME) if m.NAME in order else len(order), m.NAME))
    return mods


LOG_LEVELS = ("debug", "info", "warning", "error")


def configure_logging(level: str) -> None:
    """Show the ``bt_robot`` loggers' messages of ``level`` and above on stderr (the library only
    logs; the command decides what is shown). Other libraries' loggers are left as they are."""
    logger = logging.getLogger("bt_robot")
    logger.setLevel(getattr(logging, level.upper()))
    if not any(getattr(h, "_bt_robot_cli", False) for h in logger.handlers):
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("bt-robot: %(name)s: %(message)s"))
        handler._bt_robot_cli = True  # type: ignore[attr-defined]
        logger.addHandler(handler)


def log_level(args: argparse.Namespace) -> str:
    """The level the options ask for: ``--log-level``, lowered to info by ``-v``."""
    level = args.log_level
    if args.verbose and LOG_LEVELS.index(level) > LOG_LEVELS.index("info"):
        return "info"
    return level


def command_in(argv: Sequence[str], names: Sequence[str]) -> str | None:
    """The sub-command ``argv`` names: its first word that is a command's name and not the value
    of ``--log-level`` (None: no command, as in ``bt-robot --help``)."""
    skip = False
    for word in argv:
        if skip:
            skip = False
        elif word == "--log-level":
            skip = True
        elif not word.startswith("-"):
            return word if word in names else None
    return None


def build_parser(only: str | None = None, *, lean: bool = False) -> argparse.ArgumentParser:
    """The parser: one sub-command per module of :mod:`bt_robot.commands` with ``NAME`` and ``run``.

    ``lean``: only the command ``only`` gets its options (``add_arguments``), the others their
    name and one-line help, so a command does not import what the others' options need (the
    run's conditions and kinds of human, the experiments' tables); ``bt-robot --help`` then
    imports none of it."""
    parser = argparse.ArgumentParser(
        prog="bt-robot",
        description="A robot that learns a household's knowledge from the people in it.",
        allow_abbrev=False,  # every command's options are spelt out: --model is not --model-dir
    )
    parser.add_argument("--version", action="version", version=f"bt-robot {__version__}")
    parser.add_argument("--log-level", choices=LOG_LEVELS, default="warning",
                        help="which of the library's log messages to show on stderr (default: warning)")
    parser.add_argument("-v", "--verbose", action="store_true",
                        help="show the library's info messages too (--log-level info)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", title="commands")
    parser._bt_intermixed = {}  # type: ignore[attr-defined]
    for mod in _command_modules():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=getattr(mod, "DESCRIPTION", mod.HELP),
                           allow_abbrev=False)
        if lean and mod.NAME != only:
            continue
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run, command=mod.NAME)
        if getattr(mod, "INTERMIXED", False):
            parser._bt_intermixed[mod.NAME] = p  # type: ignore[attr-defined]
    return parser


def _parse(parser: argparse.ArgumentParser, argv: Sequence[str] | None) -> argparse.Namespace:
    """Parses; a command that declares ``INTERMIXED`` takes its options between and after its
    positionals too (``sparql RUN --format csv "SELECT ..."``)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args, extra = parser.parse_known_args(argv)
    if extra:
        sub = parser._bt_intermixed.get(getattr(args, "command", None))  # type: ignore[attr-defined]
        if sub is None:
            parser.error(f"unrecognized arguments: {' '.join(extra)}")
        ns = sub.parse_intermixed_args(argv[argv.index(args.command) + 1:])
        for key, value in vars(args).items():  # the top-level options (--log-level) and the command
            ns.__dict__.setdefault(key, value)
        return ns
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``bt-robot``; the exit code (a :class:`UserError` is printed, not raised)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(command_in(argv, [m.NAME for m in _command_modules()]), lean=True)
    args = _parse(parser, argv)
    configure_logging(log_level(args))
    if not getattr(args, "_run", None):
        parser.print_help()
        return 0
    try:
        return int(args._run(args) or 0)
    except UserError as exc:
        print(f"bt-robot {args.command}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the output went to a pipe that closed (| head): not an error of ours
        sys.stderr.close()
        return 0


def exit_now(code: int) -> NoReturn:
    """Ends the process with exit code ``code``, skipping the interpreter's finalisation.

    A command has closed what it wrote (its files, its KB) by the time it returns; what is left
    at exit is freeing a heap of torch, SAPIEN and matplotlib objects one by one, about a second
    of a run's process. So: the exit handlers (``atexit``: logging's flush, temporary
    directories' clean-up, multiprocessing's) run, stdout and stderr are flushed, and the process
    ends (``os._exit``). The ordinary exit is taken while another non-daemon thread is alive (it
    waits for the thread) and under a profiler or tracer (``python -m cProfile``, a debugger, which
    write their results after the command returns)."""
    main_thread = threading.main_thread()
    if any(t is not main_thread and t.is_alive() and not t.daemon for t in threading.enumerate()):
        sys.exit(code)
    if sys.getprofile() is not None or sys.gettrace() is not None:  # under cProfile, a debugger, coverage:
        sys.exit(code)  # they write their results after the command returns
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            if stream is not None:
                stream.flush()
        except (OSError, ValueError):  # a closed pipe (| head), a closed stream: nothing more to say
            pass
    os._exit(code)


def entry() -> NoReturn:
    """The ``bt-robot`` console script and ``python -m bt_robot.cli``: :func:`main`, then
    :func:`exit_now` with its exit code."""
    exit_now(main())


if __name__ == "__main__":
    entry()
