"""Every registered continual regulariser runs: it trains a session after a first one, its
penalty is non-zero once the model has moved, and its state survives a save / load."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import torch
from kge_testdata import grid_graph, tiny_config

from bt_robot.errors import UserError
from bt_robot.kge import ALL_STRATEGIES, ContinualLearner, KGEConfig, parse_strategy
from bt_robot.kge.regularisers import REGISTRY, Regulariser, Settings, register

DOCS = Path(__file__).resolve().parents[2] / "docs" / "kge.md"


@pytest.mark.parametrize("name", sorted(REGISTRY))
@pytest.mark.parametrize("data", ["finetune", "replay"])
def test_every_registered_regulariser_trains_and_penalises(name: str, data: str, tmp_path: Path) -> None:
    learner = ContinualLearner(tiny_config(strategy=f"{data}+{name}", epochs=4, replay_size=10))
    assert [r.name for r in learner.strategy.regularisers] == [name]
    assert learner.strategy.penalty_fn() is None  # nothing to hold before the first session
    a, b = grid_graph("a"), grid_graph("b")
    learner.learn_session(a, a[:4])
    learner.save(tmp_path)
    penalty = learner.strategy.penalty_fn()
    assert penalty is not None
    with torch.no_grad():  # at the anchor itself every penalty is zero; moved, none is
        learner.model.ent.add_(0.05 * torch.randn(learner.model.ent.shape, generator=torch.Generator().manual_seed(1)))
    value = penalty(learner.model)
    assert value.requires_grad and float(value.detach()) > 0
    back = ContinualLearner.load(tmp_path)
    assert back.strategy.regulariser(name).state_dict().keys() == learner.strategy.regulariser(name).state_dict().keys()
    res = back.learn_session(b + a[:6], b[:4])  # a session with the penalty
    assert res.epochs_run > 0 and all(x == x for x in res.loss)


def test_names_strategies_and_validation_read_the_registry() -> None:
    assert set(REGISTRY) == {"l2", "ewc", "distill"}
    for name in REGISTRY:
        assert name in ALL_STRATEGIES and f"replay+{name}" in ALL_STRATEGIES
        assert parse_strategy(f"replay+{name}") == ("replay", [name])

    class Nothing(Regulariser):
        name = "nothing"
        summary = "zero"

        def penalty(self, model):  # type: ignore[no-untyped-def]
            return model.ent.new_zeros(())

    with pytest.raises(UserError):
        KGEConfig(strategy="replay+nothing")
    register(Nothing)  # one class is all a new regulariser needs
    try:
        assert KGEConfig(strategy="replay+nothing").strategy == "replay+nothing"
        learner = ContinualLearner(tiny_config(strategy="replay+nothing", epochs=2))
        assert isinstance(learner.strategy.regularisers[0], Nothing)
        assert learner.strategy.regularisers[0].settings == Settings(weight=1.0)
        with pytest.raises(ValueError):
            register(Nothing)  # one name, one entry
    finally:
        REGISTRY.pop("nothing", None)


def test_docs_table_lists_exactly_the_registered_regularisers() -> None:
    text = DOCS.read_text()
    table = text[text.index("| strategy | trains a session on | penalty |"):]
    table = table[: table.index("\n\n")]
    names = re.findall(r"^\| `([a-z0-9_]+)` \|", table, flags=re.M)
    assert [n for n in names if n not in ("finetune", "offline", "replay")] == list(REGISTRY)
