"""bt-robot experiment fleet end to end, small: 2 seeds, 1 founder and 1 home that joins, 1 session,
homes of 12 objects and 6 new facts a session (what the experiment computes does not depend on the
sizes; its default sizes are the same code with larger numbers). Seeds 92-93: each founder confirms
general facts among its first 6, so a home that joins has a pool to take in (seeds 90-91's small
founders confirmed places only, which are never shared)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from bt_robot.fleet.server import oxigraph_cli
from bt_robot.report import read_records
from bt_robot.world.scene import generate_scene, save_scene

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(oxigraph_cli() is None, reason="the oxigraph CLI (pip install oxigraph) is missing")]


def test_experiment_fleet_compares_each_home_alone_and_in_the_fleet_on_its_own_exam(tmp_path):
    runs, out = tmp_path / "runs", tmp_path / "out"
    p = subprocess.run([sys.executable, "-m", "bt_robot.cli", "experiment", "fleet", "--seed", "92", "--seeds", "2",
                        "--homes", "1", "--join", "1", "--sessions", "1", "--objects", "12", "--facts-per-session", "6",
                        "--runs", str(runs), "--out", str(out)],
                       capture_output=True, text=True, timeout=1800)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    data = json.loads((out / "fleet_exam.json").read_text())
    assert data["seeds"] == [92, 93] and data["groups"]["new homes"]["homes"] == 2
    assert data["design"] == {"homes": 1, "join": 1, "sessions": 1, "objects": 12, "facts_per_session": 6}
    assert set(data["founders_first_session_as_alone"].values()) == {True}
    assert all(a["place_quads_on_server"] == 0 and a["pooled_place_facts_in_homes"] == 0 for a in data["audit"].values())
    for k in (92, 93):  # the home that joined took the founder's facts in with its prior; alone it took none
        fleet, alone = read_records(runs / f"seed{k}" / "fleet" / "home_1"), read_records(runs / f"seed{k}" / "alone" / "home_1")
        assert fleet[0]["fleet_facts"] > 0 and "fleet_facts" not in alone[0]
        assert fleet[0]["train_facts"] == alone[0]["train_facts"] + fleet[0]["fleet_facts"]
        assert not (runs / f"seed{k}" / "alone" / "home_1" / "pooled.jsonl").exists()
        for label in ("fleet", "alone"):  # the sizes were passed through to every home
            for i in range(2):  # home i of seed k: generated with seed 10 k + i and 12 objects
                want = tmp_path / f"want_{k}_{i}.yaml"
                save_scene(generate_scene(10 * k + i, n_objects=12), want)
                assert (runs / f"seed{k}" / label / "scenes" / f"home_{i}.yaml").read_text() == want.read_text()
            founder = read_records(runs / f"seed{k}" / label / "home_0")  # no pool before its first session
            assert 0 < founder[1]["train_facts"] <= 6  # session 1 trains on its new facts
    md = (out / "fleet_exam.md").read_text()
    assert "## New homes (2 homes)" in md and "general facts" in md and "places" in md
    assert "on the defaults but 12 objects a home and 6 new facts a session" in md
    assert (out / "fleet_new_homes.png").stat().st_size > 10_000
    # floor and ceiling: the ceiling is the home's own (every teachable fact, offline), the same alone and in the fleet
    for group in ("founders", "new homes"):
        b = data["groups"][group]["bounds"]
        assert b["alone"]["ceiling"] == b["in the fleet"]["ceiling"] and 0 < b["alone"]["ceiling"] < 1
    founders = data["groups"]["founders"]["bounds"]  # a founder's session 0 has no pool yet: the same floor
    assert founders["alone"]["floor"] == founders["in the fleet"]["floor"]
    g = data["groups"]["new homes"]["ceiling_general"]
    assert g["homes"] == 2 and 0 <= g["homes_reaching_alone_final"] <= 2 and g["teachable_general"] > 0
    assert "### New homes: floor and ceiling" in md and "every teachable *general* fact" in md
