"""``bt-robot sparql`` on a run directory and a KB directory."""

from __future__ import annotations

import json

import pytest

from bt_robot import cli
from bt_robot.kb import Fact, KnowledgeBase

from .conftest import obs


@pytest.fixture
def run_dir(tmp_path):
    with KnowledgeBase.open(tmp_path / "run" / "kb") as kb:
        kb.begin_session(1)
        kb.record_observation(obs("mug_2", "mug.o", "countertop_1", "countertop.l", 0))
        kb.add_fact(Fact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed"))
    return tmp_path / "run"


NOW = "SELECT ?i ?loc WHERE { GRAPH g:current { ?i bt:location ?loc } }"
COUNT = "SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?h bt:ObjInRoom ?t } }"


def count(run_dir) -> int:
    with KnowledgeBase.open(run_dir / "kb", create=False) as kb:
        return int(kb.query(COUNT).rows[0][0])


def test_table_shortens_iris(run_dir, capsys):
    assert cli.main(["sparql", str(run_dir), NOW]) == 0
    out = capsys.readouterr().out
    assert "mug_2" in out and "countertop_1" in out and "https://" not in out and "(1 row)" in out


def test_json_csv_and_kb_dir(run_dir, capsys):
    assert cli.main(["sparql", str(run_dir / "kb"), NOW, "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["results"]["bindings"][0]["i"]["value"].endswith("/instance/mug_2")
    assert cli.main(["sparql", str(run_dir), "ASK { GRAPH ?g { ent:mug.o bt:ObjInRoom ent:kitchen.r } }", "--format", "csv"]) == 0
    assert capsys.readouterr().out.splitlines() == ["boolean", "true"]


def test_query_from_file_construct(run_dir, tmp_path, capsys):
    q = tmp_path / "q.rq"
    q.write_text("CONSTRUCT { ?h bt:ObjInRoom ?t } WHERE { GRAPH ?g { ?h bt:ObjInRoom ?t } }")
    assert cli.main(["sparql", str(run_dir), "-f", str(q)]) == 0
    assert "mug.o" in capsys.readouterr().out


def test_malformed_sparql_exit_2_with_position(run_dir, capsys):
    assert cli.main(["sparql", str(run_dir), "SELECT ?x WHERE { ?x ?y }"]) == 2
    err = capsys.readouterr().err
    assert "line 1, column" in err and "^" in err


def test_update_needs_write(run_dir, capsys):
    update = "DELETE WHERE { GRAPH ?g { ?h bt:ObjInRoom ?t } }"
    assert cli.main(["sparql", str(run_dir), update]) == 2
    assert "--write" in capsys.readouterr().err
    assert count(run_dir) == 1
    assert cli.main(["sparql", str(run_dir), "DELETE WHERE { GRAPH ?g { ?h bt:ObjInRoom ?t  }", "--write"]) == 2
    assert count(run_dir) == 1  # malformed update: nothing written
    assert cli.main(["sparql", str(run_dir), update, "--write"]) == 0
    assert count(run_dir) == 0


def test_no_kb_here(tmp_path, capsys):
    assert cli.main(["sparql", str(tmp_path), "ASK {}"]) == 2
    assert "holds no knowledge base" in capsys.readouterr().err
