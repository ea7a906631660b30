"""Reading a question: which form it has ("where", "made_of", ...), its subject, how specific.

:func:`parse_question` is pure and fast: a few dictionary look-ups on the ontology's names
(:mod:`bt_robot.language.matching`). The reasoner (``bt_robot.reasoner``) routes and answers.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass

from bt_robot.language.matching import FILLER, Mention, find_mentions, fuzzy_mention, name_index, singular, words
from bt_robot.language.times import time_phrase
from bt_robot.ontology import Ontology, entity_key
from bt_robot.vocabulary import Word

__all__ = ["EXAMPLES", "FORMS", "Form", "GENERAL_MARKERS", "QUESTION_WORDS", "RELATION_OF", "SEE_VERBS", "SUBJECT_KINDS",
           "ParsedQuestion", "parse_question"]



class Form(Word):
    """What a question asks (the reasoner answers each by its route, ``bt_robot.reasoner.FORM_ROUTES``)."""

    WHERE = "where"  # where is the mug? / where are mugs usually?
    MADE_OF = "made_of"  # what is a mug made of?
    USED_FOR = "used_for"  # what can a knife be used for?
    CAN_DO = "can_do"  # what can be done with an apple?
    STATE = "state"  # what state can a laptop be in?
    USED_ON = "used_on"  # what can a sponge be used on?
    EFFECT = "effect"  # what happens if you cut something?
    OPPOSITE = "opposite"  # what undoes opening?
    WHAT_ON = "what_on"  # what is on the countertop?
    SEEN_IN = "seen_in"  # which mugs did you see in the kitchen today?
    SEEN = "seen"  # what did you see today?


FORMS = tuple(f.value for f in Form)

# The relation each form asks about, by the kind of its subject.
RELATION_OF = {
    ("where", "o"): "ObjInRoom", ("where", "l"): "LocInRoom",
    ("made_of", "o"): "HasMat",
    ("used_for", "o"): "ObjUsedTo", ("used_for", "m"): "MatUsedTo",
    ("can_do", "o"): "ObjCanBe", ("can_do", "m"): "MatCanBe",
    ("state", "o"): "ObjhasState", ("state", "m"): "MathasState",
    ("used_on", "o"): "OperatesOn",
    ("effect", "a"): "HasEffect",
    ("opposite", "s"): "InverseStateOf", ("opposite", "a"): "InverseActionOf",
}
SUBJECT_KINDS = {
    "where": "ol", "made_of": "o", "used_for": "om", "can_do": "om", "state": "om", "used_on": "o",
    "effect": "a", "opposite": "sa", "what_on": "lr", "seen_in": "rl",
}
GENERAL_MARKERS = frozenset("usually normally typically generally commonly tend tends often belong belongs "
                            "go goes kept keep stored store supposed should ought general mostly".split())
SEE_VERBS = frozenset("see seen saw spot spotted notice noticed observe observed".split())
QUESTION_WORDS = frozenset("where what which who how when why whats wheres did do does have has can could would "
                           "will tell know please show list any anything everything every all last recently "
                           "lately ever see seen saw spot spotted notice noticed find found look looking happens happen "
                           "happened effect opposite inverse undo undoes undoing material materials state states "
                           "condition conditions purpose useful good operate operates work works kind type sort "
                           "today yesterday morning afternoon evening night tonight hour hours minute minutes "
                           "day days week ago past since time".split())
EXAMPLES = ("where is the mug?", "where are mugs usually?", "what is a mug made of?",
            "what can a knife be used for?", "what can be done with an apple?", "what state can a laptop be in?",
            "what is on the countertop?", "what is in the fridge?", "which mugs did you see in the kitchen today?")


@dataclass(frozen=True)
class ParsedQuestion:
    """What a question asks: its form, relation, subject (entity key) and how specific it is."""

    form: Form
    relation: str | None  # household relation asked about (what_on/seen_in: of the answers)
    subject: str  # entity key: the head asked about, or the location/room for what_on/seen_in
    instance: str | None = None  # "mug_2" when the question names an instance
    specific: bool = True  # False: asks what is usual ("where are mugs usually?")
    filter_cls: str | None = None  # seen_in: only this object class ("which mugs ...")
    when: str | None = None  # seen_in: "today", "yesterday", "this morning", "last 3 hours" ...
    unknown_subject: bool = False  # the subject is a name the ontology lacks (subject is its would-be key)
    guessed_from: str | None = None  # the words a loosely matched subject was read from
    alternatives: tuple[str, ...] = ()  # other keys the subject's name has (fridge.o / fridge.l)
    asked_tail: str | None = None  # "is the mug in the kitchen?": the place asked about (kitchen.r)
    asked_relation: str | None = None  # ... and its relation (ObjInRoom, ObjOnLoc, ObjInLoc)


_INSTANCE = re.compile(r"\b([a-z][a-z]*(?:_[a-z]+)*_\d+)\b")


def _instances(text: str, ontology: Ontology) -> tuple[str, dict[str, str]]:
    """Replaces instance names (mug_2) by their class label; returns the text and label -> instance."""
    found: dict[str, str] = {}

    def repl(m: re.Match) -> str:
        inst = m.group(1)
        stem = inst.rsplit("_", 1)[0]
        for suffix in "olr":
            key = f"{stem}.{suffix}"
            if key in ontology.entities:
                label = ontology.label(key)
                found[label] = inst
                return f" the {label} "
        return m.group(0)

    return _INSTANCE.sub(repl, text.lower()), found


def _has(tokens: list[str], *phrases: str) -> bool:
    joined = " " + " ".join(tokens) + " "
    return any(f" {p} " in joined for p in phrases)


def _form(tokens: list[str]) -> Form | None:
    t = set(tokens)
    if t & {"opposite", "inverse", "undo", "undoes", "reverse"}:
        return Form.OPPOSITE
    if _has(tokens, "what happens", "what happened", "effect of", "effects of", "result of") or \
            (t & {"happens", "happen"} and t & {"if", "when", "after"}):
        return Form.EFFECT
    if _has(tokens, "made of", "made from", "made out of", "what material", "which material", "materials"):
        return Form.MADE_OF
    if _has(tokens, "used on", "use on", "operate on", "operates on", "work on", "works on", "be used with"):
        return Form.USED_ON
    if _has(tokens, "used for", "use for", "useful for", "good for", "purpose", "used to", "for what", "is for",
            "are for", "use it for", "use them for", "use a", "use an", "use the"):
        return Form.USED_FOR
    if _has(tokens, "done with", "do with", "done to", "do to", "happen to", "can you do", "can i do",
            "can be done", "things can you", "actions"):
        return Form.CAN_DO
    if t & {"state", "states", "condition", "conditions"}:
        return Form.STATE
    if "where" in t:
        return Form.WHERE
    if tokens[-1] == "for" and t & {"what", "whats"}:
        return Form.USED_FOR  # "what is a knife for?"
    if t & SEE_VERBS:
        return Form.SEEN_IN
    if (t & {"on", "in", "inside"}) and (t & {"what", "anything", "something", "whats", "which"}):
        return Form.WHAT_ON
    return None


def _pick_mention(mentions: list[Mention], kinds: str, avoid: frozenset[int] | set[int] = frozenset()) -> tuple[Mention, str] | None:
    """The first mention with a key of the preferred kinds (in the order given)."""
    for suffix in kinds:
        for m in mentions:
            if m.start in avoid:
                continue
            for k in m.keys or (m.key,):
                if k.endswith("." + suffix):
                    return m, k
    return None


def _fix_question_word(word: str) -> str:
    if word in FILLER or len(word) < 3:
        return word
    hit = difflib.get_close_matches(word, ("where", "what", "which"), n=1, cutoff=0.75)
    return hit[0] if hit else word


def parse_question(text: str, ontology: Ontology) -> ParsedQuestion | None:
    """What ``text`` asks, or None when it is not a question the reasoner understands."""
    lowered, inst_of_label = _instances(text[:600], ontology)
    tokens = words(lowered)[:60]
    if not tokens:
        return None
    form = _form(tokens)
    if form is None:  # "whre is ...", "wat is ... made of"
        fixed = [_fix_question_word(w) for w in tokens]
        form = _form(fixed) if fixed != tokens else None
        tokens = fixed
    idx = name_index(ontology, None)
    if form is None:
        # "is the mug in the kitchen?", "mug?": tell where it is
        objs = [m for m in find_mentions(tokens, idx) if any(k.endswith(".o") for k in m.keys)]
        content = [w for w in tokens if w not in FILLER and w not in QUESTION_WORDS]
        if objs and (tokens[0] in ("is", "are", "was", "were") or len(content) == objs[0].end - objs[0].start):
            form = Form.WHERE
    if form is None:
        return None
    mentions = [m for m in find_mentions(tokens, idx) if not (len(m.keys) == 1 and m.keys[0] in ("on.s", "off.s")
                                                               and tokens[m.start] in ("on", "in"))]
    specific_markers = {"the", "my", "your", "our", "this", "that"}

    if form is Form.SEEN_IN:
        place = None
        for m in mentions:
            if m.start > 0 and tokens[m.start - 1] in ("in", "on", "inside") or \
                    (m.start > 1 and tokens[m.start - 1] in ("the", "a") and tokens[m.start - 2] in ("in", "on", "inside")):
                got = _pick_mention([m], "rl")
                if got:
                    place = got
                    break
        obj = _pick_mention([m for m in mentions if place is None or m is not place[0]], "o")
        if place is None:
            listing = _has(tokens, "how many") or tokens[0] in ("which", "what", "list", "tell", "name") \
                or bool(set(tokens) & {"everything", "anything", "things", "objects", "all"})
            if listing:  # "how many apples did you see?", "what did you see today?"
                return ParsedQuestion(Form.SEEN, None, obj[1] if obj else "", filter_cls=obj[1] if obj else None,
                                      when=time_phrase(tokens))
            # "have you seen my keys?", "did you see the mug": a where-question about experience
            form = Form.WHERE
        else:
            m = place[0]
            prep = tokens[m.start - 1] if tokens[m.start - 1] in ("in", "on", "inside") else tokens[m.start - 2]
            rel: str | None = "ObjInRoom" if place[1].endswith(".r") else ("ObjOnLoc" if prep == "on" else "ObjInLoc")
            return ParsedQuestion(Form.SEEN_IN, rel, place[1], filter_cls=obj[1] if obj else None, when=time_phrase(tokens))

    kinds = SUBJECT_KINDS[form]
    if form is Form.OPPOSITE and set(tokens) & {"undo", "undoes", "reverse", "undoing"}:
        kinds = "as"  # undoing is done to actions
    got = _pick_mention(mentions, kinds)
    guessed_from = None
    if got is None:
        # a typo ("whre is the mgu"), or a name the robot does not know ("where is the toothbrush")
        extra = frozenset(QUESTION_WORDS | GENERAL_MARKERS | {"on", "in", "inside", "for", "of", "with", "to", "from"})
        for suffix in SUBJECT_KINDS[form]:
            kind = ontology.kinds.get(suffix)
            fm, _ = fuzzy_mention(tokens, name_index(ontology, kind), extra_filler=extra)
            if fm is not None and fm.score >= 0.8:
                got = (fm, fm.key)
                guessed_from = " ".join(w for w in tokens if w not in FILLER and w not in extra)
                break
    if got is None:
        content = [w for w in tokens if w not in FILLER and w not in QUESTION_WORDS and w not in GENERAL_MARKERS
                   and w not in {"usual", "for", "of", "with"}]
        if not content or len(content) > 3 or not all(w.isalpha() for w in content):
            return None
        kind = ontology.kinds[SUBJECT_KINDS[form][0]]
        key = entity_key(" ".join(singular(w) for w in content), kind)
        rel = RELATION_OF.get((form, kind.suffix))
        return ParsedQuestion(form, rel, key, unknown_subject=True)
    mention, key = got
    suffix = key.rsplit(".", 1)[-1]
    instance = inst_of_label.get(ontology.label(key))
    before = tokens[max(0, mention.start - 2):mention.start]
    general = bool(GENERAL_MARKERS & set(tokens)) or mention.plural or (bool(before) and before[-1] in ("a", "an"))
    specific = instance is not None or (not general and (bool(specific_markers & set(before)) or form in (Form.WHERE, Form.WHAT_ON)))
    if form is Form.WHAT_ON:
        near = tokens[max(0, mention.start - 3):mention.start]
        if suffix == "r":
            rel = "ObjInRoom"
        else:
            rel = "ObjInLoc" if ("in" in near or "inside" in near) and "on" not in near else "ObjOnLoc"
        return ParsedQuestion(Form.WHAT_ON, rel, key, instance, specific=not general, guessed_from=guessed_from)
    rel = RELATION_OF.get((form, suffix))
    if form is not Form.WHERE:
        specific = False  # what things are made of, used for... is general knowledge
    alternatives = tuple(k for k in mention.keys if k != key and (form, k.rsplit(".", 1)[-1]) in RELATION_OF)
    asked_tail = asked_rel = None
    if form is Form.WHERE and tokens[0] in ("is", "are", "was", "were", "does", "do") and suffix == "o":
        for m in mentions:  # "is the mug in the kitchen?", "is the mug on the counter?"
            if m.start <= mention.start:
                continue
            ask_prep = next((w for w in reversed(tokens[max(0, m.start - 2):m.start]) if w in ("in", "on", "inside")), None)
            place = _pick_mention([m], "rl")
            if ask_prep and place:
                asked_tail = place[1]
                asked_rel = "ObjInRoom" if asked_tail.endswith(".r") else ("ObjOnLoc" if ask_prep == "on" else "ObjInLoc")
                break
    return ParsedQuestion(form, rel, key, instance, specific=specific and form is Form.WHERE,
                          guessed_from=guessed_from, alternatives=alternatives,
                          asked_tail=asked_tail, asked_relation=asked_rel)
