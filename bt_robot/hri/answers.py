"""Understanding a person's answer to a :class:`~bt_robot.hri.questions.Question`.

:func:`parse_answer` turns free text into a :class:`ParsedAnswer`:

* ``yes`` — the guess (yes_no) or the candidate (check_back) is right; ``entity`` is that tail.
* ``no`` — it is not; ``entity`` is set when the answer carries the right one
  ("no, it's in the bathroom"), with ``new`` when that is a name the ontology lacks.
* ``unknown`` — the person does not know ("no idea", "dunno"), or, to an open question, knows
  nothing more ("nothing else", "that's all"): store nothing.
* ``entity`` — (open questions) a known entity of the relation's range kind; ``sure`` is False
  when it was matched loosely (a typo, two candidates), and the caller should check back. An
  answer that lists several ("to drink and to pour", "in the kitchen or on the dining table":
  exact names joined by "and", "or", a comma ...) names the first as ``entity`` and the others as
  ``more``, all sure.
* ``new_entity`` — (open questions) a thing of the right kind the ontology lacks; ``entity`` is
  the key it would get (``garage.r``), NOT yet added (``Ontology.add_entity`` does that), and
  ``sure`` is False: the robot checks a word it does not know back before it makes it an entity.
* ``unparsed`` — nothing usable; ``note`` says why, in words the robot can say.

For yes_no and check_back questions a bare name decides by itself: the guessed tail means yes,
another name means no with that correction. Deterministic and fast (dictionary look-ups).
"""

from __future__ import annotations

import unicodedata
from dataclasses import dataclass, field

from bt_robot.hri.questions import Question
from bt_robot.language.matching import (
    Mention,
    content_words,
    find_mentions,
    fuzzy_is_sure,
    fuzzy_mention,
    name_index,
    words,
)
from bt_robot.language.typed import as_kept, looks_like_code
from bt_robot.ontology import Ontology, entity_key, indefinite
from bt_robot.vocabulary import QuestionKind, Word


class AnswerKind(Word):
    """What kind of thing an answer says (see the module's docstring)."""

    YES = "yes"
    NO = "no"
    UNKNOWN = "unknown"
    ENTITY = "entity"
    NEW_ENTITY = "new_entity"
    UNPARSED = "unparsed"


ANSWER_KINDS = tuple(AnswerKind)
NAMED = frozenset({AnswerKind.NO, AnswerKind.ENTITY, AnswerKind.NEW_ENTITY})
"""Answer kinds that may name a tail ("no, the bedroom", "the bedroom")."""
MAX_WORDS = 40  # an answer is short; a pasted essay is read only this far
MAX_NAME_LETTERS = 24  # a word longer than this is not taken for a new name


@dataclass(frozen=True)
class ParsedAnswer:
    """What an answer says: its kind, the entity it names, and how sure the reading is."""

    kind: AnswerKind
    entity: str | None = None  # entity key (for yes: the confirmed tail)
    sure: bool = True  # False: matched loosely, check back before storing
    new: bool = False  # entity is not in the ontology yet (kind new_entity, or a no's correction)
    hedged: bool = False  # "I think", "maybe": the person was not certain
    candidates: tuple[str, ...] = field(default=())  # other keys the text may have meant
    more: tuple[str, ...] = field(default=())  # (open) further tails an answer listing several named
    note: str = ""  # why, for unparsed and loose matches
    text: str = ""  # the answer as given


# ---- phrase tables -------------------------------------------------------------------------------
def _phrases(block: str) -> tuple[tuple[str, ...], ...]:
    out = [tuple(p.split()) for p in block.strip().split("\n") if p.strip()]
    return tuple(sorted(out, key=len, reverse=True))


UNKNOWN = _phrases("""
i do not know
do not know
i dont know
dont know
not know
no idea
no clue
not a clue
have not a clue
have not got a clue
dunno
do not remember
can not remember
not remember
can not say
could not say
can not tell
could not tell
no notion
not sure
unsure
not certain
beats me
who knows
search me
pass
skip
forgot
i forget
no i do not know
ask someone else
ask someone
ask my
ask her
ask him
ask them
maybe maybe not
who can say
have no idea
not a clue
i have no idea
no one knows
nobody knows
god knows
heaven knows
haven t a clue
hard to say
""")

NOTHING_ELSE = _phrases("""
nothing else
nothing more
nothing besides
no nothing else
that is all
that is it
only that
just that
none other
no other
""")
"""An open answer that starts with one of these knows nothing more than the question said."""

# An answer made only of these is a shrug: "maybe", "could be", "I guess".
HEDGE_ONLY = frozenset("maybe perhaps possibly could be might i guess suppose so er um uh hmm well dunno".split())

NO = _phrases("""
no
nope
nah
naw
nay
noo
nein
non
nowhere
nothing
none
neither
nooo
nop
n
not really
not at all
no way
wrong
incorrect
negative
false
never
of course not
definitely not
absolutely not
certainly not
not quite
not there
it is not
it does not
that is not
i do not think so
do not think so
that is wrong
thats wrong
you are wrong
it can not
it is not used
not exactly
it isn
""")

YES = _phrases("""
yes
yeah
yep
yup
yea
ya
yah
yess
yeap
k
kk
si
oui
ja
yas
aye
y
sure
sure is
sure does
sure can
certainly
definitely
absolutely
correct
correctamundo
right
exactly
indeed
affirmative
ok
okay
true
of course
uh huh
mhm
mm hmm
that is right
that is correct
that is it
that is true
it is
it does
it can
you are right
i think so
i believe so
i guess so
probably
you bet
totally
bingo
spot on
precisely
right on
that is the one
thats right
thats it
good guess
well done
""")

HEDGES = frozenset("think guess believe suppose reckon maybe perhaps probably possibly likely might".split())
LEADING_FILLER = frozenset("um uh er erm hmm well oh ah so hey mm like ok okay".split())
POLARITY_WORDS = frozenset(w for p in NO + YES for w in p) | frozenset({"meant", "mean", "actually", "instead", "rather"})


def _starts_with(tokens: list[str], table: tuple[tuple[str, ...], ...]) -> tuple[str, ...] | None:
    for p in table:
        if tuple(tokens[:len(p)]) == p:
            return p
    return None


def _contains(tokens: list[str], table: tuple[tuple[str, ...], ...]) -> tuple[int, tuple[str, ...]] | None:
    for p in table:
        n = len(p)
        for i in range(len(tokens) - n + 1):
            if tuple(tokens[i:i + n]) == p:
                return i, p
    return None


WEAK_YES = frozenset({("it", "is"), ("it", "does"), ("it", "can"), ("ok",), ("okay",), ("right",), ("sure",),
                      ("probably",), ("true",), ("that", "is", "it")})


def _weak_yes(tokens: list[str]) -> bool:
    """The answer opens with a yes that a following name may overrule ("it's in the bedroom")."""
    t = list(tokens)
    while t and t[0] in LEADING_FILLER and len(t) > 1:
        t = t[1:]
    yes = _starts_with(t, YES)
    return yes is not None and yes in WEAK_YES


SELF_CORRECTION = frozenset({"mean", "meant", "actually", "sorry", "wait", "rather", "correction"})


def _polarity(tokens: list[str]) -> AnswerKind | None:
    """'yes', 'no' or None, from the first words (after fillers) or a clear word anywhere;
    after "I mean" / "actually" the later words win ("yes.. I mean no")."""
    marks = [i for i, w in enumerate(tokens) if w in SELF_CORRECTION]
    if marks and marks[-1] + 1 < len(tokens):
        later = _polarity_of(tokens[marks[-1] + 1:])
        if later is not None:
            return later
    return _polarity_of(tokens)


def _polarity_of(tokens: list[str]) -> AnswerKind | None:
    t = list(tokens)
    while t and t[0] in LEADING_FILLER and len(t) > 1 and not _starts_with(t, YES + NO):
        t = t[1:]
    no = _starts_with(t, NO)
    yes = _starts_with(t, YES)
    if no and (not yes or len(no) >= len(yes)):
        return AnswerKind.NO
    if yes:
        # "yes it is not" / "sure, not there" are rare; a following negator flips "it is"/"it does".
        rest = t[len(yes):]
        if rest[:1] == ["not"] or (yes[0] in ("it", "that") and rest[:1] == ["not"]):
            return AnswerKind.NO  # "probably not", "it is not"
        return AnswerKind.YES
    for w in t:
        if w in ("no", "nope", "nah", "not", "never", "wrong", "incorrect", "isn"):
            return AnswerKind.NO
    for w in t:
        if w in ("yes", "yeah", "yep", "yup", "correct", "right", "exactly", "indeed"):
            return AnswerKind.YES
    return None


# ---- the parser ----------------------------------------------------------------------------------
def parse_answer(text: str, question: Question, ontology: Ontology) -> ParsedAnswer:
    """What the person meant by ``text`` in answer to ``question`` (see the module doc)."""
    rel = ontology.relation(question.relation)
    kind = rel.range
    raw = text  # the answer as given (ParsedAnswer.text); read as kept, without escapes (as_kept)
    text = unicodedata.normalize("NFKC", as_kept(text))
    tokens = words(text[:MAX_WORDS * 12])[:MAX_WORDS]
    if not tokens:
        return ParsedAnswer(AnswerKind.UNPARSED, note="I did not hear an answer.", text=raw)
    if looks_like_code(text):  # a query, a tag: not an answer in words
        return ParsedAnswer(AnswerKind.UNPARSED, note="that looks like code, not an answer in words", text=raw)
    if _is_own_question(text, tokens):  # "where is the bathroom?": not an answer to the robot's question
        return ParsedAnswer(AnswerKind.UNPARSED, note="that sounds like a question of yours", text=raw)
    if all(w in HEDGE_ONLY for w in tokens) and not _starts_with(tokens, YES + NO):
        return ParsedAnswer(AnswerKind.UNKNOWN, hedged=True, note="you were not sure", text=raw)  # "maybe", "could be"
    if question.kind is QuestionKind.OPEN and _starts_with(tokens, NOTHING_ELSE) and len(tokens) <= 6:
        return ParsedAnswer(AnswerKind.UNKNOWN, note="you know nothing else", text=raw)  # "that's all"
    index = name_index(ontology, kind)
    exclude = frozenset({question.head}) if rel.domain == rel.range else frozenset()
    # "no idea" and "dunno" are tested first: they start like a no.
    unknown_at = _contains(tokens, UNKNOWN)
    hedged = bool(HEDGES & set(tokens)) or unknown_at is not None
    mentions = [m for m in find_mentions(tokens, index, exclude)]
    if unknown_at is not None:
        # "not sure" must not name the state "not ..." nor hide behind "no"; names after it count.
        i, p = unknown_at
        mentions = [m for m in mentions if m.end <= i or m.start >= i + len(p)]
    positive = [m for m in mentions if not m.negated]
    polarity = None if unknown_at is not None and not _starts_with(tokens, NO + YES) else _polarity(tokens)
    if unknown_at is not None and polarity is AnswerKind.NO and _starts_with(tokens, UNKNOWN):
        polarity = None  # "no idea" is not a no

    if question.kind is QuestionKind.OPEN:
        return _open(raw, tokens, question, ontology, index, positive, mentions, polarity, unknown_at, hedged, exclude)
    return _closed(raw, tokens, question, ontology, index, positive, mentions, polarity, unknown_at, hedged, exclude)


def _pick(positive: list[Mention], avoid: str | None) -> tuple[str | None, tuple[str, ...]]:
    keys: list[str] = []
    for m in positive:
        if m.key != avoid and m.key not in keys:
            keys.append(m.key)
    if not keys:
        return None, ()
    return keys[0], tuple(keys[1:])


def _closed(raw, tokens, q, ontology, index, positive, mentions, polarity, unknown_at, hedged, exclude) -> ParsedAnswer:
    """yes_no and check_back: a polarity, maybe with a correction."""
    guess = q.tail
    named_guess = any(m.key == guess for m in positive)
    correction, others = _pick(positive, guess)
    if polarity is None and unknown_at is not None and correction is None:
        return ParsedAnswer(AnswerKind.UNKNOWN, hedged=True, text=raw)
    if polarity is AnswerKind.YES and not named_guess and _weak_yes(tokens):
        head_words = frozenset(ontology.label(q.head).split())
        if correction is not None or content_words(tokens, index, head_words | POLARITY_WORDS):
            polarity = None  # "it's in the bedroom", "it's on the table": what follows decides
    if polarity is AnswerKind.YES:
        if correction is not None and not named_guess:
            # "yes, the bathroom" to "is it in the kitchen?": the name contradicts the yes; check back.
            return ParsedAnswer(AnswerKind.NO, correction, sure=False, hedged=hedged, candidates=others,
                                note=f"you said yes but named the {ontology.label(correction)}", text=raw)
        return ParsedAnswer(AnswerKind.YES, guess, hedged=hedged, text=raw)
    if polarity is AnswerKind.NO:
        if correction is not None:
            return ParsedAnswer(AnswerKind.NO, correction, sure=not others, hedged=hedged, candidates=others, text=raw)
        loose = _loose(tokens, q, ontology, index, exclude | ({guess} if guess else set()))
        if loose is not None:
            return ParsedAnswer(AnswerKind.NO, loose.entity, sure=loose.sure and not loose.new, new=loose.new, hedged=hedged,
                                candidates=loose.candidates, note=loose.note, text=raw)
        return ParsedAnswer(AnswerKind.NO, hedged=hedged, text=raw)
    # No yes or no: a bare name decides.
    if named_guess and correction is None:
        return ParsedAnswer(AnswerKind.YES, guess, hedged=hedged, text=raw)
    if correction is not None:
        return ParsedAnswer(AnswerKind.NO, correction, sure=not others, hedged=hedged, candidates=others, text=raw)
    if unknown_at is not None:
        return ParsedAnswer(AnswerKind.UNKNOWN, hedged=True, text=raw)
    loose = _loose(tokens, q, ontology, index, exclude)
    if loose is not None and loose.entity == guess:
        return ParsedAnswer(AnswerKind.YES, guess, sure=loose.sure, hedged=hedged, note=loose.note, text=raw)
    if loose is not None:
        return ParsedAnswer(AnswerKind.NO, loose.entity, sure=False, new=loose.new, hedged=hedged,
                            candidates=loose.candidates, note=loose.note, text=raw)
    return _unparsed(raw, tokens, q, ontology, "yes or no")


LIST_WORDS = frozenset("and or also plus too as well then".split())
"""Words that may stand between the names of a list ("to drink and to pour"), besides the
relation's own small words ("to", "in", "on", "the", "a")."""


def _listed(tokens: list[str], positive: list[Mention], comma: bool = False) -> tuple[str, ...] | None:
    """The keys of an answer that lists several names, in order: each an exact mention, no two of
    one key, with only list words, articles and prepositions between them, and a list word (or
    comma, which the words drop: ``comma``, the text has one) between each two. None when it is no
    list."""
    exact = sorted((m for m in positive if m.score >= 1.0), key=lambda m: m.start)
    if len(exact) < 2 or len(exact) != len(positive) or len({m.key for m in exact}) != len(exact):
        return None
    small = LIST_WORDS | {"to", "in", "on", "the", "a", "an", "some", "it", "you", "can", "is", "be", "made", "of"}
    for a, b in zip(exact, exact[1:]):
        between = tokens[a.end:b.start]
        if a.end > b.start or not all(w in small for w in between) or (not comma and not LIST_WORDS & set(between)):
            return None
    return tuple(m.key for m in exact)


def _open(raw, tokens, q, ontology, index, positive, mentions, polarity, unknown_at, hedged, exclude) -> ParsedAnswer:
    """open: a name of the range kind, known or new; or a list of known ones."""
    listed = _listed(tokens, positive, "," in raw) if unknown_at is None else None
    if listed is not None:
        return ParsedAnswer(AnswerKind.ENTITY, listed[0], hedged=hedged, more=listed[1:], text=raw)
    key, others = _pick(positive, None)
    if key is not None:
        return ParsedAnswer(AnswerKind.ENTITY, key, sure=not others, hedged=hedged, candidates=others, text=raw)
    if unknown_at is not None:
        return ParsedAnswer(AnswerKind.UNKNOWN, hedged=True, text=raw)
    loose = _loose(tokens, q, ontology, index, exclude)
    if loose is not None:
        # a name the robot does not know is never sure: it is checked back before it becomes an entity
        return ParsedAnswer(AnswerKind.NEW_ENTITY if loose.new else AnswerKind.ENTITY, loose.entity,
                            sure=loose.sure and not loose.new, new=loose.new, hedged=hedged, candidates=loose.candidates, note=loose.note, text=raw)
    if polarity is AnswerKind.NO and len(content_words(tokens, index)) == 0:
        # "no" / "nowhere" to an open question: the person declines; store nothing.
        return ParsedAnswer(AnswerKind.UNKNOWN, note="you did not name one", text=raw)
    return _unparsed(raw, tokens, q, ontology, indefinite(ontology.relation(q.relation).range.label))


def _loose(tokens, q, ontology, index, exclude) -> ParsedAnswer | None:
    """A fuzzy match, or else a new name of the right kind; None when the text names neither."""
    extra = frozenset(w for w in ontology.label(q.head).split()) | POLARITY_WORDS
    extra = extra - index.name_words
    m, rivals = fuzzy_mention(tokens, index, frozenset(exclude), extra)
    if m is not None:
        sure = fuzzy_is_sure(m, rivals)
        note = "" if sure else f"I am not sure I understood \"{' '.join(content_words(tokens, None, extra))}\""
        return ParsedAnswer(AnswerKind.ENTITY, m.key, sure=sure, candidates=tuple(rivals), note=note)
    content = content_words(tokens, None, extra)
    if not content or len(content) > 3 or not all(w.isalpha() and len(w) <= MAX_NAME_LETTERS for w in content) \
            or len("".join(content)) < 3:
        return None
    if _names_other_kind(content, q, ontology):
        return None
    # "the toothbrush holder in the bathroom": drop the names of other kinds, keep the rest.
    others = find_mentions(content, name_index(ontology, None))
    covered = {i for m in others if ontology.kind_of(m.key) != ontology.relation(q.relation).range
               for i in range(m.start, m.end)}
    content = [w for i, w in enumerate(content) if i not in covered]
    if not content or _mentions_other_kind(content, q, ontology):
        return None
    kind = ontology.relation(q.relation).range
    key = entity_key(" ".join(content), kind)
    if key in exclude:
        return None
    return ParsedAnswer(AnswerKind.NEW_ENTITY, key, sure=True, new=True,
                        note=f"\"{' '.join(content)}\" is new to me")


def _names_other_kind(content: list[str], q, ontology) -> str | None:
    """The key of a known entity of another kind that ``content`` names exactly (e.g. keys -> keychain.o)."""
    idx = name_index(ontology, None)
    keys = idx.lookup(content)
    want = ontology.relation(q.relation).range
    keys = [k for k in keys if ontology.kind_of(k) != want]
    return keys[0] if keys else None


def _mentions_other_kind(content: list[str], q, ontology) -> str | None:
    """A known entity of another kind named (exactly or nearly) by some of ``content``."""
    want = ontology.relation(q.relation).range
    idx = name_index(ontology, None)
    for m in find_mentions(content, idx):
        if ontology.kind_of(m.key) != want:
            return m.key
    fm, _ = fuzzy_mention(content, idx)
    if fm is not None and fm.score >= 0.85 and ontology.kind_of(fm.key) != want:
        return fm.key
    return None


def _unparsed(raw, tokens, q, ontology, wanted: str) -> ParsedAnswer:
    rel = ontology.relation(q.relation)
    content = content_words(tokens, None, frozenset(w for w in ontology.label(q.head).split()))
    other = _names_other_kind(content, q, ontology) if 0 < len(content) <= 4 else None
    if other is None:
        all_idx = name_index(ontology, None)
        for m in find_mentions(tokens, all_idx):
            if ontology.kind_of(m.key) != rel.range and m.key != q.head:
                other = m.key
                break
    if other is None and 0 < len(content) <= 4:
        other = _mentions_other_kind(content, q, ontology)
    if other is not None:
        note = (f"the {ontology.label(other)} is {indefinite(ontology.kind_of(other).label)}, "
                f"but I need {indefinite(rel.range.label)}; please answer {wanted}")
    else:
        said = as_kept(raw).strip()
        said = said if len(said) <= 60 else said[:57] + "..."
        note = f"I did not understand \"{said}\"; please answer {wanted}, or say \"I don't know\""
    return ParsedAnswer(AnswerKind.UNPARSED, note=note, text=raw)




def parse_correction(text: str, head: str, relation: str, stored_tail: str, ontology: Ontology) -> ParsedAnswer | None:
    """After the robot said back what it stored ("OK: the mug is in the kitchen."), does ``text``
    correct it ("no, I meant the bathroom")? The correction as a ``no`` (``entity`` set when the
    right tail is named), or None when the text is not a correction of that fact."""
    from bt_robot.hri.questions import make_yes_no

    q = make_yes_no(head, relation, stored_tail, ontology, id="say-back")
    got = parse_answer(text, q, ontology)
    if got.kind is not AnswerKind.NO:
        return None
    if (got.entity is None or got.new) and not set(words(text)) & _NEGATIONS:
        return None
    return got


# words that make a text a "no" to something ("no, I meant the bathroom")
_NEGATIONS = frozenset({"no", "nope", "nah", "not", "wrong", "meant", "mean", "actually", "sorry", "incorrect"})
# a person's own question starts with one of these ...
_WH_OPENERS = frozenset({"where", "what", "which", "who", "whose", "when", "why", "how", "tell"})
# ... or with an auxiliary followed by its subject ("is the towel ...", "did you ...")
_AUX_OPENERS = frozenset({"is", "are", "can", "could", "do", "does", "did", "have", "has", "will", "would", "should"})
_SUBJECTS = frozenset({"the", "a", "an", "my", "your", "our", "it", "there", "this", "that", "these", "those", "you",
                       "i", "we", "they", "he", "she"})


def _is_own_question(raw: str, tokens: list[str]) -> bool:
    """Whether the person asked something of their own instead of answering: a text ending in "?"
    or opening like a question ("where ...", "is the towel ..."), with no word of negation (so
    "no, where did I say? the bathroom" stays an answer)."""
    if set(tokens) & _NEGATIONS:
        return False
    opens = tokens[0] in _WH_OPENERS or (tokens[0] in _AUX_OPENERS and len(tokens) > 2 and tokens[1] in _SUBJECTS)
    return opens or raw.strip().endswith("?")


__all__ = ["ANSWER_KINDS", "NAMED", "AnswerKind", "ParsedAnswer", "parse_answer", "parse_correction"]
