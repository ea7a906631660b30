"""The fault-injection benchmark's short version: three SIGKILLs at random moments, a resume after
each, and nothing lost, doubled or merged (bench/bench_faults.py runs it with 20 or more)."""

import importlib.util
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

BENCH = Path(__file__).resolve().parents[1] / "bench" / "bench_faults.py"


def _bench():
    spec = importlib.util.spec_from_file_location("bench_faults", BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_three_kills_lose_double_and_merge_nothing(tmp_path):
    mod = _bench()
    # the default apartment, three sessions: a run long enough for three kills (the small scene's
    # three sessions took 1.4 s once a tick cost what changed, and the third kill often found the run done)
    res = mod.bench(kills=3, seed=7, sessions=3, facts_per_session=6, run_dir=tmp_path / "run",
                    log_path=tmp_path / "output.log", scene="default")
    assert res["kills"] == 3, res
    assert res["final_rc"] == 0 and res["sessions_done"] == 3, res
    assert res["facts_printed"] > 0  # the measure had something to measure
    assert res["facts_lost"] == 0, res["lost"]
    assert res["facts_doubled"] == 0, res["check"]
    assert res["answers_merged"] == 0 and res["provenance_problems"] == 0, res["check"]
    assert res["sessions_problems"] == 0, res["check"]
    assert res["worst_after_a_kill"] == {"merged": 0, "doubled": 0, "provenance": 0}
