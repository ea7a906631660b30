"""What questions bought in other homes: the gain rule's tallies start from them.

The ``gain`` rule (:mod:`bt_robot.tree.worth`) weighs a question by the run's own tally of what
such questions bought (:class:`bt_robot.tree.dialogue.Worth`). Before its first answers that tally
is empty, every kind of question reads as a half, and a run's first sessions pay for learning
which questions pay (tuning seeds 1-8: 36.6 and 33.4 questions for sessions 1 and 2's 15 facts,
28.5 for session 4's; docs/robot.md). A robot that has lived in other homes need not start from
nothing: ``[run] worth_prior`` names a table of what the same tallies came to there, and each of
its shares is read as ``[run] worth_prior_weight`` questions asked before the run's own, so it
decides the first questions and the run's own answers outweigh it as they come.

- ``"homes"`` (the default): ``data/worth_prior/homes.json``, made by
  ``bt-robot experiment worth-prior`` from runs on seeds that no report uses;
- ``"none"``: the tallies start empty, as before;
- a path: a table of the same form (``bt-robot experiment worth-prior --out PATH`` writes one,
  from whatever homes and settings a user runs).

The table holds tallies, not settings: ``opened`` (per relation, ``known`` and ``none``: open
questions asked with a tail of (class, relation) known, or none), ``followed`` (per relation:
"Anything else?") and ``guessed`` (per guess group: yes/no guesses a person judged), each
``[asked, paid]`` summed over the homes.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bt_robot.errors import UserError
from bt_robot.paths import DATA_DIR

HOMES = DATA_DIR / "worth_prior" / "homes.json"
"""The table ``[run] worth_prior = "homes"`` reads."""

TABLES = ("opened", "followed", "guessed")


@dataclass(frozen=True)
class WorthPrior:
    """Each tally's share in other homes, read as ``weight`` questions asked before the run's own."""

    opened: Mapping[tuple[str, bool], float]
    followed: Mapping[str, float]
    guessed: Mapping[str, float]
    weight: float
    source: str  # where the table came from (its path)

    def tallies(self, name: str, table: Mapping[Any, list[int]]) -> dict[Any, list[float]]:
        """``table`` (one of the run's :class:`~bt_robot.tree.dialogue.Worth` tables, ``name``
        one of :data:`TABLES`) with this prior's questions added: ``weight`` asked and ``weight``
        times the share paid, for every key the prior has (a key only the run has is its own)."""
        shares: Mapping[Any, float] = getattr(self, name)
        out: dict[Any, list[float]] = {k: [float(a), float(p)] for k, (a, p) in table.items()}
        for key, q in shares.items():
            t = out.setdefault(key, [0.0, 0.0])
            t[0] += self.weight
            t[1] += self.weight * q
        return out


def _tally(value: Any, where: str) -> tuple[int, int]:
    ok = isinstance(value, list) and len(value) == 2 and all(isinstance(v, int) and not isinstance(v, bool)
                                                              for v in value)
    if not ok or not 0 <= value[1] <= value[0]:
        raise UserError(f"{where}: expected [asked, paid], two whole numbers with 0 <= paid <= asked, got {value!r}")
    return value[0], value[1]


def _shares(items: Iterable[tuple[Any, str, Any]], where: str) -> dict[Any, float]:
    """Each (key, its name in the file, its tally) as key -> share paid (a tally never asked left out)."""
    out: dict[Any, float] = {}
    for key, name, value in items:
        asked, paid = _tally(value, f"{where}.{name}")
        if asked:
            out[key] = paid / asked
    return out


def parse(data: Any, source: str, weight: float) -> WorthPrior:
    """A table (the JSON object :func:`table` makes) as a :class:`WorthPrior`; a UserError that
    names ``source`` and the entry when it is not one."""
    if not isinstance(data, dict) or any(not isinstance(data.get(t), dict) for t in TABLES):
        raise UserError(f"{source}: a worth prior is a JSON object with the objects {', '.join(TABLES)} "
                        "(bt-robot experiment worth-prior writes one)")
    opened: list[tuple[tuple[str, bool], str, Any]] = []
    for relation, by_known in data["opened"].items():
        if not isinstance(by_known, dict) or set(by_known) - {"known", "none"}:
            raise UserError(f"{source}: opened.{relation}: expected an object with \"known\" and/or \"none\", "
                            f"got {by_known!r}")
        opened += [((relation, k == "known"), f"{relation}.{k}", v) for k, v in by_known.items()]
    return WorthPrior(opened=_shares(opened, f"{source}: opened"),
                      followed=_shares(((k, k, v) for k, v in data["followed"].items()), f"{source}: followed"),
                      guessed=_shares(((k, k, v) for k, v in data["guessed"].items()), f"{source}: guessed"),
                      weight=float(weight), source=source)


def load(spec: str, weight: float) -> WorthPrior | None:
    """``[run] worth_prior`` (``"homes"``, ``"none"`` or a path) read with ``weight``; None when it
    is ``"none"`` or the weight is 0 (the run's tallies alone). A UserError naming the setting and
    the file when the file is missing or not a table."""
    if spec == "none" or weight <= 0:
        return None
    path = HOMES if spec == "homes" else Path(spec).expanduser()
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise UserError(f"[run] worth_prior = {spec!r}: no such file {path} (\"homes\", \"none\", or a table "
                        "bt-robot experiment worth-prior wrote)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise UserError(f"[run] worth_prior = {spec!r}: {path} is not a JSON table: {e}") from None
    return parse(data, str(path), weight)


def table(worths: Iterable[Any], about: str) -> dict[str, Any]:
    """The JSON object of a worth prior: the tallies of ``worths`` (each a run's
    :class:`~bt_robot.tree.dialogue.Worth`) summed key by key, with ``about`` saying where they
    came from."""
    opened: dict[str, dict[str, list[int]]] = {}
    followed: dict[str, list[int]] = {}
    guessed: dict[str, list[int]] = {}

    def add(t: list[int], tally: list[int]) -> None:
        t[0] += int(tally[0])
        t[1] += int(tally[1])

    for w in worths:
        for (relation, known), tally in w.opened.items():
            add(opened.setdefault(relation, {}).setdefault("known" if known else "none", [0, 0]), tally)
        for relation, tally in w.followed.items():
            add(followed.setdefault(relation, [0, 0]), tally)
        for group, tally in w.guessed.items():
            add(guessed.setdefault(str(group), [0, 0]), tally)
    return {"about": about,
            "opened": {r: dict(sorted(v.items())) for r, v in sorted(opened.items())},
            "followed": dict(sorted(followed.items())), "guessed": dict(sorted(guessed.items()))}
