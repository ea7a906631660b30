"""Finding the entities a person names in free text.

Text is normalised (:func:`words`), then every span of up to four words is looked up among the
names of one kind of entity (labels, aliases, key stems, also written without spaces and in the
singular). Exact spans win, longest first; when none is found the remaining content words are
matched fuzzily (difflib ratio), which catches typos ("ktchen") at the price of certainty.

Deterministic, no models: a few dictionary look-ups per answer.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass

from bt_robot.ontology import Kind, Ontology, normalise

MAX_SPAN = 4
FUZZY_CUTOFF = 0.8  # below this a fuzzy match is not offered at all
FUZZY_SURE = 0.95  # at or above (with a clear margin) a fuzzy match counts as sure
FUZZY_MARGIN = 0.1

# Words that carry no name: articles, pronouns, fillers, hedges, verbs of placement.
FILLER = frozenset(
    """a an the it its it's is are was be been being am i im me my mine you your we our they them
    this that these those there here in on at into onto inside under of to for with from by
    and or but so then well um uh er erm hmm oh ah hey okay ok please just really actually
    think thought guess believe suppose reckon maybe perhaps probably possibly likely might could
    would should must can may usually normally typically generally mostly always often sometimes
    go goes went gone put kept keep keeps stored store stays stay lives live belongs belong found
    find sits sit lying lies left leave placed place one ones thing things stuff some any
    not no nope nah yes yeah yep yup sure definitely certainly said say meant mean mentioned
    made used use done do does did make something somewhere anywhere own usual
    nowhere nothing none neither everywhere
    thanks thank cheers great good cool nice fine alright perfect hello hi bye sorry wait oops hmmm huh
    guy man dear robot buddy mate
    upstairs downstairs room rooms place places location object thing area kind""".split()
)

_CONTRACTIONS = (
    (re.compile(r"\b(can)'?t\b"), r"\1 not"),
    (re.compile(r"\bwon'?t\b"), "will not"),
    (re.compile(r"\b(\w+)n't\b"), r"\1 not"),
    (re.compile(r"\b(it|that|what|where|there|he|she|who|here)'s\b"), r"\1 is"),
    (re.compile(r"\bi'm\b"), "i am"),
    (re.compile(r"\b(\w+)'re\b"), r"\1 are"),
    (re.compile(r"\b(\w+)'d\b"), r"\1 would"),
    (re.compile(r"\b(\w+)'ll\b"), r"\1 will"),
    (re.compile(r"\b(\w+)'ve\b"), r"\1 have"),
)
_APOSTROPHE_LESS = {"dont": "do not", "doesnt": "does not", "isnt": "is not", "didnt": "did not",
                    "cant": "can not", "wont": "will not", "arent": "are not", "wasnt": "was not",
                    "havent": "have not", "hasnt": "has not", "wouldnt": "would not", "cannot": "can not",
                    "whats": "what is", "wheres": "where is", "thats": "that is", "im": "i am",
                    "shouldnt": "should not", "couldnt": "could not", "idk": "i do not know"}


def words(text: str) -> list[str]:
    """Lower-case words with contractions expanded: "It's not" -> ['it', 'is', 'not']."""
    t = text.lower().replace("\u2019", "'").replace("\u2018", "'")
    for pattern, repl in _CONTRACTIONS:
        t = pattern.sub(repl, t)
    out: list[str] = []
    for w in normalise(t).split():
        out.extend(_APOSTROPHE_LESS.get(w, w).split())
    return out


def singular(word: str) -> str:
    """A plain English singular, good enough for names: 'knives' -> 'knife', 'boxes' -> 'box'."""
    irregular = {"knives": "knife", "shelves": "shelf", "leaves": "leaf", "loaves": "loaf",
                 "people": "person", "dishes": "dish", "glasses": "glass", "mice": "mouse"}
    if word in irregular:
        return irregular[word]
    if len(word) > 4 and word.endswith("ies"):
        return word[:-3] + "y"
    if len(word) > 4 and re.search(r"(ch|sh|x|ss|z)es$", word):
        return word[:-2]
    if len(word) > 3 and word.endswith("s") and not re.search(r"(ss|us|is)$", word):
        return word[:-1]
    return word


@dataclass(frozen=True)
class Mention:
    """An entity named in the text: words [start, end), how well it matched."""

    key: str
    start: int
    end: int
    score: float  # 1.0 exact, else the fuzzy ratio
    negated: bool = False  # preceded by "not" ("not the kitchen")
    keys: tuple[str, ...] = ()  # every key the span names (several kinds share names: countertop.o/.l)
    plural: bool = False  # matched through its singular ("mugs")

    @property
    def exact(self) -> bool:
        """Whether the span matched a name exactly."""
        return self.score >= 1.0


# Everyday names people use that the household graph lacks (only used when the key exists).
EXTRA_ALIASES: dict[str, tuple[str, ...]] = {
    "cabinet.l": ("cupboard", "kitchen cupboard", "cabinets"),
    "stoveburner.l": ("stove", "hob", "cooker", "burner"),
    "sidetable.l": ("nightstand", "bedside table", "night table", "end table"),
    "shelf.l": ("bookshelf", "bookcase", "shelves", "shelving"),
    "garbagecan.l": ("trash", "rubbish bin", "wastebasket", "waste basket", "bin"),
    "bathtub.l": ("tub", "bath"),
    "toilet.l": ("loo", "wc"),
    "bathroom.r": ("restroom", "loo"),
    "living_room.r": ("livingroom", "family room", "den"),
    "bedroom.r": ("bed room", "my room", "master bedroom", "guest room", "spare room"),
    "slice.a": ("cut", "chop", "cut up", "slice up"),
    "discard.a": ("throw away", "throw out", "throw it away", "bin it"),
    "switchon.a": ("power on",),
    "dishsponge.o": ("sponge",),
    "closed.s": ("shut",),
    "opened.s": ("opened up",),
    "sliced.s": ("in pieces", "in slices", "cut up"),
    "broken.s": ("smashed", "shattered", "cracked"),
    "dirty.s": ("filthy", "grubby"),
    "clean.s": ("washed", "spotless"),
    "ceramic.m": ("porcelain", "china", "pottery", "earthenware"),
    "metal.m": ("steel", "stainless steel", "iron", "aluminium", "aluminum", "metallic"),
    "wood.m": ("wooden", "timber"),
    "fabric.m": ("cotton", "textile", "cloth", "wool", "linen"),
    "plastic.m": ("plastics",),
    "wash.a": ("clean", "wash up"),
    "switchoff.a": ("power off", "shut down"),
    "tvstand.l": ("tv cabinet", "television stand", "tv unit"),
    "countertop.l": ("kitchen counter", "bench"),
    "dresser.l": ("chest of drawers",),
    "fridge.l": ("icebox",),
    "laundryhamper.l": ("hamper", "laundry basket"),
}


class NameIndex:
    """Normalised name -> entity keys for one kind, with space-less and singular variants."""

    def __init__(self, ontology: Ontology, kind: Kind | None) -> None:
        self.kind = kind
        self.exact: dict[str, list[str]] = {}
        names = ontology.names(kind)
        for key, aliases in EXTRA_ALIASES.items():
            if key in ontology.entities and (kind is None or ontology.entities[key].kind == kind):
                for alias in aliases:
                    bucket = names.setdefault(normalise(alias), [])
                    if key not in bucket:
                        bucket.append(key)
        for name, keys in names.items():
            for variant in {name, name.replace(" ", ""), " ".join(singular(w) for w in name.split())}:
                bucket = self.exact.setdefault(variant, [])
                bucket.extend(k for k in keys if k not in bucket)
        self.name_words = frozenset(w for n in self.exact for w in n.split())
        self._fuzzy_names = [n for n in self.exact if len(n) >= 3]
        # character-bigram postings: a typo shares most bigrams with the name it spoils
        self._grams = [_bigrams(n) for n in self._fuzzy_names]
        self._postings: dict[str, list[int]] = {}
        for i, grams in enumerate(self._grams):
            for g in grams:
                self._postings.setdefault(g, []).append(i)
        self._fuzzy_cache: dict[str, list[tuple[str, float]]] = {}

    def lookup(self, span: list[str]) -> list[str]:
        """The keys a span of words names exactly (also joined, singular, or an -ing form's base); [] if none."""
        for variant in (" ".join(span), "".join(span), " ".join(singular(w) for w in span),
                        " ".join(w[:-2] if len(w) > 4 and w.endswith("oes") else w for w in span)):
            if variant in self.exact:
                return self.exact[variant]
        if len(span) == 1 and len(span[0]) > 5 and span[0].endswith("ing"):
            for base in _base_forms(span[0]):  # "slicing" -> slice, "cutting" -> cut
                if base in self.exact:
                    return self.exact[base]
        return []

    def fuzzy(self, phrase: str) -> list[tuple[str, float]]:
        """(name, difflib ratio) best first (at most 3), ratio >= FUZZY_CUTOFF.

        Only names sharing enough character bigrams with ``phrase`` are compared in full, so
        this costs microseconds, not a scan of every name.
        """
        hit = self._fuzzy_cache.get(phrase)
        if hit is not None:
            return hit
        grams = _bigrams(phrase)
        shared: dict[int, int] = {}
        for g in grams:
            for i in self._postings.get(g, ()):
                shared[i] = shared.get(i, 0) + 1
        out = []
        for i, n in shared.items():
            if 2 * n / (len(grams) + len(self._grams[i])) < 0.3:
                continue
            name = self._fuzzy_names[i]
            ratio = difflib.SequenceMatcher(None, phrase, name).ratio()
            if ratio >= FUZZY_CUTOFF:
                out.append((name, ratio))
        out.sort(key=lambda x: (-x[1], x[0]))
        if len(self._fuzzy_cache) > 4096:
            self._fuzzy_cache.clear()
        self._fuzzy_cache[phrase] = out[:3]
        return out[:3]


def _base_forms(word: str) -> list[str]:
    stem = word[:-3]
    forms = [stem, stem + "e"]
    if len(stem) > 2 and stem[-1] == stem[-2]:
        forms.append(stem[:-1])
    return forms


def _bigrams(text: str) -> set[str]:
    t = f" {text} "
    return {t[i:i + 2] for i in range(len(t) - 1)}


_CACHE: dict[tuple[int, int, str | None], tuple[Ontology, NameIndex]] = {}


def name_index(ontology: Ontology, kind: Kind | None) -> NameIndex:
    """The (cached) index of an ontology's names of one kind; rebuilt when the ontology grows.

    The cache holds the ontology itself, so an id is never reused for another one while cached.
    """
    key = (id(ontology), len(ontology.entities), kind.suffix if kind else None)
    hit = _CACHE.get(key)
    if hit is not None and hit[0] is ontology:
        return hit[1]
    if len(_CACHE) > 256:
        _CACHE.clear()
    for attempt in range(5):
        try:
            idx = NameIndex(ontology, kind)
            break
        except RuntimeError:  # another thread grew the ontology while we read it; read again
            if attempt == 4:
                raise
    _CACHE[key] = (ontology, idx)  # under the size read before building: a growth since forces a rebuild
    return idx


NEGATORS = frozenset({"not", "never", "nor"})


def find_mentions(tokens: list[str], index: NameIndex, exclude: frozenset[str] = frozenset()) -> list[Mention]:
    """Exact mentions, longest spans first, without overlaps, in text order."""
    taken = [False] * len(tokens)
    found: list[Mention] = []
    for n in range(min(MAX_SPAN, len(tokens)), 0, -1):
        for i in range(len(tokens) - n + 1):
            if any(taken[i:i + n]):
                continue
            span = tokens[i:i + n]
            if n == 1 and span[0] in FILLER and span[0] not in index.name_words:
                continue
            keys = [k for k in index.lookup(span) if k not in exclude]
            if not keys:
                continue
            for j in range(i, i + n):
                taken[j] = True
            text = " ".join(span)
            plural = text not in index.exact and "".join(span) not in index.exact
            found.append(Mention(keys[0], i, i + n, 1.0, _negated(tokens, i), tuple(keys), plural))
    found.sort(key=lambda m: m.start)
    return found


def _negated(tokens: list[str], start: int) -> bool:
    """True when a negator precedes the span with only filler words between (<= 4 words back).

    A new clause ("it is ...") in between ends the negation: "it's not, it's bathroom".
    """
    j = start - 1
    while j >= 0 and start - j <= 4:
        if tokens[j] in NEGATORS:
            return True
        if tokens[j] not in FILLER:
            return False
        if tokens[j] in ("is", "are") and j > 0 and tokens[j - 1] in ("it", "that", "they", "this"):
            return False
        j -= 1
    return False


def content_words(tokens: list[str], index: NameIndex | None = None, extra_filler: frozenset[str] = frozenset()) -> list[str]:
    """The words left once fillers are dropped (a word that names something of the kind stays)."""
    keep = index.name_words if index is not None else frozenset()
    return [w for w in tokens if (w not in FILLER and w not in extra_filler) or w in keep]


def fuzzy_mention(tokens: list[str], index: NameIndex, exclude: frozenset[str] = frozenset(),
                  extra_filler: frozenset[str] = frozenset()) -> tuple[Mention | None, list[str]]:
    """The best fuzzy match of a run of content words, and the runners-up's keys."""
    content = content_words(tokens, None, extra_filler)
    if not content:
        return None, []
    best: tuple[float, str, int, int] | None = None
    scored: dict[str, float] = {}
    for n in range(min(3, len(content)), 0, -1):
        for i in range(len(content) - n + 1):
            phrase = " ".join(content[i:i + n])
            for variant in {phrase, phrase.replace(" ", "")}:
                for name, ratio in index.fuzzy(variant):
                    for key in index.exact[name]:
                        if key in exclude:
                            continue
                        if ratio > scored.get(key, 0.0):
                            scored[key] = ratio
                        if best is None or ratio > best[0]:
                            best = (ratio, key, i, i + n)
    if best is None:
        return None, []
    ratio, key, i, j = best
    others = sorted((k for k in scored if k != key), key=lambda k: -scored[k])
    runner_up = scored[others[0]] if others else 0.0
    mention = Mention(key, i, j, ratio)
    return mention, [k for k in others if scored[k] >= ratio - FUZZY_MARGIN] if runner_up else []


def fuzzy_is_sure(mention: Mention, rivals: list[str]) -> bool:
    """Whether a fuzzy mention is close enough, with no close rival, to be taken without asking."""
    return mention.score >= FUZZY_SURE and not rivals
