"""The Optuna study chooses on the validation split only, re-runs the same, and the train command
evaluates the chosen setting on test once per seed."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from kge_testdata import grid_graph, tiny_config

from bt_robot.cli import main
from bt_robot.kge.tuning import tune

pytest.importorskip("optuna")


def test_the_study_reruns_the_same_and_picks_the_best_valid_trial() -> None:
    g = grid_graph("a", 10)
    train, valid = g, g[::4]
    names = sorted({x for h, _, t in g for x in (h, t)})
    runs = [tune(tiny_config(epochs=4, strategy="finetune"), train, valid, g, names, 3, sampler_seed=1) for _ in range(2)]
    a, b = ([(r["params"], r["valid_mrr"]) for r in run["trials"]] for run in runs)
    assert a == b and len(a) == 3 and len({json.dumps(p, sort_keys=True) for p, _ in a}) == 3
    assert runs[0]["best"]["valid_mrr"] == max(m for _, m in a)
    assert "test" in runs[0]["selected_on"] and runs[0]["fixed"]["model"] == "analogy"


def test_train_tune_writes_the_study_and_tests_the_choice_once_per_seed(tmp_path: Path) -> None:
    d = tmp_path / "g"
    d.mkdir()
    g = grid_graph("a", 12) + grid_graph("b", 12)
    for name, part in (("train", g), ("valid", g[::5]), ("test", g[1::5])):
        (d / f"{name}.tsv").write_text("".join("\t".join(t) + "\n" for t in part))
    out = tmp_path / "study.json"
    rc = main(["train", "--train", str(d / "train.tsv"), "--valid", str(d / "valid.tsv"), "--test", str(d / "test.tsv"),
               "--epochs", "3", "--quiet", "--tune", "2", "--tune-out", str(out), "--seeds", "2", "--seed", "5"])
    study = json.loads(out.read_text())
    assert rc == 0 and len(study["trials"]) == 2 and study["evaluated"]["seeds"] == [5, 6]
    assert len(study["evaluated"]["test"]) == 2 and len(study["evaluated"]["valid"]) == 2
    assert study["best"]["params"]["dim"] in (50, 100, 200, 400)
    assert main(["train", "--train", str(d / "train.tsv"), "--tune", "2"]) != 0  # no validation split to choose on
