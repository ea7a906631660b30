"""Every registered training mode, loss and weight penalty trains; the fast path covers exactly
the softmax-over-every-entity ones; the config's names are the registries'."""

from __future__ import annotations

import ast
import itertools
import math
from pathlib import Path

import pytest
from kge_testdata import grid_graph, tiny_config

from bt_robot.kge import ContinualLearner, KGEConfig, config
from bt_robot.kge.fast import covers
from bt_robot.kge.objectives import LOSSES, PENALTIES, TRAININGS, objective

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


def _string_dispatch(path: Path) -> list[str]:
    """``x == "name"`` / ``x != "name"`` / ``x in ("a", "b")`` comparisons in a module."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if not isinstance(node, ast.Compare):
            continue
        for op, right in zip(node.ops, node.comparators):
            left_right = [node.left, right]
            if isinstance(op, (ast.Eq, ast.NotEq)) and any(isinstance(x, ast.Constant) and isinstance(x.value, str)
                                                           for x in left_right):
                found.append(f"{path.name}:{node.lineno}")
            if (isinstance(op, (ast.In, ast.NotIn)) and isinstance(right, (ast.Tuple, ast.List, ast.Set))
                    and all(isinstance(x, ast.Constant) and isinstance(x.value, str) for x in right.elts)):
                found.append(f"{path.name}:{node.lineno}")
    return found


def test_no_string_dispatch_is_left_in_kge(tmp_path: Path) -> None:
    """Models, training modes, losses, penalties, data parts and optimisers are registered classes;
    two-valued settings are enums (kge/config.py), sides kge.triples.Side."""
    kge = Path(__file__).resolve().parents[2] / "bt_robot" / "kge"
    assert sum((_string_dispatch(p) for p in sorted(kge.rglob("*.py"))), []) == []
    probe = tmp_path / "probe.py"  # the scan finds them where they are
    probe.write_text('if cfg.training == "1n":\n    pass\nok = side in ("tail", "head")\nfor n in ("a", "b"):\n    pass\n')
    assert _string_dispatch(probe) == ["probe.py:1", "probe.py:3"]


def test_data_parts_are_the_strategy_names() -> None:
    from bt_robot.kge.data_parts import REGISTRY
    from bt_robot.kge.strategy_names import DATA_PARTS, parse_strategy

    assert DATA_PARTS == tuple(REGISTRY) == ("finetune", "offline", "replay")
    assert [REGISTRY[n].reinitialise for n in DATA_PARTS] == [False, True, False]
    assert parse_strategy("replay+ewc") == ("replay", ["ewc"])
