"""bt_robot.plot_cache: plots drawn before from the same figures are written again, the same bytes
as a drawing, without matplotlib; other figures, other code or a damaged entry are drawn."""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from pathlib import Path

import pytest

from bt_robot import plot_cache, report

RECORDS = [
    {"session": 0, "prior": True, "train_facts": 786, "epochs": 3, "loss": [4.9, 3.0, 2.4], "valid_mrr": [0.40, 0.49, 0.50],
     "home_exam": {"mrr": 0.56, "hits10": 0.83, "n": 208}, "thor_u_test": {"mrr": 0.56, "hits10": 0.78, "n": 368},
     "train_seconds": 0.04, "confirmed_share": None},
    {"session": 1, "questions": 36, "confirmed_share": 0.5, "confirmed_of_asked": 0.25, "confirmed_of_findable": 0.1,
     "findable_questions": 20, "loss": [2.9, 2.4], "valid_mrr": [0.51, 0.52], "home_exam": {"mrr": 0.57, "hits10": 0.80},
     "thor_u_test": {"mrr": 0.55, "hits10": 0.79}, "train_seconds": 0.156},
]


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("BT_ROBOT_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("BT_ROBOT_PLOT_CACHE", raising=False)
    report._draw(_dir(tmp_path / "warm"), RECORDS)  # matplotlib imported once: its font list is there
    return tmp_path / "cache" / "plots"


def _dir(p: Path) -> Path:
    p.mkdir(parents=True, exist_ok=True)
    return p


def _pngs(run_dir: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted((run_dir / "plots").glob("*.png"))}


def test_kept_plots_are_the_bytes_drawn_and_no_drawing_is_made(cache: Path, tmp_path: Path,
                                                                monkeypatch: pytest.MonkeyPatch) -> None:
    drawn = report.plot(_dir(tmp_path / "a"), RECORDS)  # a miss: drawn, kept
    assert [p.name for p in drawn] == list(plot_cache.NAMES) and len(list(cache.iterdir())) == 1
    monkeypatch.setenv("BT_ROBOT_PLOT_CACHE", "0")
    report.plot(_dir(tmp_path / "off"), RECORDS)  # drawn, the cache not read
    monkeypatch.delenv("BT_ROBOT_PLOT_CACHE")
    monkeypatch.setattr(report, "_draw", lambda *a: pytest.fail("drawn, though the same figures were kept"))
    later = copy.deepcopy(RECORDS)
    for r in later:
        r["train_seconds"] = 9.9  # a duration: not drawn, not in the key
    kept = report.plot(_dir(tmp_path / "b"), later)
    assert [p.name for p in kept] == list(plot_cache.NAMES)
    assert _pngs(tmp_path / "b") == _pngs(tmp_path / "a") == _pngs(tmp_path / "off")
    assert all(_pngs(tmp_path / "a").values())


def test_train_seconds_is_not_drawn(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """What the key leaves out (plot_cache.UNDRAWN) changes no pixel."""
    monkeypatch.setenv("BT_ROBOT_PLOT_CACHE", "0")
    report.plot(_dir(tmp_path / "a"), RECORDS)
    other = copy.deepcopy(RECORDS)
    for r in other:
        for k in plot_cache.UNDRAWN:
            r[k] = 123.0
    report.plot(_dir(tmp_path / "b"), other)
    assert _pngs(tmp_path / "a") == _pngs(tmp_path / "b")


def test_other_figures_or_code_are_another_key_and_drawn(cache: Path, tmp_path: Path,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    report.plot(_dir(tmp_path / "a"), RECORDS)
    other = copy.deepcopy(RECORDS)
    other[1]["loss"] = [2.9, 2.0]
    assert plot_cache.key(other) != plot_cache.key(RECORDS)
    report.plot(_dir(tmp_path / "b"), other)
    assert _pngs(tmp_path / "b")["curves.png"] != _pngs(tmp_path / "a")["curves.png"]
    assert len(list(cache.iterdir())) == 2
    monkeypatch.setenv("MPLBACKEND", "Agg")  # matplotlib's environment is in the key
    k_env = plot_cache.key(RECORDS)
    monkeypatch.delenv("MPLBACKEND")
    assert k_env != plot_cache.key(RECORDS)


def test_a_damaged_entry_is_drawn_again_and_replaced(cache: Path, tmp_path: Path) -> None:
    report.plot(_dir(tmp_path / "a"), RECORDS)
    (entry,) = cache.iterdir()
    (entry / "curves.png").write_bytes(b"not a png")
    report.plot(_dir(tmp_path / "b"), RECORDS)
    assert _pngs(tmp_path / "b") == _pngs(tmp_path / "a")
    meta = json.loads((entry / "entry.json").read_text())
    assert plot_cache._whole(entry, meta["key"]) is not None  # whole again


def test_a_kept_plot_spares_the_matplotlib_import(cache: Path, tmp_path: Path) -> None:
    """In a new process, writing kept plots imports no matplotlib."""
    report.plot(_dir(tmp_path / "a"), RECORDS)
    code = ("import json, sys; from pathlib import Path; from bt_robot import report; "
            f"report.plot(Path({str(_dir(tmp_path / 'b'))!r}), json.loads({json.dumps(json.dumps(RECORDS))})); "
            "print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=str(Path(report.__file__).resolve().parents[1]))
    assert out.stdout.strip() == "False"
    assert _pngs(tmp_path / "b") == _pngs(tmp_path / "a")
