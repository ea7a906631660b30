"""What a person typed, as the robot keeps and reads it: :func:`as_kept` and :func:`looks_like_code`.

A terminal passes on whatever a keyboard or a pipe gives (ANSI colour escapes, a NUL, a
right-to-left override), and a page whatever its JSON held (a lone surrogate). The robot keeps the
text with those taken out, so every store and log takes it, and reads it as words from there.
"""

from __future__ import annotations

import re
import unicodedata

MAX_CHARS = 2000
"""An answer is kept this far (a pasted page is cut)."""

# ANSI escape sequences: CSI (colours, cursor moves), OSC (window titles) and two-character ones
_ANSI = re.compile(r"\x1b(?:\[[0-?]*[ -/]*[@-~]|\][^\x07\x1b]*(?:\x07|\x1b\\)?|[@-_])")
# characters that mark code or markup rather than words: SPARQL's braces and variables' "?x" are
# caught by the braces and "=", a tag by the angle brackets
_CODE = re.compile(r"[{}<>\\=]|(?:^|\s)\?[A-Za-z_]")


def as_kept(text: str) -> str:
    """``text`` as the robot keeps it: ANSI escapes, control and format characters (a NUL, a
    bidirectional override, a zero-width space) and unpaired surrogates taken out, tabs and line
    breaks made spaces, at most :data:`MAX_CHARS` characters. Printable text is kept as it is."""
    text = _ANSI.sub("", text[: MAX_CHARS * 4])
    out = []
    for ch in text:
        if ch in "\t\n\r":
            out.append(" ")
            continue
        if unicodedata.category(ch) in ("Cc", "Cf", "Cs", "Co", "Cn"):
            continue
        out.append(ch)
    return "".join(out)[:MAX_CHARS]


def looks_like_code(text: str) -> bool:
    """Whether ``text`` reads as code or markup (a query, a tag), not as an answer in words."""
    return _CODE.search(text) is not None
