"""The robot's knowledge base (rdflib ``Dataset``; Oxigraph on disk, in memory, or remote).

Public API: :class:`KnowledgeBase` and the records :class:`Observation`, :class:`Fact`,
:class:`QA`, :class:`Sighting`, :class:`QueryResult`. See ``docs/kb.md``.
"""

from bt_robot.kb.knowledge_base import KnowledgeBase, sparql_form
from bt_robot.kb.lock import StaleLockWarning
from bt_robot.kb.records import (
    OUTCOMES,
    QA,
    QUESTION_KINDS,
    SOURCES,
    SPATIAL_RELATIONS,
    BeliefRow,
    Fact,
    Observation,
    Sighting,
)
from bt_robot.kb.results import QueryResult
from bt_robot.kb.terms import BELIEF_GRAPH, CURRENT_GRAPH, META_GRAPH, PRIOR_GRAPH, session_graph

__all__ = [
    "BELIEF_GRAPH", "BeliefRow", "CURRENT_GRAPH", "META_GRAPH", "OUTCOMES", "PRIOR_GRAPH", "QA", "QUESTION_KINDS", "SOURCES", "SPATIAL_RELATIONS",
    "Fact", "KnowledgeBase", "Observation", "QueryResult", "Sighting", "StaleLockWarning", "session_graph", "sparql_form",
]
