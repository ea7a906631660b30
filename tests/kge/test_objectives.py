"""Every registered training mode, loss and weight penalty trains; the fast path covers exactly
the softmax-over-every-entity ones; the config's names are the registries'."""

from __future__ import annotations

import itertools
import math

import pytest

from bt_robot.kge import ContinualLearner, KGEConfig, config
from bt_robot.kge.fast import covers
from bt_robot.kge.objectives import LOSSES, PENALTIES, TRAININGS, objective

from kge_testdata import grid_graph, tiny_config

COMBINATIONS = list(itertools.product(TRAININGS, LOSSES, PENALTIES))


@pytest.mark.parametrize(("training", "loss", "penalty"), COMBINATIONS)
def test_every_combination_trains(training: str, loss: str, penalty: str) -> None:
    learner = ContinualLearner(tiny_config(training=training, loss=loss, regulariser=penalty, epochs=12, patience=12,
                                           strategy="finetune"))
    res = learner.learn_session(grid_graph("a"))
    assert all(math.isfinite(x) for x in res.loss) and res.loss[-1] < res.loss[0]


def test_the_fast_path_covers_exactly_the_softmax_losses_over_every_entity() -> None:
    covered = {(t, lo, p) for t, lo, p in COMBINATIONS
               if covers(True, 0.0, objective(KGEConfig(training=t, loss=lo, regulariser=p)), 0.01)}
    assert covered == {(t, "ce", p) for t in ("1n", "kvsall") for p in ("n3", "none")}
    assert covers(True, 0.0, objective(KGEConfig(regulariser="l2")), 0.0)  # a penalty of weight 0 is none
    assert not covers(False, 0.0, objective(KGEConfig()), 0.01) and not covers(True, 0.1, objective(KGEConfig()), 0.01)


def test_config_names_are_the_registries() -> None:
    assert config.TRAININGS == ("1n", "kvsall", "negative") == tuple(TRAININGS)
    assert config.LOSSES == ("ce", "bce") == tuple(LOSSES)
    assert config.REGULARISERS == ("n3", "l2", "none") == tuple(PENALTIES)
