"""The ``bt-robot`` command: discovers the sub-commands in :mod:`bt_robot.commands`."""

from __future__ import annotations

import argparse
import importlib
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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bt-robot",
        description="A robot that learns a household's knowledge from the people in it.",
    )
    parser.add_argument("--version", action="version", version=f"bt-robot {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", title="commands")
    parser._bt_intermixed = {}  # type: ignore[attr-defined]
    for mod in _command_modules():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=getattr(mod, "DESCRIPTION", mod.HELP))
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
        return sub.parse_intermixed_args(argv[argv.index(args.command) + 1:])
    return args


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = _parse(parser, argv)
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


if __name__ == "__main__":
    sys.exit(main())
