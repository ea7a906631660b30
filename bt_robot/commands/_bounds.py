"""Numbers and addresses given on the command line, checked where argparse reads them: a value
out of range is ``bt-robot CMD: error: argument --X: ...`` (exit 2) naming the allowed range."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from urllib.parse import urlsplit

SEED_MAX = 2**32 - 1
"""numpy's and torch's seeds are 32-bit."""


def integer(low: int, high: int) -> Callable[[str], int]:
    """An argparse type: an integer from ``low`` to ``high``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number (from {low:,} to {high:,})") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{text} is out of range: give {low:,} to {high:,}")
        return value

    parse.__name__ = "integer"
    return parse


def number(low: float, high: float, *, above: bool = False) -> Callable[[str], float]:
    """An argparse type: a finite number from ``low`` (or above it, with ``above``) to ``high``."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        ok = math.isfinite(value) and (value > low if above else value >= low) and value <= high
        if not ok:
            raise argparse.ArgumentTypeError(f"{text} is out of range: give a number {'above' if above else 'from'} "
                                             f"{low:g} {'and at most' if above else 'to'} {high:g}")
        return value

    parse.__name__ = "number"
    return parse


seed = integer(0, SEED_MAX)
port = integer(0, 65535)


def endpoint(text: str) -> str:
    """An argparse type: an ``http(s)://host[:port]/...`` URL with a host and a port that can be."""
    try:
        parts = urlsplit(text)
        port_number = parts.port  # raises ValueError past 65535
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"{text!r}: not a usable URL ({exc})") from None
    if parts.scheme not in ("http", "https") or not parts.hostname:
        raise argparse.ArgumentTypeError(f"{text!r}: give an http(s):// URL with a host, e.g. http://127.0.0.1:7878/query")
    if port_number == 0:
        raise argparse.ArgumentTypeError(f"{text!r}: port 0 is not a server's port")
    return text
