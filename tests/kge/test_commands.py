"""bt-robot train and bt-robot experiment sessions on a tiny graph."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest
from kge_testdata import grid_graph

from bt_robot.cli import main
from bt_robot.experiments.sessions import split_sessions


def _dataset(tmp_path: Path) -> Path:
    d = tmp_path / "g"
    d.mkdir()
    g = grid_graph("a", 12) + grid_graph("b", 12)
    for name, part in (("train", g), ("valid", g[::5]), ("test", g[1::5])):
        (d / f"{name}.tsv").write_text("".join("\t".join(t) + "\n" for t in part))
    return d


def _sessions(tmp_path: Path, *flags: str) -> tuple[int, Path]:
    """``bt-robot experiment sessions`` on the tiny dataset, quiet, dim 8: (exit code, --out)."""
    out = tmp_path / "out"
    rc = main(["experiment", "sessions", "--dataset", str(_dataset(tmp_path)), "--dim", "8", *flags,
               "--out", str(out), "--quiet"])
    return rc, out


def test_train_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    d = _dataset(tmp_path)
    rc = main(["train", "--train", str(d / "train.tsv"), "--valid", str(d / "valid.tsv"), "--test",
               str(d / "test.tsv"), "--dim", "8", "--epochs", "3", "--model-dir", str(tmp_path / "m"),
               "--per-relation", "--type-constrained"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "epoch   1/3" in out and "Hits@10" in out and "InRoom" in out
    assert out.startswith("training on ") and "the model needs about" in out  # said before the first epoch
    assert (tmp_path / "m" / "state.pt").is_file()


@pytest.mark.parametrize("by", ["triples", "entities", "relations"])
def test_split_sessions(by: str) -> None:
    g = grid_graph("a", 12) + grid_graph("b", 12)
    sessions, stats, dropped = split_sessions(g, g[::5], g[1::5], 3, by, seed=1)
    assert len(sessions) == 3 and sum(len(s.train) for s in sessions) == len(g)
    assert stats[-1].entity_coverage == 1.0
    seen: set[str] = set()
    for s in sessions:
        seen |= {x for h, _, t in s.train for x in (h, t)}
        assert all(h in seen and t in seen for h, _, t in s.test)
    again, _, _ = split_sessions(g, g[::5], g[1::5], 3, by, seed=1)
    assert [s.train for s in again] == [s.train for s in sessions]


def test_experiment_sessions_all(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc, out = _sessions(tmp_path, "--split", "entity", "--sessions", "2", "--strategy", "all", "--epochs", "3")
    assert rc == 0
    for f in ("comparison.md", "comparison.csv", "comparison.png", "finetune/matrix_mrr.csv", "replay_ewc/results.md",
              "offline/curves.png", "offline/matrices.png", "l2/metrics.json"):
        assert (out / f).is_file(), f
    text = (out / "finetune" / "matrix_mrr.csv").read_text().splitlines()
    assert text[0] == "after_session,test_S1,test_S2" and text[1].endswith(",")  # upper triangle empty
    assert "| offline |" in capsys.readouterr().out


def test_command_parsers_do_not_import_torch() -> None:
    import subprocess
    import sys

    code = ("import argparse, sys\n"
            "from bt_robot.commands import train, experiment\n"
            "for m in (train, experiment):\n"
            "    m.add_arguments(argparse.ArgumentParser())\n"
            "print('torch' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_experiment_sessions_seeds(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc, out = _sessions(tmp_path, "--sessions", "2", "--strategy", "replay", "--seeds", "2", "--epochs", "2")
    assert rc == 0
    assert (out / "seed0" / "matrix_mrr.csv").is_file() and (out / "seed1" / "matrix_mrr.csv").is_file()
    table = (out / "comparison_seeds.md").read_text()
    assert "| replay |" in table and "±" in table


def test_experiment_sessions_continual_flags(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import bt_robot.experiments.sessions as sessions_mod

    seen = []
    real = sessions_mod.run_protocol
    monkeypatch.setattr(sessions_mod, "run_protocol", lambda s, cfg, *a, **k: seen.append(cfg) or real(s, cfg, *a, **k))
    rc, out = _sessions(tmp_path, "--sessions", "2", "--epochs", "3", "--strategy", "replay+distill",
                        "--replay-per-epoch", "3", "--distill-queries", "random", "--distill-over", "earlier",
                        "--distill-every", "3", "--distill-mode", "batch", "--warm-patience", "1",
                        "--warm-batch-size", "4", "--warm-eval-every", "2", "--session-lr-reset", "0.5",
                        "--cl-weight", "0.7")
    assert rc == 0 and (out / "metrics.json").is_file()
    (cfg,) = seen
    assert (cfg.replay_per_epoch, cfg.distill_queries, cfg.distill_over, cfg.distill_every, cfg.distill_mode,
            cfg.warm_patience, cfg.warm_batch_size, cfg.warm_eval_every, cfg.session_lr_reset,
            cfg.cl_weight) == (3, "random", "earlier", 3, "batch", 1, 4, 2, 0.5, 0.7)


def _parsers(parser: argparse.ArgumentParser) -> list[argparse.ArgumentParser]:
    """``parser`` and every sub-command's parser below it."""
    out = [parser]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for p in action.choices.values():
                out += _parsers(p)
    return out


def test_no_parser_takes_an_abbreviation(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``train --model complex`` once trained ANALOGY into --model-dir complex; now every parser
    refuses an abbreviated option, and --model takes only a registered model's name."""
    from bt_robot.cli import build_parser

    parsers = _parsers(build_parser())
    assert len(parsers) > 10 and [p.prog for p in parsers if p.allow_abbrev] == []
    d = _dataset(tmp_path)
    with pytest.raises(SystemExit):
        main(["train", "--train", str(d / "train.tsv"), "--model-d", str(tmp_path / "m")])
    assert "unrecognized arguments: --model-d" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["train", "--train", str(d / "train.tsv"), "--model", "complx"])
    assert "invalid choice: 'complx'" in capsys.readouterr().err
    rc = main(["train", "--train", str(d / "train.tsv"), "--test", str(d / "test.tsv"), "--dim", "8", "--epochs", "2",
               "--model", "complex", "--quiet", "--model-dir", str(tmp_path / "cx")])
    assert rc == 0 and '"model": "complex"' in (tmp_path / "cx" / "config.json").read_text()
