"""The prior cache (bt_robot.prior_cache): session 0 read back only where it would train the same."""

import json

import pytest
import torch

from bt_robot import builders, prior_cache
from bt_robot.config import RunConfig, load_config
from bt_robot.ontology import default_ontology

ONT = default_ontology()


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("BT_ROBOT_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("BT_ROBOT_PRIOR_CACHE", raising=False)
    return tmp_path / "cache" / "prior"


@pytest.fixture(scope="module")
def data():
    settings = builders.checked_settings(RunConfig(scene="small", seed=3).validate())
    thor = builders.household_graph()
    kge = settings.kge.__class__.from_dict({**settings.kge.as_dict(), "epochs": 3})
    return kge, thor["train"][:300], thor["valid"][:40], sorted(set(thor["train"]) | set(thor["valid"]))


def fresh(kge):
    return builders.build_learner(kge, ONT, None, lambda s: None)


def test_what_was_stored_is_read_back_whole_and_trains_on_as_the_original(cache, data):
    kge, train, valid, filt = data
    a = fresh(kge)
    digest = prior_cache.key(a, train, valid, filt)
    assert prior_cache.load(digest) is None  # nothing yet
    a.learn_session(train, valid=valid, filter_triples=filt)
    prior_cache.store(digest, a)
    b = fresh(kge)
    assert prior_cache.key(b, train, valid, filt) == digest  # a new learner of the same settings: the same key
    prior_cache.adopt(b, prior_cache.load(digest))
    assert b.session == 1 and b.entities == a.entities and len(b.history) == 1
    for (n, p), (_, q) in zip(a.model.named_parameters(), b.model.named_parameters()):
        assert torch.equal(p, q), n
    assert torch.equal(a.gen.get_state(), b.gen.get_state())
    # the next session of each: the same losses, the same model
    more = train[:50]
    ra, rb = a.learn_session(more, valid=valid, filter_triples=filt), b.learn_session(more, valid=valid, filter_triples=filt)
    assert ra.loss == rb.loss and ra.valid_mrr == rb.valid_mrr
    assert all(torch.equal(p, q) for p, q in zip(a.model.parameters(), b.model.parameters()))


def test_anything_that_changes_the_training_changes_the_key(data):
    kge, train, valid, filt = data
    base = prior_cache.key(fresh(kge), train, valid, filt)
    assert prior_cache.key(fresh(kge), train[:-1], valid, filt) != base
    assert prior_cache.key(fresh(kge), train[::-1], valid, filt) != base  # the order the batches see
    assert prior_cache.key(fresh(kge), train, valid[:-1], filt) != base
    assert prior_cache.key(fresh(kge), train, valid, filt[:-1]) != base
    other = kge.__class__.from_dict({**kge.as_dict(), "seed": kge.seed + 1})
    assert prior_cache.key(fresh(other), train, valid, filt) != base
    lr = kge.__class__.from_dict({**kge.as_dict(), "lr": kge.lr * 2})
    assert prior_cache.key(fresh(lr), train, valid, filt) != base


def test_a_damaged_or_foreign_entry_is_not_read_and_is_replaced(cache, data):
    kge, train, valid, filt = data
    a = fresh(kge)
    digest = prior_cache.key(a, train, valid, filt)
    a.learn_session(train, valid=valid, filter_triples=filt)
    prior_cache.store(digest, a)
    state = cache / digest / "state.pt"
    raw = bytearray(state.read_bytes())
    raw[len(raw) // 2] ^= 0xFF  # one flipped byte, somewhere in the tables
    state.write_bytes(bytes(raw))
    assert prior_cache.load(digest) is None
    prior_cache.store(digest, a)  # replaced: entry.json kept, the state good again
    assert prior_cache.load(digest) is not None
    meta = cache / digest / "entry.json"
    meta.write_text(json.dumps({**json.loads(meta.read_text()), "key": "0" * 64}))
    assert prior_cache.load(digest) is None
    assert not [p for p in cache.iterdir() if p.name.startswith(".")]  # no temporary folder left


def test_it_is_off_with_bt_robot_prior_cache_0(cache, data, monkeypatch):
    kge, train, valid, filt = data
    a = fresh(kge)
    digest = prior_cache.key(a, train, valid, filt)
    a.learn_session(train, valid=valid, filter_triples=filt)
    monkeypatch.setenv("BT_ROBOT_PRIOR_CACHE", "0")
    prior_cache.store(digest, a)
    assert not (cache / digest).exists()


@pytest.mark.slow
def test_a_second_run_of_the_same_settings_reads_session_0_back_and_records_the_same(cache, tmp_path):
    from bt_robot.robot import run_robot

    cfg = {"scene": "small", "sessions": 1, "seed": 11, "max_ticks": 40, "world": {"render": False}}
    logs: dict[str, list[str]] = {"a": [], "b": []}
    for name in ("a", "b"):
        run_robot(load_config(None, cfg), tmp_path / name, log=logs[name].append)
    assert not any("prior cache" in s for s in logs["a"]) and len(list(cache.iterdir())) == 1
    assert any("read back from the prior cache" in s for s in logs["b"])
    first = [json.loads((tmp_path / n / "sessions.jsonl").read_text().splitlines()[0]) for n in ("a", "b")]
    assert first[0]["loss"] and first[0].pop("train_seconds") is not None and first[1].pop("train_seconds") is not None
    assert first[0] == first[1]  # losses, validation curve, exam scores: as trained
    for n in ("qa.jsonl", "facts.jsonl"):
        assert (tmp_path / "a" / n).read_bytes() == (tmp_path / "b" / n).read_bytes(), n
