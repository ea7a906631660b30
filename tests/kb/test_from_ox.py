"""from_ox hands out the rdflib term it made of a pyoxigraph term before: the term made afresh."""

import pyoxigraph as ox
from rdflib import BNode, Literal, URIRef

from bt_robot.kb.store import _from_ox, from_ox

XSD = "http://www.w3.org/2001/XMLSchema#"


def test_a_term_read_again_is_the_term_made_afresh_and_lexical_forms_stay_apart():
    integer = ox.NamedNode(XSD + "integer")
    terms = [ox.NamedNode("https://w3id.org/bt-robot/entity/mug.o"), ox.Literal("1", datatype=integer),
             ox.Literal("01", datatype=integer), ox.Literal("mug"), ox.Literal("mug", language="en"),
             ox.Literal("2026-01-05T08:00:00+00:00", datatype=ox.NamedNode(XSD + "dateTime")), ox.BlankNode("b0")]
    first = [from_ox(t) for t in terms]
    again = [from_ox(t) for t in terms]
    fresh = [_from_ox(t) for t in terms]
    for a, b, c in zip(first, again, fresh):
        assert a is b  # read back, not made again
        assert type(a) is type(c) and a == c and a.n3() == c.n3()
    assert first[1] is not first[2]  # "1" and "01": two pyoxigraph terms, each read back as rdflib makes it
    assert first[3] != first[4]  # a plain literal and a tagged one
    assert isinstance(first[0], URIRef) and isinstance(first[1], Literal) and isinstance(first[6], BNode)
    assert from_ox(None) is None and from_ox(ox.DefaultGraph()) is None
