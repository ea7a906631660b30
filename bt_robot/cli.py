"""The ``bt-robot`` command: discovers the sub-commands in :mod:`bt_robot.commands`."""

from __future__ import annotations

import argparse
import importlib
import logging
import pkgutil
import sys
from collections.abc import Sequence
from types import ModuleType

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


def build_parser() -> argparse.ArgumentParser:
    """The parser: one sub-command per module of :mod:`bt_robot.commands` with ``NAME`` and ``run``."""
    parser = argparse.ArgumentParser(
        prog="bt-robot",
        description="A robot that learns a household's knowledge from the people in it.",
    )
    parser.add_argument("--version", action="version", version=f"bt-robot {__version__}")
    parser.add_argument("--log-level", choices=LOG_LEVELS, default="warning",
                        help="which of the library's log messages to show on stderr (default: warning)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", title="commands")
    for mod in _command_modules():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=getattr(mod, "DESCRIPTION", mod.HELP))
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``bt-robot``; the exit code (a :class:`UserError` is printed, not raised)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    configure_logging(args.log_level)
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


if __name__ == "__main__":
    sys.exit(main())
