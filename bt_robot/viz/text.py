"""The text of the page's panels (markdown), built from copies of the live state."""

from __future__ import annotations

import re
import time
from collections.abc import Callable

from bt_robot.live import ChatLine, GraphFact, PendingQuestion, RobotState, TreeNode, TreeSnapshot

STATUS_MARK = {"RUNNING": "▶", "SUCCESS": "✔", "FAILURE": "✘", "INVALID": "·"}


# What Markdown (CommonMark + GFM, as viser renders it) would read as markup in text: escaped with
# a backslash. "&<>\"'" become HTML entities, so no tag can form (viser renders raw HTML inside
# Markdown). GFM makes links of URLs, www. names and e-mail addresses in the text nodes after
# escapes are resolved, so an empty comment follows each ":", "." and "@": it splits the text node
# (nothing is shown for it), and a typed URL is shown, never made a link to follow.
_MD_PUNCT = set("\\`*_[]{}()#+-.!|~:@=$%^")
_HTML = {"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;"}


def md_escape(text: object, *, block: bool = False) -> str:
    """THE escape for every person- or KB-given string that goes into a Markdown element.

    Inline (default): each Markdown punctuation character gets a backslash, ``& < > " '``
    become entities, control characters are dropped and a line break becomes ``<br/>``.
    ``block=True``: the text verbatim in a fenced code block whose fence is longer than any
    run of backticks inside it (so the text cannot close it: nothing inside is read as Markdown
    or HTML)."""
    text = "" if text is None else str(text)
    if block:
        longest = max((len(m) for m in re.findall(r"`+", text)), default=0)
        fence = "`" * max(3, longest + 1)
        body = "".join(c for c in text if c in "\n\t" or (ord(c) >= 32 and ord(c) != 127))
        return f"{fence}text\n{body}\n{fence}"
    out = []
    for c in text:
        if c in _HTML:
            out.append(_HTML[c])
        elif c in ":.@":
            out.append("\\" + c + "<!-- -->")
        elif c in _MD_PUNCT:
            out.append("\\" + c)
        elif c == "\n":
            out.append("<br/>")
        elif ord(c) < 32 or ord(c) == 127 or c in "\u2028\u2029":
            out.append(" ")
        else:
            out.append(c)
    return "".join(out)


_esc = md_escape  # the name the panels use


def tree_order(nodes: tuple[TreeNode, ...] | list[TreeNode]) -> list[tuple[TreeNode, int]]:
    """(node, depth from the root) in depth-first pre-order, rebuilt from the parent links
    (whatever order and ``depth`` the snapshot carries); children keep their listed order."""
    ids = {n.id for n in nodes}
    children: dict[str | None, list[TreeNode]] = {}
    for n in nodes:
        children.setdefault(n.parent if n.parent in ids else None, []).append(n)
    out: list[tuple[TreeNode, int]] = []
    seen: set[str] = set()
    stack = [(n, 0) for n in reversed(children.get(None, []))]
    while stack:
        node, depth = stack.pop()
        if node.id in seen:  # a cycle in bad data: show each node once
            continue
        seen.add(node.id)
        out.append((node, depth))
        stack.extend((c, depth + 1) for c in reversed(children.get(node.id, [])))
    out.extend((n, 0) for n in nodes if n.id not in seen)
    return out


def tree_markdown(snap: TreeSnapshot | None) -> str:
    """The tree as an indented list: each node's status, the tip marked; the tick and its rate."""
    if snap is None:
        return "_No tree published yet._"
    lines = [
        f"**Tick** {snap.tick} · **{snap.tick_hz:.1f} Hz** · last tick {snap.tick_ms:.1f} ms<br/>",
        f"**Tip**: {_esc(snap.tip)}" if snap.tip else "**Tip**: none",
        "",
    ]
    for node, depth in tree_order(snap.nodes):
        mark = STATUS_MARK.get(node.status, "?")
        name = _esc(node.name)
        if snap.tip is not None and snap.tip in (node.id, node.name):
            name = f"**{name}** ◀ tip"
        elif node.status == "RUNNING":
            name = f"**{name}**"
        lines.append(f"{'&nbsp;' * 4 * depth}{mark} {name} <small>{_esc(node.kind)} · {_esc(node.status)}</small><br/>")
    return "\n".join(lines)


def blackboard_markdown(snap: TreeSnapshot | None, max_rows: int = 40) -> str:
    """The blackboard's values as a table (at most ``max_rows``)."""
    if snap is None or not snap.blackboard:
        return "_Blackboard empty._"
    rows = ["| key | value |", "|---|---|"]
    for k, v in list(sorted(snap.blackboard.items()))[:max_rows]:
        value = str(v)
        if len(value) > 80:
            value = value[:77] + "..."
        rows.append(f"| {_esc(k)} | {_esc(value)} |")
    if len(snap.blackboard) > max_rows:
        rows.append(f"| … | {len(snap.blackboard) - max_rows} more |")
    return "\n".join(rows)


def robot_markdown(robot: RobotState | None) -> str:
    """The robot's pose, battery, time and activity."""
    if robot is None:
        return "_No robot state published yet._"
    battery = f"{robot.battery * 100:.0f}%" + (" (charging)" if robot.charging else "")
    return (
        f"**{_esc(robot.activity)}** · session {_esc(robot.session)} · battery {battery}<br/>"
        f"pose x={robot.x:.2f} y={robot.y:.2f} yaw={robot.yaw:.2f} · {_esc(robot.sim_time)}"
        + (" · night" if robot.night else "")
    )


def question_markdown(q: PendingQuestion | None, sent: str | None = None) -> str:
    """The pending question (with ``sent``: what became of the last answer), or that none is."""
    if q is None:
        text = "_No question pending._"
    else:
        waited = max(0.0, time.time() - q.asked_at)
        text = f"**Robot asks** ({_esc(q.kind)}, {waited:.0f} s ago):\n\n> {_esc(q.text)}"
    if sent:
        text += f"\n\n_{_esc(sent)}_"
    return text


def chat_markdown(lines: list[ChatLine], max_lines: int = 30, show_time: bool = True) -> str:
    """The conversation, newest first (at most ``max_lines``)."""
    if not lines:
        return "_No conversation yet._"
    out = []
    for line in lines[-max_lines:]:
        stamp = time.strftime("%H:%M:%S", time.localtime(line.time)) if show_time else ""
        who = _esc(line.speaker)
        out.append(f"<small>{stamp}</small> **{who}**: {_esc(line.text)}<br/>")
    return "\n".join(reversed(out))  # newest first


def belief_cell(f: GraphFact) -> str:
    """'0.97', or '–' when the fact carries no belief (prior facts)."""
    return "–" if f.belief is None else f"{f.belief:.2f}"


def status_cell(f: GraphFact) -> str:
    """The fact's status, marked when the robot does not hold it."""
    return {"doubted": "**doubted**", "retracted": "~~retracted~~"}.get(f.status, _esc(f.status))


def facts_markdown(key: str, label: str, facts: list[GraphFact], max_rows: int = 40) -> str:
    """``key``'s facts as a table: head, relation, tail, source (and status), belief, who told it."""
    if not facts:
        return f"**{_esc(label)}** ({_esc(key)}): no facts."
    rows = [f"**{_esc(label)}** ({_esc(key)}): {len(facts)} facts", "",
            "| head | relation | tail | source | belief | told by |", "|---|---|---|---|---|---|"]
    for f in facts[:max_rows]:
        new = " ★new" if f.new else ""
        held = "" if f.status == "held" else f" ({status_cell(f)})"
        rows.append(f"| {_esc(f.head)} | {_esc(f.relation)} | {_esc(f.tail)} | {_esc(f.source)}{held}{new} | "
                    f"{belief_cell(f)} | {_esc(f.person or '–')} |")
    if len(facts) > max_rows:
        rows.append(f"| … | | {len(facts) - max_rows} more | | | |")
    return "\n".join(rows)


def people_facts_markdown(facts: list[GraphFact], max_rows: int = 30) -> str:
    """The facts people gave (and answers the robot doubts): doubted first, then the latest."""
    if not facts:
        return "_No facts from people yet._"
    order = {"doubted": 0, "retracted": 1}
    facts = sorted(facts, key=lambda f: (order.get(f.status, 2), -f.session, f.head, f.relation, f.tail))
    n = {s: sum(1 for f in facts if f.status == s) for s in ("held", "doubted", "retracted")}
    rows = [f"**Facts people gave**: {len(facts)} "
            f"({n['held']} held, {n['doubted']} doubted, {n['retracted']} retracted)",
            "", "| fact | belief | told by | status |", "|---|---|---|---|"]
    for f in facts[:max_rows]:
        new = " ★new" if f.new else ""
        rows.append(f"| {_esc(f.head)} {_esc(f.relation)} {_esc(f.tail)}{new} | {belief_cell(f)} | "
                    f"{_esc(f.person or '–')} | {status_cell(f)} |")
    if len(facts) > max_rows:
        rows.append(f"| {len(facts) - max_rows} more | | | |")
    return "\n".join(rows)


def predictions_markdown(
    key: str, handler: Callable[[str], list[tuple[str, str, float, bool]]] | None, top: int = 10
) -> str:
    """The embedding's best tails for ``key`` from ``handler`` (or why there are none)."""
    if handler is None:
        return "_Predictions: not available in this view._"
    try:
        preds = list(handler(key))[:top]
    except Exception as exc:  # the handler is the robot's code: show, don't crash the page
        return f"_Predictions failed: {_esc(str(exc))}_"
    if not preds:
        return "_No predictions for this entity._"
    rows = ["**Embedding's top predictions** (score: its share of belief over the relation's range)", "",
            "| relation | tail | score | known |", "|---|---|---|---|"]
    for rel, tail, score, known in preds:
        rows.append(f"| {_esc(rel)} | {_esc(tail)} | {score:.3f} | {'yes' if known else '**guess**'} |")
    return "\n".join(rows)


def counts_markdown(counts: dict[str, int]) -> str:
    """The graph's counts (entities, facts, ...) on one line."""
    parts = [f"{counts.get('entities', 0)} entities", f"{counts.get('facts', 0)} facts"]
    for source in ("prior", "human-confirmed", "human-corrected", "fleet", "predicted", "doubted", "retracted"):
        if counts.get(source):
            parts.append(f"{counts[source]} {source}")
    parts.append(f"{counts.get('new', 0)} new")
    return " · ".join(parts)
