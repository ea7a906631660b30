"""Every SPARQL text the knowledge base runs, in one place.

Values are never pasted into query text: each query has variables that the caller binds with
``initBindings`` (rdflib) / ``substitutions`` (Oxigraph). (Over a remote endpoint rdflib itself
sends bindings as a ``VALUES`` block; the KB places that block inside the first ``GRAPH`` group,
see ``store.RemoteBackend``.) One query often serves several
look-ups: binding ``?loc`` asks about a location instance, binding ``?lcls`` about a location
class, binding nothing lists everything. No ``FILTER NOT EXISTS`` (slow on Oxigraph): "where
is it now" is read from the current-state graph, which every observation write keeps up to date.

Writes (:func:`render_update`) are SPARQL Update texts made from rdflib terms serialised with
``Term.n3()`` (escaped by rdflib), because oxrdflib's update path takes no bindings; one
rendered update is one Oxigraph transaction.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from bt_robot.kb.terms import ALL_PREFIXES

HEADER = "".join(f"PREFIX {p}: <{ns}>\n" for p, ns in ALL_PREFIXES.items())

# The API's look-ups read one packed literal per sighting (bt:summary, tab-separated: instance,
# class, location, location class, room, room class, relation, time, confidence, session,
# x, y, z, sensor) instead of joining 14 patterns: 3 index look-ups a row instead of 14. The
# separate triples are stored too, for SPARQL users. In g:current it is bt:currentSummary, so
# that GRAPH ?g patterns over observations never match current-state entries.
_SELECT_SIGHTING = "SELECT ?summary ?t"

# Oxigraph plans substituted variables as unknowns and keeps the written order of equally
# selective patterns, so each look-up gets its own text with the bound pattern first (a
# measured 8 ms instead of 120 ms at 100k triples).
_CURRENT_FIRST = {
    None: "",
    "inst": "?inst bt:objectClass ?cls .",
    "cls": "?inst bt:objectClass ?cls .",
    "loc": "?inst bt:location ?loc .",
    "lcls": "?inst bt:locationClass ?lcls .",
    "room": "?inst bt:room ?room .",
    "rcls": "?inst bt:roomClass ?rcls .",
}

# Current state of instances (one entry per instance: its latest observation), by the
# variable bound: CURRENT_STATE_BY["loc"] binds ?loc (a location instance), "lcls" a location
# class, "inst" / "cls" / "room" / "rcls" likewise; None binds nothing (every instance).
CURRENT_STATE_BY = {
    key: HEADER + _SELECT_SIGHTING + (f" ?{key}" if key else "") + """ WHERE {
  GRAPH g:current {
    """ + first + """
    ?inst sosa:resultTime ?t ; bt:currentSummary ?summary .
  }
} ORDER BY DESC(?t) ?summary
"""
    for key, first in _CURRENT_FIRST.items()
}

_OBS_FIRST = {
    "inst": "?obs sosa:hasFeatureOfInterest ?inst .",
    "cls": "?obs bt:objectClass ?cls .",
    "loc": "?obs bt:location ?loc .",
    "lcls": "?obs bt:locationClass ?lcls .",
    "room": "?obs bt:room ?room .",
    "rcls": "?obs bt:roomClass ?rcls .",
    "room_hour": "?obs bt:roomHour ?bucket .",
    "loc_hour": "?obs bt:locationHour ?bucket .",
    "room_day": "?obs bt:roomDay ?bucket .",
    "loc_day": "?obs bt:locationDay ?bucket .",
}

# Observations in the session graphs within [?start, ?end), by the variable bound (as above;
# "room_hour" / "loc_hour" bind ?bucket, a "<room or location>@<UTC hour>" key that every
# observation carries, so a short window on one place reads only that place's hours;
# "room_day" / "loc_day" the same with "<place>@<UTC date>" for longer windows).
# Oxigraph substitutes only projected variables, hence ?start ?end ?bucket in the projection.
# (The FILTER inside GRAPH is measured 7x faster on Oxigraph than outside.)
SIGHTINGS_BY = {
    key: HEADER + _SELECT_SIGHTING + (" ?bucket" if key.endswith(("_hour", "_day")) else f" ?{key}") + """ ?start ?end WHERE {
  GRAPH ?g {
    """ + first + """
    ?obs sosa:resultTime ?t .
    FILTER(?t >= ?start && ?t < ?end)
    ?obs bt:summary ?summary .
  }
} ORDER BY DESC(?t) ?summary
"""
    for key, first in _OBS_FIRST.items()
}

# Each instance's observed classes with their summed detection confidence (for label fusion).
CLASS_VOTES = HEADER + """
SELECT ?inst ?cls (SUM(?conf) AS ?votes) WHERE {
  GRAPH ?g { ?obs sosa:hasFeatureOfInterest ?inst ; bt:objectClass ?cls ; bt:confidence ?conf }
} GROUP BY ?inst ?cls
"""

# The time of an instance's current state (to keep the newest observation as "now").
CURRENT_TIME = HEADER + """
SELECT ?t ?inst WHERE { GRAPH g:current { ?inst sosa:resultTime ?t } }
"""

# Was this instance / location / room ever observed? Bind ?x.
EVER_SEEN = {
    "o": HEADER + "ASK { GRAPH ?g { ?o sosa:hasFeatureOfInterest ?x } }",
    "l": HEADER + "ASK { GRAPH ?g { ?o bt:location ?x } }",
    "r": HEADER + "ASK { GRAPH ?g { ?o bt:room ?x } }",
}

# Names the KB knows, for "did you mean" suggestions.
KNOWN_SIGHTED = HEADER + """
SELECT DISTINCT ?x WHERE {
  GRAPH ?g { { ?o sosa:hasFeatureOfInterest ?x } UNION { ?o bt:location ?x } UNION { ?o bt:room ?x } }
}
"""

_FACT_PATTERN = """
  GRAPH ?g {
    ?f a bt:Fact ;
       bt:head ?h ;
       bt:relation ?r ;
       bt:tail ?tl ;
       bt:source ?src ;
       bt:session ?session .
    OPTIONAL { ?f prov:generatedAtTime ?time }
    OPTIONAL { ?f prov:wasAttributedTo ?pn . ?pn rdfs:label ?person }
    OPTIONAL { ?f bt:questionId ?qid }
    OPTIONAL { ?f bt:detectionId ?det }
    OPTIONAL { ?f bt:confidence ?conf }
  }
"""

# Class-level facts with provenance. Bind any of ?f ?h ?r ?tl ?src ?session.
FACTS = HEADER + "SELECT ?f ?h ?r ?tl ?src ?session ?time ?person ?qid ?det ?conf WHERE {" + _FACT_PATTERN + "} ORDER BY ?session ?h ?r ?tl ?src"

# Just the triples with source and session (export, training). Bind any of ?h ?r ?tl.
FACT_TRIPLES = HEADER + """
SELECT ?h ?r ?tl ?src ?session WHERE {
  GRAPH ?g { ?f a bt:Fact ; bt:head ?h ; bt:relation ?r ; bt:tail ?tl ; bt:source ?src ; bt:session ?session . }
}
"""

# The tails of (?h, ?r): the plain triples every fact record keeps (a retraction removes its
# triple). Bind ?h and ?r.
TAILS = HEADER + "SELECT DISTINCT ?h ?r ?tl WHERE { GRAPH ?g { ?h ?r ?tl } }"

# The graph a fact node is stored in (for a retraction). Bind ?f.
FACT_GRAPH = HEADER + "SELECT ?g ?f WHERE { GRAPH ?g { ?f a bt:Fact } }"

# Is this fact node stored? Bind ?f.
FACT_EXISTS = HEADER + "ASK { GRAPH ?g { ?f a bt:Fact } }"

# Where a retracted fact node is kept (a record re-typed bt:RetractedFact). Bind ?f.
RETRACTED_GRAPH = HEADER + "SELECT ?g ?f WHERE { GRAPH ?g { ?f a bt:RetractedFact } }"

# Fact counts per (session, source).
FACT_COUNTS = HEADER + """
SELECT ?session ?src (COUNT(?f) AS ?n) WHERE {
  GRAPH ?g { ?f a bt:Fact ; bt:source ?src ; bt:session ?session . }
} GROUP BY ?session ?src
"""

# Answered questions. Bind ?session (or nothing).
ANSWERS = HEADER + """
SELECT ?qn ?qid ?text ?kind ?asked ?answer ?answered ?person ?outcome ?session ?h ?r ?tl ?f WHERE {
  GRAPH ?g {
    ?qn a bt:Question ;
        bt:questionId ?qid ;
        bt:text ?text ;
        bt:questionKind ?kind ;
        bt:askedAt ?asked ;
        bt:outcome ?outcome ;
        bt:session ?session .
    OPTIONAL { ?qn bt:answerText ?answer }
    OPTIONAL { ?qn bt:answeredAt ?answered }
    OPTIONAL { ?qn prov:wasAttributedTo ?pn . ?pn rdfs:label ?person }
    OPTIONAL { ?qn bt:aboutHead ?h }
    OPTIONAL { ?qn bt:aboutRelation ?r }
    OPTIONAL { ?qn bt:aboutTail ?tl }
    OPTIONAL { ?qn bt:produced|bt:affirmed ?f }
  }
} ORDER BY ?asked ?qid
"""

# What each answer says (bt:claimTrue / bt:claimFalse tails), in the order asked.
CLAIMS = HEADER + """
SELECT ?qid ?tl ?holds ?hedged ?group ?named WHERE {
  GRAPH ?g {
    ?qn a bt:Question ; bt:questionId ?qid .
    { ?qn bt:claimTrue ?tl BIND(true AS ?holds) } UNION { ?qn bt:claimFalse ?tl BIND(false AS ?holds) }
    OPTIONAL { ?qn bt:hedged ?hedged }
    OPTIONAL { ?qn bt:claimGroup ?group }
    OPTIONAL { ?qn bt:namedGroup ?named }
  }
}
"""

# The belief graph: one row per person-given triple.
BELIEFS = HEADER + """
SELECT ?h ?r ?tl ?belief ?status ?support ?against (GROUP_CONCAT(?person; SEPARATOR="\\t") AS ?people) WHERE {
  GRAPH g:belief {
    ?b a bt:Belief ; bt:head ?h ; bt:relation ?r ; bt:tail ?tl ; bt:belief ?belief ; bt:status ?status ;
       bt:support ?support ; bt:against ?against .
    OPTIONAL { ?b bt:toldBy ?pn . ?pn rdfs:label ?person }
  }
} GROUP BY ?h ?r ?tl ?belief ?status ?support ?against ORDER BY ?h ?r ?tl
"""

# What the robot estimates of each person.
RELIABILITY = HEADER + """
SELECT ?person ?sens ?spec ?n WHERE {
  GRAPH g:belief { ?pn bt:sensitivity ?sens ; bt:specificity ?spec ; bt:answers ?n ; rdfs:label ?person }
} ORDER BY ?person
"""

# The session a resumed run continues in.
CURRENT_SESSION = HEADER + "SELECT ?n WHERE { GRAPH g:meta { bt:kb bt:currentSession ?n } }"


def render_update(deletes: Sequence[tuple] = (), inserts: Iterable[tuple] = ()) -> str:
    """One SPARQL Update text: ``DELETE WHERE`` per (subject, predicate-or-None, graph)
    pattern, then one ``INSERT DATA`` of (s, p, o, graph) quads."""
    ops: list[str] = []
    for i, (s, p, g) in enumerate(deletes):
        pred = p.n3() if p is not None else f"?p{i}"
        ops.append(f"DELETE WHERE {{ GRAPH {g.n3()} {{ {s.n3()} {pred} ?o{i} }} }}")
    by_graph: dict = {}
    for s, p, o, g in inserts:
        by_graph.setdefault(g, []).append(f"{s.n3()} {p.n3()} {o.n3()} .")
    if by_graph:
        body = "\n".join(f"GRAPH {g.n3()} {{\n" + "\n".join(lines) + "\n}" for g, lines in by_graph.items())
        ops.append("INSERT DATA {\n" + body + "\n}")
    return " ;\n".join(ops)


def with_delete_data(lines: Sequence[str], text: str) -> str:
    """``text`` preceded by one ``DELETE DATA`` of ``lines`` (each a ``GRAPH <g> { ... }``
    block); ``text`` itself when there are none."""
    if not lines:
        return text
    return "DELETE DATA {\n" + "\n".join(lines) + "\n} ;\n" + text



# ---- the integrity check (bt_robot.integrity) -------------------------------------------------

# How many distinct values each property of each question node has, over every graph (a
# question's record must have one id, text, kind, time, outcome and session, at most one answer).
QUESTION_PROPERTY_COUNTS = HEADER + """
SELECT ?q ?p (COUNT(DISTINCT ?v) AS ?n) WHERE {
  GRAPH ?gq { ?q a bt:Question }
  GRAPH ?g { ?q ?p ?v }
} GROUP BY ?q ?p
"""

# The graphs a question node is typed in (one: its session's).
QUESTION_GRAPH_COUNTS = HEADER + """
SELECT ?q (COUNT(DISTINCT ?g) AS ?n) WHERE { GRAPH ?g { ?q a bt:Question } } GROUP BY ?q
"""

# Each question node with its id and outcome, and the fact nodes it produced.
QUESTION_PRODUCED = HEADER + """
SELECT ?q ?qid ?outcome ?f WHERE {
  GRAPH ?g { ?q a bt:Question ; bt:questionId ?qid ; bt:outcome ?outcome . OPTIONAL { ?q bt:produced ?f } }
}
"""

# How many distinct values each property of each (live) fact node has, over every graph.
FACT_PROPERTY_COUNTS = HEADER + """
SELECT ?f ?p (COUNT(DISTINCT ?v) AS ?n) WHERE {
  GRAPH ?gf { ?f a bt:Fact }
  GRAPH ?g { ?f ?p ?v }
} GROUP BY ?f ?p
"""

# The graphs a fact node is typed in (one: its session's).
FACT_GRAPH_COUNTS = HEADER + """
SELECT ?f (COUNT(DISTINCT ?g) AS ?n) WHERE { GRAPH ?g { ?f a bt:Fact } } GROUP BY ?f
"""

# Person-given facts with the question id their provenance names (unbound: none).
HUMAN_FACT_PROVENANCE = HEADER + """
SELECT ?f ?src ?qid ?h ?r ?tl WHERE {
  GRAPH ?g {
    ?f a bt:Fact ; bt:source ?src ; bt:head ?h ; bt:relation ?r ; bt:tail ?tl .
    OPTIONAL { ?f bt:questionId ?qid }
  }
  FILTER(?src IN ("human-confirmed", "human-corrected"))
}
"""
