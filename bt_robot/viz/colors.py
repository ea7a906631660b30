"""Colours of the knowledge-graph panel: nodes by kind, edges by relation, facts by source.

An edge is drawn from its head to its tail with a colour gradient: the head end carries the
relation's colour, the tail end the fact's *source* (prior, human-confirmed, human-corrected,
predicted), or gold when the fact is new since the last learning session.
"""

from __future__ import annotations

import colorsys
import hashlib

RGB = tuple[int, int, int]

KIND_COLORS: dict[str, RGB] = {
    "o": (66, 133, 244),  # object: blue
    "l": (244, 160, 0),  # location: amber
    "r": (52, 168, 83),  # room: green
    "m": (156, 39, 176),  # material: purple
    "s": (0, 172, 193),  # state: teal
    "a": (234, 67, 53),  # action: red
}
KIND_NAMES = {"o": "object", "l": "location", "r": "room", "m": "material", "s": "state", "a": "action"}
UNKNOWN_KIND_COLOR: RGB = (140, 140, 140)

SOURCE_COLORS: dict[str, RGB] = {
    "prior": (150, 160, 175),  # grey-blue
    "human-confirmed": (30, 200, 90),  # green
    "human-corrected": (230, 60, 50),  # red
    "predicted": (220, 220, 220),  # near white: a guess
    "fleet": (70, 140, 240),  # blue: people in another home of the fleet (bt_robot.fleet.pool)
}
NEW_COLOR: RGB = (255, 196, 0)  # gold
# answers the robot does not hold true: drawn dashed, the tail end in these colours
STATUS_COLORS: dict[str, RGB] = {
    "doubted": (170, 80, 230),  # violet
    "retracted": (110, 110, 110),  # dark grey
}
SOURCE_BRIGHTNESS = {"prior": 0.55, "human-confirmed": 1.0, "human-corrected": 1.0, "predicted": 0.35, "fleet": 0.8}

# The 15 household relations get fixed, well separated hues; others get a hashed hue.
RELATION_ORDER = (
    "ObjInRoom", "ObjOnLoc", "ObjInLoc", "LocInRoom", "ObjCanBe", "ObjhasState", "ObjUsedTo",
    "HasMat", "MatCanBe", "MathasState", "MatUsedTo", "OperatesOn", "HasEffect",
    "InverseActionOf", "InverseStateOf",
)


def _hsv(h: float, s: float = 0.75, v: float = 0.95) -> RGB:
    r, g, b = colorsys.hsv_to_rgb(h % 1.0, s, v)
    return (int(r * 255), int(g * 255), int(b * 255))


def kind_suffix(key: str) -> str:
    """'mug.o' -> 'o'; '' when the key has no kind suffix."""
    head, dot, suffix = key.rpartition(".")
    return suffix if dot and head and suffix in KIND_COLORS else ""


def kind_color(key: str) -> RGB:
    """The colour of an entity's node, by its kind (its key's suffix)."""
    return KIND_COLORS.get(kind_suffix(key), UNKNOWN_KIND_COLOR)


def relation_color(relation: str) -> RGB:
    """The colour of a relation's edges."""
    if relation in RELATION_ORDER:
        i = RELATION_ORDER.index(relation)
        # golden-ratio steps over the hue circle keep neighbours in the list apart
        return _hsv(i * 0.618034, 0.7 if i % 2 else 0.85, 0.95)
    digest = hashlib.sha1(relation.encode()).digest()
    return _hsv(digest[0] / 255.0, 0.6, 0.9)


def scale(color: RGB, factor: float) -> RGB:
    """``color`` lightened (factor > 1) or darkened (< 1), clipped to 0..255."""
    return tuple(max(0, min(255, int(c * factor))) for c in color)  # type: ignore[return-value]


def edge_colors(relation: str, source: str, new: bool) -> tuple[RGB, RGB]:
    """(head-end colour, tail-end colour) of one fact's edge."""
    head = scale(relation_color(relation), SOURCE_BRIGHTNESS.get(source, 0.6))
    tail = NEW_COLOR if new else SOURCE_COLORS.get(source, SOURCE_COLORS["prior"])
    return head, tail


def dashed_colors(relation: str, status: str) -> tuple[RGB, RGB]:
    """(head-end colour, tail-end colour) of an answer the robot does not hold (doubted, retracted)."""
    return scale(relation_color(relation), 0.7), STATUS_COLORS.get(status, STATUS_COLORS["doubted"])


def hex_color(color: RGB) -> str:
    """``color`` as #rrggbb."""
    return "#%02x%02x%02x" % color


def legend_markdown() -> str:
    """The colour key shown next to the graph."""
    kinds = " ".join(
        f'<span style="color:{hex_color(c)}">●</span>&nbsp;{KIND_NAMES[k]}' for k, c in KIND_COLORS.items()
    )
    sources = " ".join(
        f'<span style="color:{hex_color(c)}">━</span>&nbsp;{s}' for s, c in SOURCE_COLORS.items()
    )
    return (
        f"<b>Nodes</b> {kinds}<br/><b>Edge tail</b> {sources} "
        f'<span style="color:{hex_color(NEW_COLOR)}">━</span>&nbsp;new since last session<br/>'
        "<b>Edge head</b>: the relation's colour (dim for prior and predicted facts)<br/>"
        f'<b>Dashed</b> <span style="color:{hex_color(STATUS_COLORS["doubted"])}">┅</span>&nbsp;doubted answer '
        f'<span style="color:{hex_color(STATUS_COLORS["retracted"])}">┅</span>&nbsp;retracted; '
        "a label on a fact people gave: the robot's belief and who said it"
    )
