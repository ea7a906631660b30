"""Answer wording shared by the reasoner's answers: topics, examples, suggestions."""

from __future__ import annotations

from bt_robot.errors import closest
from bt_robot.language.english import plural
from bt_robot.language.matching import EXTRA_ALIASES
from bt_robot.language.questions import EXAMPLES
from bt_robot.ontology import Ontology

__all__ = ["examples", "suggestions", "topic"]

_TOPICS = {
    "where": "where {pl} usually are", "made_of": "what {pl} are made of", "used_for": "what {pl} are used for",
    "can_do": "what can be done with {pl}", "state": "what states {pl} can be in",
    "used_on": "what {pl} can be used on", "effect": "what happens after you {label} something",
    "opposite": "the opposite of \"{label}\"",
}


def topic(form: str, label: str) -> str:
    """What a question of ``form`` about ``label`` asks, as a phrase: 'what knives are made of'."""
    return _TOPICS.get(form, "{label}").replace("{pl}", plural(label)).replace("{label}", label)


def examples() -> str:
    """The questions the reasoner answers, as examples to show."""
    return "I can answer questions like: " + "; ".join(f"\"{e}\"" for e in EXAMPLES) + "."


def suggestions(word: str, ontology: Ontology, kinds: str, n: int = 3, cutoff: float = 0.6) -> list[str]:
    """The names people say closest to ``word`` ("did you mean ...?"), best first: the labels and
    aliases of the entities of ``kinds`` (kind suffixes, e.g. ``"ol"``: the kinds the question
    can take), never a key or a key's stem ("puta" for the action put.a)."""
    said: set[str] = set()
    for e in ontology.entities.values():
        if e.kind.suffix in kinds:
            said.update((e.label, *e.aliases, *EXTRA_ALIASES.get(e.key, ())))
    return closest(word, sorted(said), n=n, cutoff=cutoff)
