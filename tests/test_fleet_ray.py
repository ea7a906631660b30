"""bt-robot fleet --ray: the homes as Ray actors (one per home) on a local Ray instance (`--ray local`).

The Ray fleet must give the same homes as the local-process fleet with the same seed: each home's
actor runs the same `bt-robot run` command lines, with the fleet's Python, PYTHONPATH and thread
settings (a Ray worker alone would set OMP_NUM_THREADS=1)."""

from __future__ import annotations

import json
import os
import re
import secrets
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bt_robot.fleet.runner import LOOPBACK_ENV
from bt_robot.fleet.server import oxigraph_cli

try:
    import ray  # noqa: F401
except ImportError:
    HAVE_RAY = False
else:
    HAVE_RAY = True

needs_ray = pytest.mark.skipif(not HAVE_RAY, reason="ray is not installed (pip install -e '.[ray]')")

def records(path: Path) -> list[dict]:
    """A home's sessions.jsonl records without their wall-clock timings."""
    return [{k: v for k, v in json.loads(ln).items() if k != "train_seconds"} for ln in path.read_text().splitlines()]


def fleet(d: Path, *extra: str) -> tuple[str, float]:
    # small homes: the comparison is of the two engines' homes, which any size shows; 20 facts, so that
    # some are general ones to share (the first 15 of a home can all be places)
    cmd = [sys.executable, "-m", "bt_robot.cli", "fleet", "--homes", "2", "--serve", "--sessions", "1", "--no-render",
           "--seed", "5", "--objects", "12", "--facts-per-session", "20", "--run-dir", str(d), *extra]
    t = time.monotonic()
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=1500)
    wall = time.monotonic() - t
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert "done: 2 homes x 1 sessions" in proc.stdout
    return proc.stdout, wall


# This Ray asks for token authentication by default. The clusters these tests start (a `ray start
# --head`, and `--ray local`'s) and their drivers share one token made for this session, in the
# environment: Ray's driver reads it once per process, so it is set before any test and kept (none
# is read from or written to ~/.ray).
os.environ.setdefault("RAY_AUTH_TOKEN", secrets.token_hex(32))


def tree(root: int) -> set[int]:
    """``root`` and every process under it (from /proc)."""
    parent = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                parent[int(d)] = int(Path(f"/proc/{d}/stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                pass
    pids, new = {root}, {root}
    while new:
        new = {p for p, pp in parent.items() if pp in new} - pids
        pids |= new
    return pids


def by_cmdline(needle: str) -> set[int]:
    """The processes whose command line holds ``needle``, and every process under them."""
    out: set[int] = set()
    for d in os.listdir("/proc"):
        try:
            if d.isdigit() and needle.encode() in Path(f"/proc/{d}/cmdline").read_bytes():
                out |= tree(int(d))
        except OSError:
            pass
    return out


def listening(pids: set[int]) -> list[tuple[str, str]]:
    """(local address, process name) of each TCP/UDP socket that one of ``pids`` listens on (``ss``)."""
    out = subprocess.run(["ss", "-ltnupH"], capture_output=True, text=True, check=True).stdout.splitlines()
    return [(line.split()[4], re.search(r'\(\("([^"]+)"', line).group(1)) for line in out
            if any(int(p) in pids for p in re.findall(r"pid=(\d+)", line))]


def on_loopback(address: str) -> bool:
    """Whether an ``ss`` local address (``127.0.0.1:P``, ``[::ffff:127.0.0.1]:P``, ``[::1]:P``) is the loopback."""
    return re.match(r"(127\.|\[::ffff:127\.|\[::1\])", address) is not None


def free_port() -> int:
    """A free loopback port outside the ranges Ray takes its own from (its workers' 10002-19999, and
    the kernel's ephemeral ports from 32768 that its other processes bind), so a port a test picks is
    not taken meanwhile by the cluster it starts."""
    import random

    for port in random.sample(range(20_000, 30_000), 200):
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                continue
            return port
    raise RuntimeError("no free port in 20000-29999 on 127.0.0.1")


def test_without_ray_the_error_says_so(monkeypatch):
    from bt_robot.errors import UserError
    from bt_robot.fleet.runner import FleetConfig, RayRunner

    monkeypatch.setitem(sys.modules, "ray", None)  # import ray fails
    with pytest.raises(UserError, match="ray is not installed"):
        RayRunner(FleetConfig(homes=1, sessions=1, run_dir=Path("d"), serve=True, ray="local"))


@needs_ray
def test_with_no_cluster_at_the_address_the_error_says_so_at_once(monkeypatch):
    from bt_robot.errors import UserError
    from bt_robot.fleet.runner import FleetConfig, RayRunner

    port = free_port()  # nothing listens there
    with pytest.raises(UserError, match=f"--ray 127.0.0.1:{port}: no Ray cluster answers there"):
        RayRunner(FleetConfig(homes=1, sessions=1, run_dir=Path("d"), serve=True, ray=f"127.0.0.1:{port}"))
    monkeypatch.setenv("RAY_ADDRESS", f"127.0.0.1:{port}")  # where auto looks first
    with pytest.raises(UserError, match=f"--ray auto \\(at 127.0.0.1:{port}\\): no Ray cluster answers there"):
        RayRunner(FleetConfig(homes=1, sessions=1, run_dir=Path("d"), serve=True, ray="auto"))


@pytest.mark.slow
@needs_ray
def test_a_home_actor_on_a_running_cluster_imports_the_fleets_bt_robot(tmp_path, monkeypatch):
    """A cluster started without the fleet's PYTHONPATH (`ray start --head`): the fleet sends it. (The
    driver runs outside the checkout: Ray would put its working directory on the workers' path.)"""
    from bt_robot.fleet.runner import FleetConfig, RayRunner

    monkeypatch.chdir(tmp_path)

    port = free_port()
    # Ray turns --node-ip-address 127.0.0.1 into the machine's address unless its loopback switch is off
    env = {**{k: v for k, v in os.environ.items() if k != "PYTHONPATH"}, LOOPBACK_ENV: "0"}
    head = subprocess.Popen([str(Path(sys.executable).with_name("ray")), "start", "--head",
                             "--node-ip-address", "127.0.0.1", "--port", str(port),
                             "--num-cpus", "1", "--include-dashboard=false", "--block"], cwd=tmp_path, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                assert head.poll() is None and time.monotonic() < deadline
                time.sleep(0.5)
        runner = RayRunner(FleetConfig(homes=1, sessions=1, run_dir=tmp_path / "d", serve=True,
                                       ray=f"127.0.0.1:{port}"))
        try:
            log = tmp_path / "home_0.log"
            assert runner(0, [sys.executable, "-c", "import bt_robot; print(bt_robot.__file__)"], log) == 0
            if shutil.which("ss"):  # the head's processes (found by its port) and this driver: loopback only
                found = listening(tree(os.getpid()) | tree(head.pid) | by_cmdline(f":{port}"))
                assert found and not [f for f in found if not on_loopback(f[0])], found
        finally:
            runner.close()
    finally:
        head.terminate()
        head.wait(timeout=60)
    import bt_robot

    assert log.read_text().splitlines()[-1] == bt_robot.__file__


@pytest.fixture(scope="module")
def ray_local(tmp_path_factory):
    """One `--ray local` instance, read by the two tests below (each started its own): a runner of 2
    homes made with a marker module on PYTHONPATH and no OMP_NUM_THREADS, in a directory of its own.
    Each home's actor runs a probe twice (two sessions: an actor is made once and reused), home 0 a
    command that exits 3; then, with the instance still up (Ray's GCS, raylet, agents and the
    actors' workers), the sockets this process's tree listens on; then the runner is closed."""
    from bt_robot.fleet.runner import FleetConfig, RayRunner

    if not HAVE_RAY:
        pytest.skip("ray is not installed (pip install -e '.[ray]')")
    tmp = tmp_path_factory.mktemp("ray_local")
    marker = tmp / "on_path"
    marker.mkdir()
    (marker / "fleet_marker.py").write_text("WHERE = 'the fleet'\n")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("PYTHONPATH", os.pathsep.join([str(marker), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep))
        mp.delenv("OMP_NUM_THREADS", raising=False)
        mp.chdir(tmp)
        runner = RayRunner(FleetConfig(homes=2, sessions=1, run_dir=tmp / "d", serve=True, ray="local"))
        try:
            engine = runner.engine
            probe = ("import os, sys, fleet_marker, bt_robot; print(sys.executable, fleet_marker.WHERE, "
                     "os.environ.get('OMP_NUM_THREADS'), os.getcwd(), bt_robot.__file__, sep='|')")
            codes = [runner(i, [sys.executable, "-c", probe], Path(f"home_{i}.log")) for s in range(2) for i in range(2)]
            codes.append(runner(0, [sys.executable, "-c", "raise SystemExit(3)"], Path("home_0.log")))
            where = runner.where()
            found = listening(tree(os.getpid())) if shutil.which("ss") else None
        finally:
            runner.close()
    return {"dir": tmp, "engine": engine, "codes": codes, "where": where, "listening": found,
            "initialized_after_close": ray.is_initialized()}


@needs_ray
@pytest.mark.skipif(shutil.which("ss") is None, reason="ss (iproute2) lists the listening sockets")
def test_ray_local_listens_on_the_loopback_only(ray_local):
    found = ray_local["listening"]
    names = {name for _, name in found}
    assert "gcs_server" in names and "raylet" in names, found
    assert not [f for f in found if not on_loopback(f[0])], found


@pytest.mark.slow
@needs_ray
def test_a_home_actor_runs_its_commands_with_the_fleets_python_pythonpath_and_threads(ray_local):
    import bt_robot

    tmp_path, where = ray_local["dir"], ray_local["where"]
    assert ray_local["engine"] == "ray"
    assert ray_local["codes"] == [0, 0, 0, 0, 3]
    assert [w["home"] for w in where] == ["home_0", "home_1"]
    assert [w["commands"] for w in where] == [3, 2]
    assert len({w["pid"] for w in where}) == 2 and all(w["pid"] != os.getpid() for w in where)
    assert all(w["python"] == sys.executable for w in where)  # the worker is the venv's Python
    for i in range(2):
        lines = [ln for ln in (tmp_path / f"home_{i}.log").read_text().splitlines() if not ln.startswith("$ ")]
        assert len(lines) == 2
        for ln in lines:
            exe, mark, omp, cwd, pkg = ln.split("|")
            assert (exe, mark, omp, cwd) == (sys.executable, "the fleet", "None", str(tmp_path))
            assert pkg == bt_robot.__file__  # this checkout's bt_robot, as PYTHONPATH says
    assert not ray_local["initialized_after_close"]  # close stopped the instance --ray local started


@pytest.mark.slow
@needs_ray
@pytest.mark.skipif(oxigraph_cli() is None, reason="the oxigraph CLI (pip install oxigraph) is missing")
@pytest.mark.timeout(2400)
def test_a_fleet_on_ray_gives_the_same_homes_as_local_processes(tmp_path):
    out_ray, wall_ray = fleet(tmp_path / "ray", "--ray", "local")
    out_local, wall_local = fleet(tmp_path / "local")
    print(f"\n2 homes x 1 session: Ray (--ray local) {wall_ray:.1f} s, local processes {wall_local:.1f} s, "
          f"ratio {wall_ray / wall_local:.2f}")
    assert "Ray at local" in out_ray

    s_ray = json.loads((tmp_path / "ray" / "summary.json").read_text())
    s_local = json.loads((tmp_path / "local" / "summary.json").read_text())
    assert (s_ray["engine"], s_ray["ray"]) == ("ray", "local")
    assert (s_local["engine"], s_local["ray"], s_local["actors"]) == ("local", None, [])
    assert [a["home"] for a in s_ray["actors"]] == ["home_0", "home_1"]
    assert all(a["commands"] == 1 and a["python"] == sys.executable for a in s_ray["actors"])
    assert all(a["env"]["PYTHONPATH"] == os.environ.get("PYTHONPATH") for a in s_ray["actors"])
    assert s_ray["published"] == s_local["published"]
    assert any(n > 0 for per in s_ray["published"].values() for n in per.values())  # something was shared

    for i in range(2):
        home_ray, home_local = tmp_path / "ray" / f"home_{i}", tmp_path / "local" / f"home_{i}"
        recs = records(home_ray / "sessions.jsonl")
        assert [r["session"] for r in recs] == [0, 1]
        assert recs == records(home_local / "sessions.jsonl")  # the same training: losses, exams, counts
        facts = [json.loads(ln) for ln in (home_ray / "facts.jsonl").read_text().splitlines()]
        assert any(f["new"] for f in facts)  # people's facts, not the prior alone
        assert (home_ray / "facts.jsonl").read_bytes() == (home_local / "facts.jsonl").read_bytes()
        assert (home_ray / "qa.jsonl").read_bytes() == (home_local / "qa.jsonl").read_bytes()  # ids are the run's own
