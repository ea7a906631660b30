"""tree.jsonl and robot.jsonl written compact: each line holds what changed since the line before.

**tree.jsonl.** A tree's nodes (their ids, names, kinds, parents and depths) do not change while
it runs, and most of the blackboard does not change between two recorded ticks, so format 2 writes:

- a **shape line** when a recorder meets a tree (a run's start, a resume, another tree)::

      {"version":2,"shape":[{"id":...,"name":...,"kind":...,"parent":...,"depth":...},...]}

  the nodes in pre-order, as :class:`~bt_robot.live.TreeNode` less its status;
- a **snapshot line** per recorded tick, which refers to the last shape line above it::

      {"tick":120,"tick_hz":812.5,"tip":"GoToNextPlace","tick_ms":0.0412,"status":"RFFIS...",
       "changed":{"place":"'bed_1'"}}

  ``status`` holds one letter a node in the shape's order (:data:`STATUS_CODE`; a list of the
  statuses' names when one is not py_trees' four); ``board`` the whole blackboard, or
  ``changed`` the entries that differ from the line before (left out when none do). The first
  snapshot line after a shape line, and every :data:`FULL_EVERY`-th after it, holds the whole
  ``board``: a reader that starts late (at the file's end, or a person with ``tail``) needs the
  shape line and the lines from the last whole board on, not every line, for about 2 % more bytes
  (docs/results/speed/s15/record/line_sizes.txt).

Format 1, one whole :class:`~bt_robot.live.TreeSnapshot` a line (``"nodes"`` and ``"blackboard"``,
as bt-robot wrote before session 15), is still read; a file may hold both (a run made by an
older bt-robot and resumed by this one).

**robot.jsonl.** A line is a whole :class:`~bt_robot.live.RobotState` (its fields, as before), or
``{"delta":true,...}`` with ``sim_time`` and the fields that differ from the line before (most
lines change the battery and the clock alone; the pose, the activity, the session, the night and
the camera change in few). The first
line a recorder writes and every :data:`FULL_EVERY`-th are whole. ``sim_time`` is in every line,
so ``bt-robot ask`` still reads the run's time from the file's last line.

:mod:`bt_robot.viz.run_dir` reads both formats of both files into the same snapshots and states.
Nothing here imports py_trees.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence

from bt_robot.live import TreeSnapshot

VERSION = 2
STATUS_CODE = {"INVALID": "I", "RUNNING": "R", "SUCCESS": "S", "FAILURE": "F"}  # py_trees' Status values
STATUS_NAME = {code: name for name, code in STATUS_CODE.items()}
FULL_EVERY = 100  # a snapshot line holds the whole board at least this often
_COMPACT = (",", ":")
_encode = json.JSONEncoder(separators=_COMPACT).encode  # made once: json.dumps makes an encoder a call for these separators

Shape = Sequence[tuple[str, str, str, "str | None", int]]  # (id, name, kind, parent, depth) a node, in pre-order


def shape_line(shape: Shape) -> str:
    """The line that gives a tree's nodes, less their statuses."""
    return json.dumps({"version": VERSION, "shape": [
        {"id": i, "name": name, "kind": kind, "parent": parent, "depth": depth} for i, name, kind, parent, depth in shape
    ]}, separators=_COMPACT)


def status_text(statuses: Iterable[str]) -> str | list[str]:
    """The nodes' statuses as one letter each; their names as a list when one has no letter."""
    names = list(statuses)
    try:
        return "".join(STATUS_CODE[s] for s in names)
    except KeyError:
        return names


class SnapshotLines:
    """The snapshot lines under one shape line: each holds the board's changes since the line before."""

    def __init__(self, full_every: int = FULL_EVERY) -> None:
        self.full_every = full_every
        self._board: dict[str, str] | None = None
        self._since_full = 0

    def line(self, tick: int, tick_hz: float, tip: str | None, tick_ms: float, status: str | list[str],
             board: dict[str, str]) -> str:
        """One snapshot line; ``board`` is kept (not copied) as the line's board: do not change it after."""
        out: dict = {"tick": tick, "tick_hz": tick_hz, "tip": tip, "tick_ms": tick_ms, "status": status}
        last = self._board
        if last is None or self._since_full + 1 >= self.full_every or not last.keys() <= board.keys():
            out["board"] = board  # whole: the first line, every full_every-th, and when a key went away
            self._since_full = 0
        else:
            changed = {k: v for k, v in board.items() if last.get(k) != v}
            if changed:
                out["changed"] = changed
            self._since_full += 1
        self._board = board
        return _encode(out)


class TreeLogWriter:
    """tree.jsonl's lines for a sequence of snapshots (a shape line whenever the nodes' shape changes)."""

    def __init__(self, full_every: int = FULL_EVERY) -> None:
        self.full_every = full_every
        self._shape: tuple | None = None
        self._lines = SnapshotLines(full_every)

    def lines(self, s: TreeSnapshot) -> list[str]:
        """The lines that record ``s`` after the snapshots given before it."""
        shape = tuple((n.id, n.name, n.kind, n.parent, n.depth) for n in s.nodes)
        out = []
        if shape != self._shape:
            out.append(shape_line(shape))
            self._shape, self._lines = shape, SnapshotLines(self.full_every)
        out.append(self._lines.line(s.tick, s.tick_hz, s.tip, s.tick_ms, status_text(n.status for n in s.nodes),
                                    dict(s.blackboard)))
        return out


def _same(a: object, b: object) -> bool:
    """Whether ``a`` and ``b`` write the same JSON (0.0 and -0.0, 1 and True, are not the same)."""
    return type(a) is type(b) and a == b and (not isinstance(a, float) or str(a) == str(b))


class RobotLines:
    """robot.jsonl's lines: whole states now and then, between them ``sim_time`` and what changed."""

    ALWAYS = "sim_time"

    def __init__(self, full_every: int = FULL_EVERY) -> None:
        self.full_every = full_every
        self._last: dict | None = None
        self._since_full = 0

    def line(self, fields: dict) -> str:
        """One line for the state whose fields (``vars(state)``) are ``fields``."""
        last = self._last
        self._last = fields
        if last is None or self._since_full + 1 >= self.full_every or last.keys() != fields.keys():
            self._since_full = 0
            return _encode(fields)
        self._since_full += 1
        out: dict = {"delta": True}
        out.update((k, v) for k, v in fields.items() if k == self.ALWAYS or not _same(v, last[k]))
        return _encode(out)


__all__ = ["FULL_EVERY", "STATUS_CODE", "STATUS_NAME", "RobotLines", "SnapshotLines", "TreeLogWriter", "VERSION",
           "shape_line", "status_text"]
