"""English for names: plurals, gerunds and lists ("knives", "pouring", "a, b or c", "a, b and c").

The singular of a plural word (for reading names) is :func:`bt_robot.language.matching.singular`.
"""

from __future__ import annotations

import re

__all__ = ["gerund", "join_and", "join_or", "plural"]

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


def gerund(label: str, obj: str | None = None) -> str:
    """The -ing form of an action's label, its first word inflected: 'pour' -> 'pouring', 'slice'
    -> 'slicing', 'put' -> 'putting', 'scrub' -> 'scrubbing', 'open' -> 'opening', 'pick up' ->
    'picking up'. A short word of one vowel group ending consonant-vowel-consonant doubles its last
    consonant (not w, x or y); a silent final e goes (not in 'ee', 'oe', 'ye'). ``obj``: an object
    pronoun after the verb, before a particle: 'pick up', 'it' -> 'picking it up'."""
    first, _, rest = label.partition(" ")
    if obj:
        rest = f"{obj} {rest}".strip()
    w = first.lower()
    if w.endswith("ie"):
        w = w[:-2] + "y"
    elif w.endswith("e") and not w.endswith(("ee", "oe", "ye")) and len(w) > 2:
        w = w[:-1]
    elif re.fullmatch(r"[^aeiou]*[aeiou][^aeiouwxy]", w):
        w += w[-1]
    return w + "ing" + (" " + rest if rest else "")
