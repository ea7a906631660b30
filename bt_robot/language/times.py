"""Time phrases: reading a question's time window, and saying when something happened.

"this morning", "last 3 hours" -> :func:`time_phrase`, and :func:`window` turns one into a
(start, end) pair; :func:`when_said` / :func:`when_short` / :func:`ago` say a time against now
("at 10:31 (2 hours ago)", "yesterday 18:02, 1 day ago").
"""

from __future__ import annotations

import re
from datetime import datetime, timedelta

__all__ = ["ago", "time_phrase", "when_said", "when_short", "window"]


def time_phrase(tokens: list[str]) -> str | None:
    """The time window a question names: "today", "this morning", "last 3 hours" ... or None."""
    joined = " ".join(tokens)
    for phrase in ("this morning", "this afternoon", "this evening", "today", "yesterday", "tonight"):
        if phrase in joined:
            return phrase
    m = re.search(r"\b(?:last|past|previous)\s+(\d+|an|a|one|two|three)?\s*(minute|minutes|hour|hours|day|days)\b", joined)
    if m:
        n = {"an": 1, "a": 1, "one": 1, "two": 2, "three": 3, None: 1}.get(m.group(1), None)
        n = n if n is not None else int(m.group(1))
        unit = m.group(2).rstrip("s")
        return f"last {n} {unit}{'s' if n != 1 else ''}"
    return None


def ago(delta: timedelta) -> str:
    """'just now', '5 minutes ago', '2 hours ago', '3 days ago'."""
    s = delta.total_seconds()
    if s < 0:
        return "in the future"
    if s < 60:
        return "just now"
    for unit, size in (("day", 86400), ("hour", 3600), ("minute", 60)):
        if s >= size:
            n = int(s // size)
            return f"{n} {unit}{'s' if n != 1 else ''} ago"
    return "just now"


def when_short(t: datetime, now: datetime) -> str:
    """'10:31, 2 hours ago' (for lists in parentheses)."""
    if t.tzinfo is not None and now.tzinfo is not None:
        t = t.astimezone(now.tzinfo)
    clock = t.strftime("%H:%M")
    if t.date() == now.date():
        day = clock
    elif t.date() == (now - timedelta(days=1)).date():
        day = f"yesterday {clock}"
    else:
        day = f"{t.day} {t.strftime('%b')} {clock}"
    return f"{day}, {ago(now - t)}"


def when_said(t: datetime, now: datetime) -> str:
    """'at 10:31 (2 hours ago)', 'yesterday at 18:02 (...)', 'on 3 Jan at 09:00 (...)'."""
    if t.tzinfo is not None and now.tzinfo is not None:
        t = t.astimezone(now.tzinfo)
    clock = t.strftime("%H:%M")
    if t.date() == now.date():
        day = f"at {clock}"
    elif t.date() == (now - timedelta(days=1)).date():
        day = f"yesterday at {clock}"
    else:
        day = f"on {t.day} {t.strftime('%b')} at {clock}"
    return f"{day} ({ago(now - t)})"


def window(when: str | None, now: datetime) -> tuple[datetime | None, datetime | None]:
    """(start, end) of a :func:`time_phrase` around ``now``; None: open on that side."""
    if when is None:
        return None, None
    midnight = now.replace(hour=0, minute=0, second=0, microsecond=0)
    if when == "today":
        return midnight, None
    if when == "yesterday":
        return midnight - timedelta(days=1), midnight
    if when == "this morning":
        return midnight, midnight + timedelta(hours=12)
    if when == "this afternoon":
        return midnight + timedelta(hours=12), midnight + timedelta(hours=18)
    if when in ("this evening", "tonight"):
        return midnight + timedelta(hours=18), None
    m = re.match(r"last (\d+) (minute|hour|day)", when)
    if m:
        n, unit = int(m.group(1)), m.group(2)
        return now - timedelta(**{unit + "s": n}), None
    return None, None
