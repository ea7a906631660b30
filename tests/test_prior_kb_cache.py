"""bt_robot.prior_kb_cache: a new run's KB that loads the quads an earlier new run's prior graph
wrote holds the same quads as one that took the prior triples; another prior, a damaged entry or
the cache turned off take the triples."""

from __future__ import annotations

from pathlib import Path

import pytest

from bt_robot import prior_kb_cache
from bt_robot.cli import main
from bt_robot.kb import KnowledgeBase
from bt_robot.ontology import default_ontology

PRIOR = [("mug.o", "ObjInRoom", "kitchen.r"), ("book.o", "ObjInRoom", "living_room.r"),
         ("apple.o", "ObjOnLoc", "countertop.l")]


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("BT_ROBOT_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("BT_ROBOT_PRIOR_KB_CACHE", raising=False)
    return tmp_path / "cache" / "prior_kb"


def _quads(kb_dir: Path) -> list[str]:
    with KnowledgeBase.open(kb_dir, default_ontology()) as kb:
        return sorted(str(q) for q in kb._backend.ox)


def _kept(tmp_path: Path, prior=PRIOR) -> tuple[str, Path]:
    onto = default_ontology()
    digest = prior_kb_cache.key(prior, onto)
    src = tmp_path / "first" / "kb"
    with KnowledgeBase.open(src, onto) as kb:
        kb.add_prior(prior)
        prior_kb_cache.store(kb, digest)
    return digest, src


def test_loaded_quads_are_those_add_prior_writes(cache: Path, tmp_path: Path) -> None:
    digest, src = _kept(tmp_path)
    assert (cache / digest / "entry.json").is_file()
    new = tmp_path / "second" / "kb"
    with KnowledgeBase.open(new, default_ontology()) as kb:
        before = kb.fact_rows()
        assert before == [] and prior_kb_cache.load(kb, digest)
        assert kb.count_facts(source="prior") == len(PRIOR) and kb.current_session == 0
        assert sorted(r[:3] for r in kb.fact_rows()) == sorted(PRIOR)  # the rows read before are not kept
    assert _quads(new) == _quads(src) and len(_quads(new)) == 7 * len(PRIOR)


def test_another_prior_a_damaged_entry_or_the_cache_off_are_not_loaded(cache: Path, tmp_path: Path,
                                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    digest, _ = _kept(tmp_path)
    other = prior_kb_cache.key(PRIOR[:2], default_ontology())
    with KnowledgeBase.open(tmp_path / "a" / "kb", default_ontology()) as kb:
        assert other != digest and not prior_kb_cache.load(kb, other)
        monkeypatch.setenv("BT_ROBOT_PRIOR_KB_CACHE", "0")
        assert not prior_kb_cache.load(kb, digest)
        monkeypatch.delenv("BT_ROBOT_PRIOR_KB_CACHE")
        text = cache / digest / prior_kb_cache.QUADS
        text.write_bytes(text.read_bytes().replace(b"kitchen", b"kitchem"))
        assert not prior_kb_cache.load(kb, digest)
        assert kb.count_facts() == 0  # nothing was written
    _kept(tmp_path / "again")  # a damaged entry is replaced by the next store
    with KnowledgeBase.open(tmp_path / "b" / "kb", default_ontology()) as kb:
        assert prior_kb_cache.load(kb, digest)


def test_a_run_from_the_kept_prior_says_and_stores_what_one_that_wrote_it_does(
        cache: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    args = ["run", "--no-render", "--scene", "small", "--sessions", "1", "--max-ticks", "1", "--seed", "3"]
    logs, quads = [], []
    for name in ("cold", "warm"):
        if name == "warm":  # the prior graph loaded, not written
            monkeypatch.setattr(KnowledgeBase, "add_prior", lambda *a, **k: pytest.fail("the prior written again"))
        assert main(args + ["--run-dir", str(tmp_path / name)]) == 3
        logs.append([line for line in capsys.readouterr().out.splitlines()
                     if not line.startswith(("done:", "session 0: the same", "== session 0"))])
        quads.append(_quads(tmp_path / name / "kb"))
        assert len(list(cache.iterdir())) == 1
    assert any("into the prior graph" in line for line in logs[1])
    assert [line.replace(str(tmp_path / "warm"), "RUN") for line in logs[1]] == \
        [line.replace(str(tmp_path / "cold"), "RUN") for line in logs[0]]
    prior_cold = [q for q in quads[0] if "graph/prior" in q]
    assert prior_cold and prior_cold == [q for q in quads[1] if "graph/prior" in q]
