"""Finding the entities a person names in free text: moved to :mod:`bt_robot.language.matching`
(parsing and wording shared by hri and the reasoner); every name is still importable from here."""

from __future__ import annotations

from bt_robot.language import matching as _matching
from bt_robot.language.matching import (
    _CACHE,
    _CONTRACTIONS,
    EXTRA_ALIASES,
    FILLER,
    FUZZY_CUTOFF,
    FUZZY_MARGIN,
    FUZZY_SURE,
    MAX_SPAN,
    NEGATORS,
    Mention,
    NameIndex,
    content_words,
    find_mentions,
    fuzzy_is_sure,
    fuzzy_mention,
    name_index,
    singular,
    words,
)

_APOSTROPHE_LESS = _matching._APOSTROPHE_LESS
_base_forms, _bigrams, _negated = _matching._base_forms, _matching._bigrams, _matching._negated

__all__ = ["EXTRA_ALIASES", "FILLER", "FUZZY_CUTOFF", "FUZZY_MARGIN", "FUZZY_SURE", "MAX_SPAN", "NEGATORS", "Mention",
           "NameIndex", "content_words", "find_mentions", "fuzzy_is_sure", "fuzzy_mention", "name_index",
           "singular", "words", "_CACHE", "_CONTRACTIONS"]
