"""Export (TSV, id tensors) and import (TSV, Turtle, N-Triples, TriG), with bad files."""

from __future__ import annotations

import pytest

from bt_robot.errors import DataFileError, UnknownNameError
from bt_robot.kb import Fact
from bt_robot.kb.io import read_tsv
from bt_robot.paths import THOR_U_DIR


def test_export_tsv_round_trip(filled, tmp_path):
    path = tmp_path / "out" / "s1.tsv"
    n = filled.export_tsv(path, sessions=[0, 1], sources=["prior", "human-confirmed"])
    lines = path.read_text().splitlines()
    assert n == len(lines) == 4
    assert "mug.o\tObjOnLoc\tcountertop.l" in lines
    assert [t for _, t in read_tsv(path)] == filled.general_facts(sessions=[0, 1], sources=["prior", "human-confirmed"])


def test_id_tensors(filled):
    facts = filled.general_facts(sessions=[0])
    ents = {k: i for i, k in enumerate(sorted({e for h, _, t in facts for e in (h, t)}))}
    rels = {"ObjInRoom": 0}
    x = filled.to_id_tensors(ents, rels, sessions=[0])
    assert tuple(x.shape) == (2, 3) and str(x.dtype) == "torch.int64"
    assert x[0].tolist() == [ents["book.o"], 0, ents["living_room.r"]]
    with pytest.raises(UnknownNameError):
        filled.to_id_tensors(ents, rels)  # other relations are not in the table


def test_import_household_graph_tsv(kb):
    n = kb.import_file(THOR_U_DIR / "train.tsv")
    assert n == len(read_tsv(THOR_U_DIR / "train.tsv")) == kb.count_facts(session=0, source="prior")
    assert kb.import_file(THOR_U_DIR / "train.tsv") == 0  # nothing stored twice


def test_import_tsv_bad_line_names_file_and_line_and_writes_nothing(kb, tmp_path):
    path = tmp_path / "bad.tsv"
    path.write_text("mug.o\tObjInRoom\tkitchen.r\nbook.o\tObjInRom\tliving_room.r\n")
    with pytest.raises(DataFileError) as err:
        kb.import_file(path)
    assert err.value.line == 2 and "ObjInRoom" in str(err.value) and str(path) in str(err.value)
    path.write_text("mug.o\tObjInRoom\n")
    with pytest.raises(DataFileError, match="3 tab-separated"):
        kb.import_file(path)
    assert kb.count_facts() == 0


def test_import_tsv_into_a_session(kb, tmp_path):
    path = tmp_path / "s2.tsv"
    path.write_text("mug.o\tObjInRoom\tkitchen.r\n")
    assert kb.import_file(path, graph=2) == 1
    assert kb.facts_per_session() == {2: 1} and kb.facts_per_source() == {"human-confirmed": 1}


def test_import_turtle_ntriples_trig(kb, tmp_path):
    ttl = tmp_path / "a.ttl"
    ttl.write_text("@prefix ent: <https://w3id.org/bt-robot/entity/> .\n@prefix bt: <https://w3id.org/bt-robot/ns#> .\n"
                   "ent:mug.o bt:ObjInRoom ent:kitchen.r .\n")
    assert kb.import_file(ttl) == 1
    nt = tmp_path / "b.nt"
    nt.write_text("<https://w3id.org/bt-robot/entity/cup.o> <https://w3id.org/bt-robot/ns#ObjInRoom> "
                  "<https://w3id.org/bt-robot/entity/kitchen.r> .\n")
    assert kb.import_file(nt, graph=1) == 1
    trig = tmp_path / "c.trig"
    trig.write_text("<urn:x:g> { <urn:x:a> <urn:x:b> \"c\" . }\n")
    assert kb.import_file(trig) == 1
    got = kb.query("SELECT ?g ?s WHERE { GRAPH ?g { ?s ?p ?o } } ORDER BY ?g")
    assert {(str(g), str(s)) for g, s in got.rows} == {
        ("https://w3id.org/bt-robot/graph/prior", "https://w3id.org/bt-robot/entity/mug.o"),
        ("https://w3id.org/bt-robot/graph/session/1", "https://w3id.org/bt-robot/entity/cup.o"),
        ("urn:x:g", "urn:x:a")}


def test_malformed_turtle_gives_file_and_line(kb, tmp_path):
    path = tmp_path / "bad.ttl"
    path.write_text("@prefix bt: <https://w3id.org/bt-robot/ns#> .\n\nbt:a bt:b bt:c .\nbt:a bt:b .\n")
    with pytest.raises(DataFileError) as err:
        kb.import_file(path)
    assert err.value.line == 4 and str(path) in str(err.value)
    assert len(kb.query("SELECT * WHERE { GRAPH ?g { ?s ?p ?o } }")) == 0


def test_unknown_file_type(kb, tmp_path):
    path = tmp_path / "x.json"
    path.write_text("{}")
    with pytest.raises(Exception, match="unknown file type"):
        kb.import_file(path)


def test_prior_facts_can_be_read_back_as_facts(kb):
    kb.add_prior([("mug.o", "ObjInRoom", "kitchen.r")])
    (f,) = kb.facts_about("mug.o")
    assert f == Fact("mug.o", "ObjInRoom", "kitchen.r", "prior", 0)
