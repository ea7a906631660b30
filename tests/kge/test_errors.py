"""Bad input gives a clear message (file:line, counts and examples), never a traceback."""

from __future__ import annotations

from pathlib import Path

import pytest
from kge_testdata import grid_graph, tiny_config

from bt_robot.cli import main
from bt_robot.errors import DataFileError, UnknownNameError, UserError
from bt_robot.kge import ContinualLearner, load_tsv


def _write(path: Path, triples: list[tuple[str, str, str]]) -> Path:
    path.write_text("".join("\t".join(t) + "\n" for t in triples))
    return path


def test_wrong_column_count(tmp_path: Path) -> None:
    p = tmp_path / "bad.tsv"
    p.write_text("a\tr\tb\n# comment\nc\tr\n")
    with pytest.raises(DataFileError) as e:
        load_tsv(p)
    assert f"{p}:3" in str(e.value) and "3 tab-separated columns" in str(e.value) and "found 2" in str(e.value)


def test_empty_split(tmp_path: Path) -> None:
    p = tmp_path / "empty.tsv"
    p.write_text("\n# nothing\n")
    with pytest.raises(DataFileError, match="empty split"):
        load_tsv(p)


def test_unseen_entity_in_test_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tr = _write(tmp_path / "train.tsv", grid_graph("a"))
    te = _write(tmp_path / "test.tsv", [("aobj0.o", "InRoom", "aroom1.r"), ("ghost.o", "InRoom", "aroom1.r")])
    rc = main(["train", "--train", str(tr), "--test", str(te), "--epochs", "2", "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2
    assert "test.tsv" in err and "1 triple(s)" in err and "'ghost.o'" in err and "Traceback" not in err
    rc = main(["train", "--train", str(tr), "--test", str(te), "--epochs", "2", "--quiet", "--unseen", "skip",
               "--dim", "8"])
    assert rc == 0
    assert "MRR" in capsys.readouterr().out


def test_bad_column_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "t.tsv"
    p.write_text("a\tr\tb\tx\n")
    assert main(["train", "--train", str(p)]) == 2
    assert f"{p}:1" in capsys.readouterr().err


def test_unknown_names_in_api() -> None:
    learner = ContinualLearner(tiny_config(strategy="finetune", epochs=2))
    learner.learn_session(grid_graph("a"))
    with pytest.raises(UnknownNameError) as e:
        learner.predict_tails("aobj0.oo", "InRoom")
    assert "aobj0.o" in e.value.suggestions
    with pytest.raises(UnknownNameError):
        learner.predict_heads("aroom0.r", "InRom")
    with pytest.raises(UserError, match="never seen in training"):
        learner.evaluate([("ghost.o", "InRoom", "aroom0.r")])
    with pytest.raises(UserError, match="empty"):
        learner.learn_session([])


@pytest.mark.parametrize("bad, expected", [
    ({"optimiser": "sgd"}, "optimiser"),
    ({"strategy": "forget"}, "strategy"),
    ({"valid_scope": "all"}, "valid_scope='all' is not valid; expected seen or session"),
    ({"regulariser": "l1"}, "regulariser='l1' is not valid; expected n3 or l2 or none"),
    ({"distill_queries": "seen"}, "distill_queries='seen' is not valid; expected buffer or random"),
    ({"distill_over": "new"}, "distill_over='new' is not valid; expected all or earlier"),
    ({"distill_every": 0}, "distill_every=0"),
    ({"warm_patience": -1}, "warm_patience=-1"),
    ({"warm_batch_size": -2}, "warm_batch_size=-2"),
    ({"distill_mode": "both"}, "distill_mode='both' is not valid; expected merged or batch"),
    ({"distill_mode": "merged", "distill_over": "earlier"}, "distill_over='earlier' needs distill_mode='batch'"),
    ({"lr": 0.0}, "lr=0.0 is not valid; expected a number > 0"),
    ({"lr": -0.1}, "lr=-0.1"),
    ({"init_scale": 0}, "init_scale=0"),
    ({"neg_samples": 0}, "neg_samples=0 is not valid; expected an integer >= 1"),
    ({"replay_size": -1}, "replay_size=-1 is not valid; expected an integer >= 0"),
    ({"replay_per_epoch": -5}, "replay_per_epoch=-5 .* \\(0: the whole buffer\\)"),
    ({"threads": -1}, "threads=-1 .* \\(0: by graph size\\)"),
    ({"reg_weight": -0.01}, "reg_weight=-0.01 is not valid; expected a number >= 0"),
    ({"cl_weight": float("nan")}, "cl_weight=nan"),
])
def test_bad_config(bad, expected) -> None:
    with pytest.raises(UserError, match=expected):
        tiny_config(**bad)


def test_zeros_that_mean_something_are_valid_config() -> None:
    tiny_config(replay_size=0, replay_per_epoch=0, threads=0, reg_weight=0.0, cl_weight=0.0)


def test_warm_patience_applies_after_the_first_session() -> None:
    learner = ContinualLearner(tiny_config(strategy="replay", epochs=40, patience=30, warm_patience=1))
    a, b = grid_graph("a"), grid_graph("b")
    r1 = learner.learn_session(a, a[:6])
    r2 = learner.learn_session(b, (a + b)[::3])
    assert r1.epochs_run > 1 + r1.best_epoch or r1.epochs_run == 40
    assert r2.epochs_run <= r2.best_epoch + 1 < 40


def test_warm_batch_size_and_eval_every_apply_after_the_first_session(monkeypatch: pytest.MonkeyPatch) -> None:
    import bt_robot.kge.learner as learner_mod

    seen = []
    real = learner_mod.train
    monkeypatch.setattr(learner_mod, "train", lambda m, o, d, cfg, *a, **k: seen.append(cfg) or real(m, o, d, cfg, *a, **k))
    learner = ContinualLearner(tiny_config(strategy="replay", epochs=2, warm_batch_size=64, warm_eval_every=2,
                                            warm_patience=3))
    learner.learn_session(grid_graph("a"))
    learner.learn_session(grid_graph("b"))
    assert [(c.batch_size, c.eval_every, c.patience) for c in seen] == [(32, 1, 5), (64, 2, 3)]
