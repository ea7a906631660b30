"""The robot's vocabulary, loaded from the Turtle files in ``ontology/``.

Kinds of entity (Object, Location, Room, Material, State, Action), the 15 household relations
with their domain and range kinds and the sentences the robot says for each, and the
household-graph entities with human-readable labels and aliases.

Entities are named by their household-graph key, ``<stem>.<suffix>`` (``mug.o``,
``countertop.l``, ``kitchen.r``); the suffix gives the kind. A class the robot meets for the
first time gets a key of the same form (``toothbrush.o``) through :meth:`Ontology.add_entity`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from bt_robot.errors import DataFileError, UnknownNameError, UserError
from bt_robot.paths import ONTOLOGY_DIR

BT_NS = "https://w3id.org/bt-robot/ns#"
ENTITY_NS = "https://w3id.org/bt-robot/entity/"
INSTANCE_NS = "https://w3id.org/bt-robot/instance/"
RDFS_LABEL = "http://www.w3.org/2000/01/rdf-schema#label"
ONTOLOGY_FILES = ("vocabulary.ttl", "entities.ttl")


@dataclass(frozen=True)
class Kind:
    """A kind of household entity; ``suffix`` is the letter that ends its entities' keys."""

    name: str
    suffix: str
    label: str

    @property
    def iri(self) -> str:
        """The kind's IRI in the bt: vocabulary."""
        return BT_NS + self.name


PLACE_KINDS = ("Room", "Location")
"""Kinds of place: a relation into one says where a home keeps something."""


@dataclass(frozen=True)
class Relation:
    """A household relation with its domain and range kinds and its sentences."""

    name: str
    label: str
    domain: Kind
    range: Kind
    yes_no_template: str
    open_template: str
    statement_template: str
    general_template: str
    open_else_template: str = ""  # the open question that says the tails known ("" : the plain one)

    @property
    def iri(self) -> str:
        """The relation's IRI in the bt: vocabulary."""
        return BT_NS + self.name

    @property
    def is_place(self) -> bool:
        """Whether the relation says where something is kept (its range is a room or a location):
        a home's own arrangement, which differs from home to home, not a general fact."""
        return self.range.name in PLACE_KINDS

    def yes_no_question(self, head: str, tail: str) -> str:
        """'Is the mug in the kitchen?' (labels, not keys)."""
        return _fill(self.yes_no_template, head, tail)

    def open_question(self, head: str, first: bool = False) -> str:
        """'Where is the mug, then? Which room?' (``first``: asked without a guess before it, so
        without the "then": 'Where is the mug? Which room?')."""
        text = _fill(self.open_template, head, "")
        return text.replace(", then?", "?") if first else text

    @property
    def names_done_to_it(self) -> bool:
        """Whether the question that says the known tails names each as done to the head: its
        template says "{tail} it" ("Besides {tail} it, what else can you do with a {head}?"),
        and each action takes the pronoun after its verb ("washing it and picking it up", not
        "washing and picking up it")."""
        return "{tail} it" in self.open_else_template

    def open_else_question(self, head: str, known: str) -> str:
        """'Besides pouring, what else is a mug used for?' (``known``: the known tails as named
        in a list, :func:`bt_robot.hri.questions.name_known`, each with its pronoun where
        :attr:`names_done_to_it`); the plain open question when the relation has no such
        template."""
        if not self.open_else_template:
            return self.open_question(head)
        template = self.open_else_template.replace("{tail} it", "{tail}") if self.names_done_to_it \
            else self.open_else_template
        return _fill(template, head, known)

    def statement(self, head: str, tail: str) -> str:
        """'OK: the mug is in the kitchen.'"""
        return _fill(self.statement_template, head, tail)

    def general_phrase(self, head: str, tail: str) -> str:
        """'mug is usually in the kitchen' (for the reasoner's answers)."""
        return _fill(self.general_template, head, tail)


@dataclass(frozen=True)
class Entity:
    """A household-graph entity (a class of thing, not an instance)."""

    key: str
    label: str
    kind: Kind
    aliases: tuple[str, ...] = ()

    @property
    def iri(self) -> str:
        """The entity's IRI (``ent:<key>``)."""
        return ENTITY_NS + self.key


def _article(label: str) -> str:
    """"an" before a vowel letter, else "a"."""
    return "an" if label[:1].lower() in "aeiou" else "a"


def is_plural(label: str) -> bool:
    """Whether a label names things in the plural ("glasses", "blinds", "boots"): its last word
    ends in s but not in ss, us or is ("glass", "cactus" and "tennis" are singular)."""
    last = label.strip().rsplit(" ", 1)[-1].lower()
    return len(last) > 2 and last.endswith("s") and not last.endswith(("ss", "us", "is"))


MASS_NOUNS = frozenset({"bread", "lettuce", "toilet paper"})
"""Labels of the THOR_U classes that are counted by amount, not one by one: no "a" before them
("What can you do with bread?"); a verb agrees as with one thing ("Is bread used to ...?")."""


def is_mass(label: str) -> bool:
    """Whether a label is a mass noun (:data:`MASS_NOUNS`): "bread", not "a bread"."""
    return label.strip().lower() in MASS_NOUNS


def indefinite(label: str) -> str:
    """The label with its indefinite article: "an apple", "a mug"; a plural one bare: "glasses";
    a mass noun bare: "bread"."""
    return label if is_plural(label) or is_mass(label) else f"{_article(label)} {label}"


# A plural head takes a plural verb and no "a": "Do the glasses go ...?", "Are boots made of ...?".
_PLURAL_HEAD = (
    (re.compile(r"\b([Aa]) \{head\}"), "{head}"),
    (re.compile(r"\b(I|i)s (the )?\{head\}"), lambda m: ("A" if m.group(1) == "I" else "a") + "re " + (m.group(2) or "") + "{head}"),
    (re.compile(r"\b(D|d)oes (the )?\{head\}"), lambda m: m.group(1) + "o " + (m.group(2) or "") + "{head}"),
    (re.compile(r"\{head\} is\b"), "{head} are"),
    (re.compile(r"\{head\} (usually )?goes\b"), lambda m: "{head} " + (m.group(1) or "") + "go"),
)


def _fill(template: str, head: str, tail: str) -> str:
    """Fills {head} / {tail}; "a {x}" becomes "an {x}" before a vowel sound; a plural head
    (:func:`is_plural`) agrees: "Do the glasses go on the side table?"."""
    if is_plural(head):
        for pattern, repl in _PLURAL_HEAD:
            template = pattern.sub(repl, template)
    for slot, value in (("{head}", head), ("{tail}", tail)):
        if is_mass(value):  # "with a {head}" -> "with bread"
            template = re.sub(r"\b[Aa] " + re.escape(slot), slot, template)
        article = _article(value)
        template = re.sub(r"\b([Aa]) " + re.escape(slot), lambda m: ("An" if m.group(1) == "A" else "an") + " " + slot
                          if article == "an" else m.group(0), template)
        template = template.replace(slot, value)
    return template


def normalise(text: str) -> str:
    """Lower case, words separated by one space, no punctuation: the form names are matched in."""
    text = text.lower().replace("_", " ").replace("-", " ")
    text = re.sub(r"[^a-z0-9 ]+", " ", text)
    return " ".join(text.split())


@dataclass
class Ontology:
    """Kinds, relations and entities; grows when the robot meets a new class."""

    kinds: dict[str, Kind]  # by suffix
    relations: dict[str, Relation]
    entities: dict[str, Entity]
    source: tuple[Path, ...] = field(default=())

    # ---- loading -------------------------------------------------------------------------
    @classmethod
    def load(cls, directory: Path | str = ONTOLOGY_DIR) -> "Ontology":
        """Parses ``vocabulary.ttl`` and ``entities.ttl`` in ``directory``."""
        import rdflib

        directory = Path(directory)
        graph = rdflib.Graph()
        files = []
        for name in ONTOLOGY_FILES:
            path = directory / name
            if not path.exists():
                raise UserError(f"{path}: ontology file missing (expected {', '.join(ONTOLOGY_FILES)} in {directory})")
            _parse_turtle(graph, path)
            files.append(path)
        return cls._from_graph(graph, tuple(files))

    @classmethod
    def _from_graph(cls, g, files: tuple[Path, ...]) -> "Ontology":
        from rdflib import RDF, RDFS, Literal, URIRef

        bt = lambda local: URIRef(BT_NS + local)  # noqa: E731
        where = files[0] if files else "ontology"
        kinds: dict[str, Kind] = {}
        by_iri: dict[str, Kind] = {}
        for s in g.subjects(RDF.type, bt("Kind")):
            name = str(s).removeprefix(BT_NS)
            suffix = g.value(s, bt("suffix"))
            if suffix is None:
                raise DataFileError(where, None, f"kind bt:{name} has no bt:suffix")
            kind = Kind(name, str(suffix), str(g.value(s, RDFS.label) or name.lower()))
            kinds[kind.suffix] = kind
            by_iri[str(s)] = kind
        relations: dict[str, Relation] = {}
        for s in g.subjects(RDF.type, bt("HouseholdRelation")):
            name = str(s).removeprefix(BT_NS)

            def need(prop, s=s, name=name):
                v = g.value(s, prop)
                if v is None:
                    local = str(prop).rsplit("#", 1)[-1]
                    raise DataFileError(where, None, f"relation bt:{name} lacks {local} (expected a literal or kind)")
                return v

            dom, rng = str(need(RDFS.domain)), str(need(RDFS.range))
            if dom not in by_iri or rng not in by_iri:
                raise DataFileError(where, None, f"relation bt:{name}: domain/range must be a bt:Kind, got {dom}, {rng}")
            relations[name] = Relation(
                name=name,
                label=str(need(RDFS.label)),
                domain=by_iri[dom],
                range=by_iri[rng],
                yes_no_template=str(need(bt("yesNoQuestion"))),
                open_template=str(need(bt("openQuestion"))),
                statement_template=str(need(bt("statement"))),
                general_template=str(need(bt("generalPhrase"))),
                open_else_template=str(g.value(s, bt("openElseQuestion")) or ""),
            )
        entities: dict[str, Entity] = {}
        for s, key in g.subject_objects(bt("key")):
            key = str(key)
            entity_kind = kinds.get(key.rsplit(".", 1)[-1]) if "." in key else None
            if entity_kind is None:
                raise DataFileError(where, None, f"entity {key!r}: key must end in .<kind suffix> ({', '.join(kinds)})")
            label = g.value(s, RDFS.label)
            aliases = tuple(sorted(str(a) for a in g.objects(s, bt("alias")) if isinstance(a, Literal)))
            entities[key] = Entity(key, str(label) if label else default_label(key), entity_kind, aliases)
        return cls(kinds, relations, entities, files)

    # ---- look-ups --------------------------------------------------------------------------
    def kind(self, name_or_suffix: str) -> Kind:
        """A kind by suffix ('o') or name ('Object', 'object')."""
        if name_or_suffix in self.kinds:
            return self.kinds[name_or_suffix]
        for k in self.kinds.values():
            if k.name.lower() == name_or_suffix.lower():
                return k
        raise UnknownNameError("kind", name_or_suffix, [k.name for k in self.kinds.values()])

    def kind_of(self, key: str) -> Kind:
        """The kind of an entity key, read from its suffix (``mug.o`` -> Object)."""
        suffix = key.rsplit(".", 1)[-1] if "." in key else ""
        if suffix not in self.kinds:
            raise UserError(
                f"entity key {key!r} has no kind suffix: expected <name>.<{'|'.join(self.kinds)}> such as 'mug.o'"
            )
        return self.kinds[suffix]

    def relation(self, name: str) -> Relation:
        """A relation by name, in any case ('ObjInRoom', 'objinroom')."""
        if name in self.relations:
            return self.relations[name]
        lowered = {r.lower(): r for r in self.relations}
        if name.lower() in lowered:
            return self.relations[lowered[name.lower()]]
        raise UnknownNameError("relation", name, self.relations)

    def entity(self, key: str) -> Entity:
        """An entity by its key (``mug.o``); an unknown key is a UserError naming close ones."""
        if key in self.entities:
            return self.entities[key]
        raise UnknownNameError("entity", key, self.entities)

    def label(self, key: str) -> str:
        """Human-readable name of an entity key, known or not (``mug.o`` -> 'mug')."""
        e = self.entities.get(key)
        return e.label if e else default_label(key)

    def relations_with_domain(self, kind: Kind | str) -> list[Relation]:
        """The relations whose domain is ``kind`` (a Kind, or its suffix or name)."""
        k = kind if isinstance(kind, Kind) else self.kind(kind)
        return [r for r in self.relations.values() if r.domain == k]

    def entities_of_kind(self, kind: Kind | str) -> list[Entity]:
        """The known entities of ``kind`` (a Kind, or its suffix or name)."""
        k = kind if isinstance(kind, Kind) else self.kind(kind)
        return [e for e in self.entities.values() if e.kind is k or e.kind == k]  # the same Kind, mostly: no field compare

    def add_entity(self, label_or_key: str, kind: Kind | str) -> Entity:
        """Adds (or returns) the entity for a new class, e.g. ('toothbrush', Object) -> toothbrush.o."""
        k = kind if isinstance(kind, Kind) else self.kind(kind)
        key = entity_key(label_or_key, k)
        if key not in self.entities:
            self.entities[key] = Entity(key, default_label(key), k)
        return self.entities[key]

    def names(self, kind: Kind | None = None) -> dict[str, list[str]]:
        """Every way to name an entity (label, alias, stem, key), normalised -> entity keys."""
        out: dict[str, list[str]] = {}
        for e in self.entities.values():
            if kind is not None and e.kind != kind:
                continue
            stem = e.key.rsplit(".", 1)[0]
            for n in {e.label, stem, e.key, *e.aliases}:
                keys = out.setdefault(normalise(n), [])
                if e.key not in keys:
                    keys.append(e.key)
        return out


def default_label(key: str) -> str:
    """'toothbrush.o' -> 'toothbrush', 'living_room.r' -> 'living room'."""
    stem = key.rsplit(".", 1)[0] if "." in key else key
    return stem.replace("_", " ")


def entity_key(label_or_key: str, kind: Kind) -> str:
    """A household-graph key for a label of the given kind: ('Tooth brush', Object) -> 'toothbrush.o'."""
    if "." in label_or_key and label_or_key.rsplit(".", 1)[-1] == kind.suffix:
        return label_or_key
    stem = normalise(label_or_key).replace(" ", "")
    if not stem:
        raise UserError(f"cannot make an entity name from {label_or_key!r}: it has no letters or digits")
    return f"{stem}.{kind.suffix}"


_XSD_STRING = "http://www.w3.org/2001/XMLSchema#string"


def _oxigraph_triples(path: Path) -> list[tuple] | None:
    """The triples of a Turtle file read by Oxigraph's parser, as rdflib terms, in the file's
    order: the order rdflib's parser adds them in, so the graph and the ontology read from it are
    the same, dicts' order included (tests/test_ontology.py); the ontology in half the time, and a
    run's start-up spared rdflib's parser's import (docs/results/speed/s12/ontology.txt). None
    when Oxigraph refuses the file or there is none: rdflib's parser then reads it, and says what
    is wrong."""
    try:
        import pyoxigraph as ox
        from rdflib import BNode, Literal, URIRef

        def term(t):
            if isinstance(t, ox.NamedNode):
                return URIRef(t.value)
            if isinstance(t, ox.BlankNode):
                return BNode(t.value)
            if t.language:
                return Literal(t.value, lang=t.language)
            datatype = t.datatype.value
            return Literal(t.value) if datatype == _XSD_STRING else Literal(t.value, datatype=URIRef(datatype))

        return [(term(t.subject), term(t.predicate), term(t.object))
                for t in ox.parse(path=str(path), format=ox.RdfFormat.TURTLE)]
    except Exception:  # noqa: BLE001 - any refusal (syntax, encoding, a relative IRI, no pyoxigraph): rdflib reads it
        return None


def _parse_turtle(graph, path: Path) -> None:
    triples = _oxigraph_triples(path)
    if triples is not None:
        for triple in triples:
            graph.add(triple)
        return
    try:
        graph.parse(path, format="turtle")
    except OSError as exc:
        raise DataFileError(path, None, f"cannot be read ({exc.strerror or exc})") from None
    except (SyntaxError, ValueError) as exc:  # rdflib's BadSyntax (a SyntaxError) has the line in its text; not UTF-8: ValueError
        text = str(exc)
        m = re.search(r"line (\d+)", text)
        line = int(m.group(1)) if m else None
        first = " ".join(text.split())[:300]
        raise DataFileError(path, line, f"malformed Turtle: {first}") from None


@lru_cache(maxsize=1)
def _default() -> Ontology:
    return Ontology.load(ONTOLOGY_DIR)


def shared_ontology() -> Ontology:
    """The project's ontology, loaded once and shared: read it, never grow it (for a copy that
    may grow, :func:`default_ontology`)."""
    return _default()


def default_ontology() -> Ontology:
    """A fresh copy of the project's ontology (callers may grow it)."""
    base = _default()
    return Ontology(dict(base.kinds), dict(base.relations), dict(base.entities), base.source)
