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
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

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
    run_args: list[str] = field(default_factory=list)  # more `bt-robot run` options for every home

    def check(self) -> None:
        """A UserError naming the option that cannot be run."""
        if self.homes < 1:
            raise UserError(f"--homes {self.homes}: give at least 1 home")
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
    return cmd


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
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, default=str) + "\n")
    os.replace(tmp, path)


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
        shared = []
        for i in range(cfg.homes):
            path = scene_path(cfg, i)
            if not path.exists():
                path.parent.mkdir(parents=True, exist_ok=True)
                save_scene(generate_scene(cfg.seed + i, n_objects=cfg.objects), path)
            (D / home_name(i)).mkdir(exist_ok=True)
            g = SharedGraph(url, home_name(i), D / home_name(i) / "shared.journal")
            g.register(cfg.seed + i, path.name)
            shared.append(g)
        runner = _runner(cfg)
        published: dict[str, dict[int, int]] = {home_name(i): {} for i in range(cfg.homes)}
        for s in range(1, cfg.sessions + 1):
            log(f"fleet: session {s}: {cfg.homes} homes at once ({'Ray at ' + cfg.ray if cfg.ray else 'local processes'})")
            logs = [D / f"{home_name(i)}.log" for i in range(cfg.homes)]
            with ThreadPoolExecutor(max_workers=cfg.homes) as pool:
                codes = list(pool.map(lambda i: runner(run_command(cfg, i, s), logs[i]), range(cfg.homes)))
            failed = [(home_name(i), c) for i, c in enumerate(codes) if c != 0]
            if failed:
                raise UserError(f"fleet session {s}: " + "; ".join(f"{h} exited with {c} (log: {D / (h + '.log')})"
                                                                     for h, c in failed))
            for i, g in enumerate(shared):
                with KnowledgeBase.open(D / home_name(i) / "kb", read_only=True) as kb:
                    facts = kb.confirmed_in_session(s)
                published[home_name(i)][s] = g.publish(facts)
                log(f"fleet: session {s}: {home_name(i)} shared {published[home_name(i)][s]} confirmed facts")
        for g in shared:
            g.flush(timeout=120)
        pooled = shared[0].pooled()
        summary = {
            "homes": cfg.homes, "sessions": cfg.sessions, "server": url, "wall_seconds": round(time.monotonic() - started, 1),
            "shared_facts": len(pooled),
            "published": published,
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
