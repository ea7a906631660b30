"""Runs a fleet: N robots, each in its own generated home, sharing one SPARQL server.

The fleet goes session by session. In each, every home runs one more learning session of the
ordinary ``bt-robot run`` (its own process: ``run --run-dir D/home_<i>`` the first time,
``run --resume D/home_<i> --sessions s`` after), all homes at once: as local processes, or as Ray
tasks when an address is given. When a home's session is over, the general facts its people
confirmed or corrected in it are read from its KB (read-only) and written to the shared graph
(:mod:`bt_robot.fleet.shared`), with its journal in ``D/home_<i>/shared.journal`` while the
server is away. Experience stays in the home's own KB, which nothing else opens.

``D/fleet.json`` (settings), ``D/server.json`` (the served endpoint: url, pid, directory),
``D/summary.json`` and ``D/report.md`` are the fleet's own.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from bt_robot import atomic
from bt_robot.errors import UserError


@dataclass
class FleetConfig:
    """What ``bt-robot fleet`` was asked to do."""

    homes: int
    sessions: int
    run_dir: Path
    server: str | None = None  # an endpoint's query URL; None with serve
    serve: bool = False
    ray: str | None = None
    no_render: bool = False
    seed: int = 0
    objects: int = 30
    restart_delay: float = 2.0  # --serve: seconds before a server that died is restarted
    join: int = 0  # homes that join once the first ``homes`` have run every session (homes homes..homes+join-1)
    pool: bool = True  # each home trains on the other homes' pooled facts (--no-pool: they only share)
    run_args: list[str] = field(default_factory=list)  # more `bt-robot run` options for every home

    def check(self) -> None:
        """A UserError naming the option that cannot be run."""
        if self.homes < 1:
            raise UserError(f"--homes {self.homes}: give at least 1 home")
        if self.join < 0:
            raise UserError(f"--join {self.join}: give 0 or more homes that join later")
        if self.sessions < 1:
            raise UserError(f"--sessions {self.sessions}: give at least 1 session")
        if self.serve == (self.server is not None):
            raise UserError("give exactly one of --serve (start oxigraph serve in the run directory) and --server URL")
        if self.server is not None and not self.server.startswith(("http://", "https://")):
            raise UserError(f"--server {self.server}: expected an http(s):// SPARQL query URL such as "
                            "http://127.0.0.1:7878/query")


def home_name(i: int) -> str:
    """The name (and run directory) of home ``i``."""
    return f"home_{i}"


def run_command(cfg: FleetConfig, i: int, session: int) -> list[str]:
    """The ``bt-robot run`` command line of home ``i``'s session ``session``."""
    home = cfg.run_dir / home_name(i)
    base = [sys.executable, "-m", "bt_robot.cli", "run"]
    if session == 1:
        cmd = base + ["--run-dir", str(home), "--scene", str(scene_path(cfg, i)), "--seed", str(cfg.seed + i),
                      "--sessions", "1"] + list(cfg.run_args)
    else:
        cmd = base + ["--resume", str(home), "--sessions", str(session)]
    if cfg.no_render:
        cmd.append("--no-render")
    if cfg.pool:
        cmd += ["--pooled", str(pooled_path(cfg, i))]
    return cmd


def pooled_path(cfg: FleetConfig, i: int) -> Path:
    """The pooled facts home ``i`` takes in at the start of its next session."""
    return cfg.run_dir / home_name(i) / "pooled.jsonl"


def scene_path(cfg: FleetConfig, i: int) -> Path:
    """Where home ``i``'s generated scene is written."""
    return cfg.run_dir / "scenes" / f"{home_name(i)}.yaml"


def _run_local(cmd: list[str], log: Path) -> int:
    with open(log, "ab") as fh:
        fh.write(f"$ {' '.join(cmd)}\n".encode())
        fh.flush()
        return subprocess.run(cmd, stdout=fh, stderr=subprocess.STDOUT).returncode


def _runner(cfg: FleetConfig):
    """A function (command, log) -> exit code that runs one home's session: here, or on Ray."""
    if cfg.ray is None:
        return _run_local
    try:
        import ray
    except ImportError:
        raise UserError(f"--ray {cfg.ray}: ray is not installed (pip install 'ray>=2.60'); without --ray the homes "
                        "run as local processes") from None
    if not ray.is_initialized():
        ray.init(address=cfg.ray)
    remote = ray.remote(_run_local)

    def run_on_ray(cmd: list[str], log: Path) -> int:
        # the worker runs the same command: the run directory must be on a file system it shares
        return int(ray.get(remote.remote(cmd, log)))

    return run_on_ray


def _write_json(path: Path, data: Any) -> None:
    atomic.write_text(path, json.dumps(data, indent=1, default=str) + "\n")


def _refresh_pool(cfg: FleetConfig, shared, i: int, log) -> int:
    """Writes home ``i``'s pooled file from the server (the other homes' general facts); returns
    how many facts it holds. With the server away, the last pooled file stays (or an empty one)."""
    from bt_robot.kb.remote import EndpointDown

    path = pooled_path(cfg, i)
    try:
        facts = shared.pooled_facts(exclude_home=home_name(i))
    except EndpointDown as exc:
        if not path.exists():
            atomic.write_text(path, "")
        log(f"fleet: {home_name(i)}: the server is away ({exc}); it keeps its last pooled facts")
        return sum(1 for line in path.read_text().splitlines() if line.strip())
    from bt_robot.fleet.pool import write_pooled

    return write_pooled(path, facts)


def run_fleet(cfg: FleetConfig, log=print) -> dict:
    """Runs the fleet; its summary (also in ``D/summary.json``)."""
    from bt_robot.fleet.server import OxigraphServer, Supervisor
    from bt_robot.fleet.shared import SharedGraph
    from bt_robot.kb import KnowledgeBase
    from bt_robot.world.scene import generate_scene, save_scene

    cfg.check()
    D = cfg.run_dir
    D.mkdir(parents=True, exist_ok=True)
    _write_json(D / "fleet.json", {**asdict(cfg), "run_dir": str(D)})
    server = supervisor = None
    started = time.monotonic()
    if cfg.serve:
        server = OxigraphServer(D / "server" / "oxigraph").start()
        supervisor = Supervisor(server, delay=cfg.restart_delay).start()
        assert server.proc is not None
        _write_json(D / "server.json", {"url": server.url, "pid": server.proc.pid, "location": str(server.location),
                                        "log": str(server.log)})
        log(f"fleet: oxigraph serve at {server.url} (data in {server.location})")
    url = server.url if server is not None else cfg.server
    assert url is not None
    try:
        total = cfg.homes + cfg.join
        shared = []
        for i in range(total):
            path = scene_path(cfg, i)
            if not path.exists():
                path.parent.mkdir(parents=True, exist_ok=True)
                save_scene(generate_scene(cfg.seed + i, n_objects=cfg.objects), path)
            (D / home_name(i)).mkdir(exist_ok=True)
            shared.append(SharedGraph(url, home_name(i), D / home_name(i) / "shared.journal"))
        runner = _runner(cfg)
        published: dict[str, dict[int, int]] = {home_name(i): {} for i in range(total)}
        pooled_in: dict[str, dict[int, int]] = {home_name(i): {} for i in range(total)}
        cohorts = [list(range(cfg.homes))] + ([list(range(cfg.homes, total))] if cfg.join else [])
        for c, cohort in enumerate(cohorts):
            for i in cohort:
                shared[i].register(cfg.seed + i, scene_path(cfg, i).name)
            for s in range(1, cfg.sessions + 1):
                what = "homes" if c == 0 else "homes that joined"
                log(f"fleet: session {s}: {len(cohort)} {what} at once "
                    f"({'Ray at ' + cfg.ray if cfg.ray else 'local processes'})")
                if cfg.pool:
                    for i in cohort:
                        pooled_in[home_name(i)][s] = _refresh_pool(cfg, shared[i], i, log)
                logs = {i: D / f"{home_name(i)}.log" for i in cohort}
                with ThreadPoolExecutor(max_workers=len(cohort)) as pool:
                    codes = list(pool.map(lambda i: runner(run_command(cfg, i, s), logs[i]), cohort))
                failed = [(home_name(i), code) for i, code in zip(cohort, codes) if code != 0]
                if failed:
                    raise UserError(f"fleet session {s}: " + "; ".join(f"{h} exited with {code} (log: {D / (h + '.log')})"
                                                                         for h, code in failed))
                for i in cohort:
                    with KnowledgeBase.open(D / home_name(i) / "kb", read_only=True) as kb:
                        facts = kb.confirmed_in_session(s)
                    published[home_name(i)][s] = shared[i].publish(facts)
                    log(f"fleet: session {s}: {home_name(i)} shared {published[home_name(i)][s]} general facts "
                        "people confirmed")
                for i in cohort:  # the next session's pool holds this one's facts, unless the server stays away
                    try:
                        shared[i].flush(timeout=60)
                    except UserError as exc:
                        log(f"fleet: {home_name(i)}: {exc}; the next session's pool goes without them")
        for g in shared:
            g.flush(timeout=120)
        pooled = shared[0].pooled()
        summary = {
            "homes": cfg.homes, "sessions": cfg.sessions, "server": url, "wall_seconds": round(time.monotonic() - started, 1),
            "shared_facts": len(pooled),
            "published": published,
            "pooled_in": pooled_in,
            "joined": cfg.join,
            "writers": {g.home: asdict(g.writer.stats) for g in shared},
            "server_restarts": supervisor.restarts if supervisor else None,
            "server_down_seconds": round(supervisor.down_seconds, 2) if supervisor else None,
            "server_errors": supervisor.errors if supervisor else [],
        }
        _write_json(D / "summary.json", summary)
        _write_report(D / "report.md", summary)
        return summary
    finally:
        if supervisor is not None:
            supervisor.stop()
        if server is not None:
            server.stop()


def _write_report(path: Path, s: dict) -> None:
    lines = [f"# Fleet: {s['homes']} homes, {s['sessions']} sessions", "",
             f"Shared server: {s['server']}; {s['shared_facts']} distinct general facts shared; "
             f"wall {s['wall_seconds']} s.", ""]
    if s["server_restarts"] is not None:
        lines += [f"Server restarts: {s['server_restarts']} (down {s['server_down_seconds']} s in all).", ""]
    lines += ["| home | facts shared per session | updates sent | journalled | replayed | race repairs |",
              "|---|---|---|---|---|---|"]
    for home, per in s["published"].items():
        w = s["writers"][home]
        lines.append(f"| {home} | {', '.join(f'{k}: {v}' for k, v in per.items())} | {w['sent']} | {w['journalled']} | "
                     f"{w['replayed']} | {w['repairs']} |")
    path.write_text("\n".join(lines) + "\n")
