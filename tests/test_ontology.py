import pytest

from bt_robot.errors import DataFileError, UnknownNameError
from bt_robot.ontology import Ontology, default_ontology, entity_key
from bt_robot.paths import THOR_U_DIR


@pytest.fixture(scope="module")
def onto():
    return default_ontology()


def test_six_kinds_and_fifteen_relations(onto):
    assert sorted(k.name for k in onto.kinds.values()) == ["Action", "Location", "Material", "Object", "Room", "State"]
    assert len(onto.relations) == 15


def test_every_thor_u_triple_fits_its_relation_domain_and_range(onto):
    for line in (THOR_U_DIR / "all.tsv").read_text().splitlines():
        h, r, t = line.split("\t")
        rel = onto.relation(r)
        assert onto.kind_of(h) == rel.domain, line
        assert onto.kind_of(t) == rel.range, line
        assert h in onto.entities and t in onto.entities


def test_sentences(onto):
    r = onto.relation("ObjInRoom")
    assert r.yes_no_question(onto.label("mug.o"), onto.label("kitchen.r")) == "Is the mug in the kitchen?"
    assert r.open_question("mug").startswith("Where is the mug, then?")
    assert r.statement("mug", "kitchen") == "OK: the mug is in the kitchen."
    assert onto.label("living_room.r") == "living room"
    assert onto.label("toothbrush.o") == "toothbrush"


def test_unknown_relation_offers_closest(onto):
    with pytest.raises(UnknownNameError, match="ObjInRoom"):
        onto.relation("ObjInRom")


def test_new_entity_gets_kind_suffix(onto):
    e = onto.add_entity("Tooth brush", "Object")
    assert e.key == "toothbrush.o" and onto.kind_of(e.key).name == "Object"
    assert entity_key("mug.o", onto.kind("o")) == "mug.o"


def test_aliases_are_names(onto):
    assert "keychain.o" in onto.names()["keys"]


def test_malformed_turtle_names_file_and_line(tmp_path):
    (tmp_path / "vocabulary.ttl").write_text("@prefix bt: <https://w3id.org/bt-robot/ns#> .\n\nbt:X a bt:Kind ;\n  bt:suffix .\n")
    (tmp_path / "entities.ttl").write_text("")
    with pytest.raises(DataFileError) as err:
        Ontology.load(tmp_path)
    assert "vocabulary.ttl" in str(err.value) and err.value.line == 4


def test_a_plural_label_takes_a_plural_verb_and_no_article():
    from bt_robot.ontology import default_ontology, indefinite, is_plural

    assert [is_plural(x) for x in ("glasses", "blinds", "shower curtains", "glass", "cactus", "tennis racket")] \
        == [True, True, True, False, False, False]
    assert indefinite("glasses") == "glasses" and indefinite("apple") == "an apple"
    o = default_ontology()
    assert o.relation("ObjOnLoc").yes_no_question("glasses", "side table") == "Do the glasses go on the side table?"
    assert o.relation("ObjInRoom").open_question("glasses") == "Where are the glasses, then? Which room?"
    assert o.relation("ObjCanBe").yes_no_question("glasses", "wash") == "Can you wash glasses?"
    assert o.relation("HasMat").statement("boots", "leather") == "OK: boots are made of leather."
    assert o.relation("ObjInLoc").general_phrase("glasses", "drawer") == "glasses usually go in the drawer"
    # singular heads are as before
    assert o.relation("ObjInRoom").yes_no_question("mug", "kitchen") == "Is the mug in the kitchen?"
    assert o.relation("ObjCanBe").yes_no_question("glass", "wash") == "Can you wash a glass?"


def test_oxigraph_and_rdflib_read_the_same_ontology_in_the_same_order(monkeypatch):
    import bt_robot.ontology as O

    fast = O.Ontology.load(O.ONTOLOGY_DIR)
    assert O._oxigraph_triples(O.ONTOLOGY_DIR / O.ONTOLOGY_FILES[0])  # Oxigraph read it (no fallback)
    monkeypatch.setattr(O, "_oxigraph_triples", lambda path: None)  # rdflib's parser alone
    slow = O.Ontology.load(O.ONTOLOGY_DIR)
    for part in ("kinds", "relations", "entities"):  # the dicts' order too: callers iterate them
        assert list(getattr(fast, part).items()) == list(getattr(slow, part).items())
    assert len(fast.entities) > 50


def test_a_file_oxigraph_refuses_is_read_by_rdflib(tmp_path):
    import bt_robot.ontology as O

    # a relative IRI: Oxigraph's parser wants a base, rdflib's takes the file's own
    (tmp_path / "vocabulary.ttl").write_text(
        "@prefix bt: <https://w3id.org/bt-robot/ns#> .\n@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
        "bt:Object a bt:Kind ; bt:suffix \"o\" ; rdfs:seeAlso <notes.txt> .\n")
    (tmp_path / "entities.ttl").write_text("")
    assert O._oxigraph_triples(tmp_path / "vocabulary.ttl") is None
    onto = O.Ontology.load(tmp_path)
    assert onto.kind("o").name == "Object"


def test_a_mass_noun_takes_no_article_and_a_singular_verb():
    from bt_robot.ontology import indefinite, is_mass

    onto = default_ontology()
    assert is_mass("bread") and is_mass("toilet paper") and not is_mass("mug") and not is_mass("paper towel roll")
    assert indefinite("bread") == "bread" and indefinite("lettuce") == "lettuce" and indefinite("apple") == "an apple"
    use = onto.relation("ObjUsedTo")
    assert use.open_question("bread") == "What is bread used for, then?"
    assert use.yes_no_question("lettuce", "slice") == "Is lettuce used to slice?"
    assert use.yes_no_question("mug", "drink") == "Is a mug used to drink?"  # a count noun keeps its article
    assert onto.relation("ObjInRoom").yes_no_question("bread", "kitchen") == "Is the bread in the kitchen?"
