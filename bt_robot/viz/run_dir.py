"""Reading a finished (or resumed) run's directory back into a :class:`LiveState`.

Layout written by the robot: ``scene.json``, ``facts.jsonl``, ``qa.jsonl``,
``sessions.jsonl``, ``tree.jsonl``, ``robot.jsonl``. Missing files are reported, not fatal;
a malformed line raises :class:`~bt_robot.errors.DataFileError` with its file and line.
tree.jsonl and robot.jsonl are read in either format: 1, a whole snapshot or state a line, and
2, what changed since the line before (:mod:`bt_robot.run_log`, which :func:`write_run` writes).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bt_robot.errors import DataFileError, UserError
from bt_robot.live import ChatLine, GraphFact, LiveState, RobotState, SceneBox, TreeNode, TreeSnapshot
from bt_robot.run_log import STATUS_NAME, VERSION, RobotLines, TreeLogWriter

RUN_FILES = {
    "scene.json": "the apartment's boxes",
    "facts.jsonl": "the knowledge graph",
    "qa.jsonl": "the questions and answers",
    "sessions.jsonl": "the learning sessions",
    "tree.jsonl": "the behaviour tree",
    "robot.jsonl": "the robot's path",
}


@dataclass
class Recording:
    """A run read from disk: the state to show plus what only a recording has."""

    live: LiveState
    run_dir: Path
    tree_snapshots: list[TreeSnapshot] = field(default_factory=list)
    robot_path: list[RobotState] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)

    def summary(self) -> str:
        """One line: what was read from the run directory and what was missing."""
        present = [n for n in RUN_FILES if n not in self.missing]
        text = f"run {self.run_dir}: read {', '.join(present) or 'nothing'}"
        if self.missing:
            text += "; missing " + ", ".join(f"{n} ({RUN_FILES[n]})" for n in self.missing)
        return text


def _make(cls: type, data: Any, path: Path, line: int | None) -> Any:
    """A dataclass from a dict, with a helpful error for missing or unknown fields."""
    if not isinstance(data, dict):
        raise DataFileError(path, line, f"expected a JSON object for {cls.__name__}, got {type(data).__name__}")
    names = {f.name for f in dataclasses.fields(cls)}
    required = {
        f.name for f in dataclasses.fields(cls)
        if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    }
    missing = sorted(required - data.keys())
    if missing:
        raise DataFileError(path, line, f"{cls.__name__} lacks {', '.join(missing)} (fields: {', '.join(sorted(names))})")
    kwargs = {k: v for k, v in data.items() if k in names}
    for k in ("center", "size", "color"):
        if k in kwargs and isinstance(kwargs[k], list):
            kwargs[k] = tuple(kwargs[k])
    try:
        return cls(**kwargs)
    except TypeError as exc:
        raise DataFileError(path, line, f"bad {cls.__name__}: {exc}") from None


def _text(path: Path) -> str:
    """A run file's text; a file that is not UTF-8 (binary, damaged) is a DataFileError naming it."""
    data = path.read_bytes()
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise DataFileError(path, line, f"not UTF-8 text (byte 0x{data[exc.start]:02x}): the file is damaged; "
                                        "delete it (the view shows the rest) or restore it") from None


def _jsonl(path: Path, appended: bool = False) -> list[tuple[int, Any]]:
    """The JSON lines of ``path`` with their numbers. ``appended``: a log the run appends to as it
    goes (tree.jsonl, robot.jsonl, sessions.jsonl), whose last line a kill may have cut short: that line, when it
    has no newline and does not parse, is left out; any other bad line is an error."""
    out = []
    lines = _text(path).split("\n")
    for no, text in enumerate(lines, start=1):
        if not text.strip():
            continue
        try:
            out.append((no, json.loads(text)))
        except json.JSONDecodeError as exc:
            if appended and no == len(lines):  # no newline after it: the write a kill cut short
                break
            raise DataFileError(path, no, f"not valid JSON ({exc.msg} at column {exc.colno})") from None
    return out


def _tree(data: Any, path: Path, line: int) -> TreeSnapshot:
    """A format-1 line: one whole snapshot."""
    if not isinstance(data, dict):
        raise DataFileError(path, line, "expected a JSON object with tick, tick_hz, tip, nodes, blackboard")
    nodes = tuple(_make(TreeNode, n, path, line) for n in data.get("nodes", []))
    try:
        return TreeSnapshot(
            tick=int(data.get("tick", 0)),
            tick_hz=float(data.get("tick_hz", 0.0)),
            tip=data.get("tip"),
            nodes=nodes,
            blackboard={str(k): str(v) for k, v in (data.get("blackboard") or {}).items()},
            tick_ms=float(data.get("tick_ms", 0.0)),
        )
    except (TypeError, ValueError) as exc:
        raise DataFileError(path, line, f"bad tree snapshot: {exc}") from None


def _shape(data: dict, path: Path, line: int) -> list[tuple[str, str, str, str | None, int]]:
    """A format-2 shape line's nodes (id, name, kind, parent, depth), in pre-order."""
    version = data.get("version")
    if version != VERSION:
        raise DataFileError(path, line, f"a tree shape line of format {version!r}: this bt-robot reads formats 1 and "
                                        f"{VERSION} (a newer bt-robot wrote it?)")
    nodes = data["shape"]
    if not isinstance(nodes, list):
        raise DataFileError(path, line, "a tree shape line's 'shape' must be a list of nodes")
    out = []
    for n in nodes:
        node = _make(TreeNode, {**n, "status": ""} if isinstance(n, dict) else n, path, line)
        out.append((node.id, node.name, node.kind, node.parent, node.depth))
    return out


def _board(value: Any, path: Path, line: int, what: str) -> dict[str, str]:
    if not isinstance(value, dict):
        raise DataFileError(path, line, f"a tree snapshot's {what!r} must be a JSON object")
    return {str(k): str(v) for k, v in value.items()}


def _trees(rows: list[tuple[int, Any]], path: Path) -> list[TreeSnapshot]:
    """tree.jsonl's snapshots, from lines of format 1 (a whole snapshot each) and 2 (a shape line,
    then per snapshot its statuses and the board's changes; :mod:`bt_robot.run_log`)."""
    out: list[TreeSnapshot] = []
    shape: list[tuple[str, str, str, str | None, int]] | None = None
    nodes_of: dict[str, tuple[TreeNode, ...]] = {}  # a status string -> the shape's nodes with those statuses
    board: dict[str, str] | None = None
    for no, d in rows:
        if isinstance(d, dict) and "shape" in d:
            shape, nodes_of, board = _shape(d, path, no), {}, None
            continue
        if not (isinstance(d, dict) and "status" in d):
            out.append(_tree(d, path, no))
            continue
        if shape is None:
            raise DataFileError(path, no, "a tree snapshot line (format 2) before any shape line: the file lacks "
                                          "the tree's nodes (its start is lost?)")
        status = d["status"]
        nodes = nodes_of.get(status) if isinstance(status, str) else None
        if nodes is None:
            names = [STATUS_NAME.get(c) for c in status] if isinstance(status, str) else status
            if not isinstance(names, list) or len(names) != len(shape) or not all(isinstance(s, str) for s in names):
                raise DataFileError(path, no, f"a tree snapshot's 'status' must give one of "
                                              f"{''.join(STATUS_NAME)} (or a status name) for each of the "
                                              f"{len(shape)} nodes of the shape line above it")
            nodes = tuple(TreeNode(i, name, kind, s, parent, depth)
                          for (i, name, kind, parent, depth), s in zip(shape, names))
            if isinstance(status, str):
                nodes_of[status] = nodes
        if "board" in d:
            board = _board(d["board"], path, no, "board")
        elif board is None:
            raise DataFileError(path, no, "a tree snapshot line gives the blackboard's changes, but no line since "
                                          "the shape line gave the whole board")
        else:
            board = {**board, **_board(d.get("changed") or {}, path, no, "changed")}
        try:
            out.append(TreeSnapshot(int(d["tick"]), float(d.get("tick_hz", 0.0)), d.get("tip"), nodes, board,
                                    float(d.get("tick_ms", 0.0))))
        except (KeyError, TypeError, ValueError) as exc:
            raise DataFileError(path, no, f"bad tree snapshot: {exc!r}") from None
    return out


def _robot_path(rows: list[tuple[int, Any]], path: Path) -> list[RobotState]:
    """robot.jsonl's states: whole lines, and ``"delta"`` lines that give what changed since the
    line before (:mod:`bt_robot.run_log`)."""
    out: list[RobotState] = []
    last: dict | None = None
    for no, d in rows:
        if isinstance(d, dict) and d.get("delta") is True:
            if last is None:
                raise DataFileError(path, no, "a robot state's changes (\"delta\") before any whole state: the "
                                              "line they change is not in the file")
            d = {**last, **d}
        out.append(_make(RobotState, d, path, no))
        last = d
    return out


def _qa_chat(row: dict, path: Path, line: int) -> list[tuple[str, str]]:
    if not isinstance(row, dict) or "question" not in row:
        raise DataFileError(path, line, "expected a JSON object with at least 'question' (and answer, outcome, fact)")
    session = row.get("session")
    when = str(row.get("time") or "")
    clock = when[11:16] if len(when) >= 16 and when[10] == "T" else ""
    tags = ", ".join(t for t in (f"session {session}" if session is not None else "", clock) if t)
    prefix = f"[{tags}] " if tags else ""
    lines = [("robot", prefix + str(row["question"]))]
    answer = row.get("answer")
    lines.append(("human", str(answer)) if answer is not None else ("system", "(no answer)"))
    outcome = row.get("outcome")
    if outcome or row.get("statement"):
        lines.append(("system", f"{outcome or ''}{': ' + str(row['statement']) if row.get('statement') else ''}"))
    return lines


def load_recording(run_dir: str | Path) -> Recording:
    """Reads ``run_dir`` into a fresh :class:`LiveState` (and the recorded history)."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise UserError(
            f"run directory {run_dir} does not exist or is not a directory; "
            f"expected a directory with {', '.join(RUN_FILES)} (written by 'bt-robot run')"
        )
    live = LiveState()
    rec = Recording(live=live, run_dir=run_dir)
    for name in RUN_FILES:
        if not (run_dir / name).is_file():
            rec.missing.append(name)
    if len(rec.missing) == len(RUN_FILES):
        raise UserError(f"{run_dir} holds none of the run files ({', '.join(RUN_FILES)}); is it a run directory?")

    path = run_dir / "scene.json"
    if path.is_file():
        try:
            boxes = json.loads(_text(path))
        except json.JSONDecodeError as exc:
            raise DataFileError(path, exc.lineno, f"not valid JSON ({exc.msg})") from None
        if not isinstance(boxes, list):
            raise DataFileError(path, None, "expected a JSON list of SceneBox objects")
        live.publish_scene([_make(SceneBox, b, path, None) for b in boxes])

    path = run_dir / "facts.jsonl"
    if path.is_file():
        facts = [_make(GraphFact, d, path, no) for no, d in _jsonl(path)]
        beliefs = run_dir / "beliefs.jsonl"  # the belief in each person-given triple, and the doubted ones
        if beliefs.is_file():
            facts = _with_beliefs(facts, beliefs)
        live.set_facts(facts)

    path = run_dir / "sessions.jsonl"
    if path.is_file():
        sessions = []
        for no, d in _jsonl(path, appended=True):
            if not isinstance(d, dict):
                raise DataFileError(path, no, "expected a JSON object per session")
            sessions.append(d)
        live.publish_learning(sessions)

    path = run_dir / "tree.jsonl"
    if path.is_file():
        rec.tree_snapshots = _trees(_jsonl(path, appended=True), path)
        if rec.tree_snapshots:
            live.publish_tree(rec.tree_snapshots[-1])

    path = run_dir / "robot.jsonl"
    if path.is_file():
        rec.robot_path = _robot_path(_jsonl(path, appended=True), path)
        if rec.robot_path:
            live.publish_robot(rec.robot_path[-1])

    path = run_dir / "qa.jsonl"
    chat: list[tuple[str, str]] = []
    if path.is_file():
        for no, d in _jsonl(path):
            chat.extend(_qa_chat(d, path, no))
    chat.append(("system", rec.summary()))
    for speaker, text in chat:
        live.say(speaker, text)
    return rec


def _with_beliefs(facts: list[GraphFact], path: Path) -> list[GraphFact]:
    """``facts`` with each person-given one's belief and who told it, and the answers the robot
    doubted at the end (drawn as doubted), from a run's beliefs.jsonl."""
    from dataclasses import replace

    rows = {}
    for no, d in _jsonl(path):
        if not isinstance(d, dict):
            raise DataFileError(path, no, "expected a JSON object per line")
        if "head" in d:
            try:
                rows[(d["head"], d["relation"], d["tail"])] = (float(d["belief"]), str(d["status"]),
                                                               ", ".join(d.get("people") or []) or None)
            except (KeyError, TypeError, ValueError):
                raise DataFileError(path, no, "a belief row needs head, relation, tail, belief and status") from None
    out = []
    for f in facts:
        row = rows.pop((f.head, f.relation, f.tail), None)
        out.append(replace(f, belief=row[0], person=row[2]) if row and f.source != "prior" else f)
    session = max((f.session for f in facts), default=0)
    out += [GraphFact(h, r, t, "human-confirmed", session, belief=b, person=who, status="doubted")
            for (h, r, t), (b, status, who) in sorted(rows.items()) if status == "doubted"]
    return out


def load_run(run_dir: str | Path) -> LiveState:
    """The :class:`LiveState` of a finished run (for ``bt-robot view RUN_DIR``)."""
    return load_recording(run_dir).live


def write_run(run_dir: str | Path, live: LiveState, tree_history: list[TreeSnapshot] = (), robot_path: list[RobotState] = (), qa: list[dict] = ()) -> Path:  # type: ignore[assignment]
    """Writes a run directory in the layout above (used by the demo and the tests)."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "scene.json").write_text(json.dumps([dataclasses.asdict(b) for b in live.scene]), encoding="utf-8")
    with (run_dir / "facts.jsonl").open("w", encoding="utf-8") as fh:
        for f in live.facts:
            fh.write(json.dumps(dataclasses.asdict(f)) + "\n")
    with (run_dir / "sessions.jsonl").open("w", encoding="utf-8") as fh:
        for s in live.learning:
            fh.write(json.dumps(s) + "\n")
    trees = list(tree_history) or ([live.tree] if live.tree else [])
    with (run_dir / "tree.jsonl").open("w", encoding="utf-8") as fh:
        writer = TreeLogWriter()  # format 2, as a run writes it
        for t in trees:
            fh.writelines(line + "\n" for line in writer.lines(t))
    robots = list(robot_path) or ([live.robot] if live.robot else [])
    with (run_dir / "robot.jsonl").open("w", encoding="utf-8") as fh:
        lines = RobotLines()  # as a run writes it: whole states now and then, the changes between
        fh.writelines(lines.line(vars(r)) + "\n" for r in robots)
    with (run_dir / "qa.jsonl").open("w", encoding="utf-8") as fh:
        for row in qa:
            fh.write(json.dumps(row) + "\n")
    return run_dir


__all__ = ["Recording", "load_recording", "load_run", "write_run", "RUN_FILES", "ChatLine"]
