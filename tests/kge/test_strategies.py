"""Every strategy runs two tiny sessions; replay forgets less than finetune."""

from __future__ import annotations

import pytest
from kge_testdata import grid_graph, tiny_config

from bt_robot.errors import UserError
from bt_robot.kge import ALL_STRATEGIES, ContinualLearner, parse_strategy


@pytest.mark.parametrize("strategy", ALL_STRATEGIES)
def test_two_sessions(strategy: str) -> None:
    learner = ContinualLearner(tiny_config(strategy=strategy, epochs=4, replay_size=8))
    a, b = grid_graph("a"), grid_graph("b")
    r1 = learner.learn_session(a, a[:4])
    r2 = learner.learn_session(b, b[:4])
    assert (r1.session, r2.session) == (1, 2)
    assert r2.n_new_entities == len({x for h, _, t in b for x in (h, t)})
    assert len(r2.loss) == r2.epochs_run
    m = learner.evaluate(a + b, a + b)
    assert 0 < m.mrr <= 1
    if strategy == "offline":
        assert r2.n_train_triples == len(set(a + b))


def test_parse_strategy() -> None:
    assert parse_strategy("replay+ewc") == ("replay", ["ewc"])
    assert parse_strategy("l2") == ("finetune", ["l2"])
    with pytest.raises(UserError):
        parse_strategy("replay+finetune")
    with pytest.raises(UserError):
        parse_strategy("magic")


def _forgetting(strategy: str) -> float:
    """MRR drop on session 1 after session 2 reuses the same entities with contradicting facts."""
    objs = [f"o{i}.o" for i in range(12)]
    rooms = [f"r{i}.r" for i in range(4)]
    s1 = [(o, "InRoom", rooms[i % 4]) for i, o in enumerate(objs)] + [(o, "Near", objs[(i + 1) % 12]) for i, o in enumerate(objs)]
    new = [f"p{i}.o" for i in range(24)]
    s2 = [(o, "Near", objs[(i + 5) % 12]) for i, o in enumerate(objs)] + [(p, "InRoom", rooms[0]) for p in new]
    learner = ContinualLearner(tiny_config(strategy=strategy, dim=32, epochs=60, patience=60, lr=0.2,
                                           replay_size=100, reg_weight=0.0, valid_scope="session"))
    learner.learn_session(s1, s1)
    before = learner.evaluate(s1[:12], s1 + s2).mrr
    learner.learn_session(s2, s2)
    after = learner.evaluate(s1[:12], s1 + s2).mrr
    return before - after


def test_finetune_forgets_more_than_replay() -> None:
    ft, rp = _forgetting("finetune"), _forgetting("replay")
    assert ft > 0.03
    assert ft > rp + 0.03
