"""English for names: plurals and lists ("knives", "a, b or c", "a, b and c").

The singular of a plural word (for reading names) is :func:`bt_robot.language.matching.singular`.
"""

from __future__ import annotations

import re

__all__ = ["join_and", "join_or", "plural"]

_IRREGULAR = {"knife": "knives", "shelf": "shelves", "tomato": "tomatoes", "potato": "potatoes", "leaf": "leaves",
              "loaf": "loaves", "glass": "glasses", "dish": "dishes", "box": "boxes"}


def plural(label: str) -> str:
    """The plural of a label: 'knife' -> 'knives', 'dish sponge' -> 'dish sponges', 'TV' -> 'TVs'."""
    last = label.rsplit(" ", 1)[-1]
    if last in _IRREGULAR:
        return label[: len(label) - len(last)] + _IRREGULAR[last]
    if label.isupper():
        return label + "s"
    if label.endswith("s"):
        return label
    if re.search(r"(ch|sh|x|z)$", label):
        return label + "es"
    if re.search(r"[^aeiou]y$", label):
        return label[:-1] + "ies"
    return label + "s"


def join_or(items: list[str]) -> str:
    """'a, b or c'."""
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + " or " + items[-1]


def join_and(items: list[str]) -> str:
    """'a, b and c'."""
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + " and " + items[-1]
