"""Runs a fleet: N robots, each in its own generated home, sharing one SPARQL server.

The fleet goes session by session. In each, every home runs one more learning session of the
ordinary ``bt-robot run`` (its own process: ``run --run-dir D/home_<i>`` the first time,
``run --resume D/home_<i> --sessions s`` after), all homes at once: as local processes, or on
Ray (one actor per home, running the same commands) when an address is given. When a home's
session is over, the general facts its people confirmed or corrected in it are read from its KB
(read-only) and written to the shared graph (:mod:`bt_robot.fleet.shared`), with its journal in
``D/home_<i>/shared.journal`` while the server is away. Experience stays in the home's own KB,
which nothing else opens.

``D/fleet.json`` (settings), ``D/server.json`` (the served endpoint: url, pid, directory),
``D/summary.json`` and ``D/report.md`` are the fleet's own.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from bt_robot import atomic
from bt_robot.errors import UserError

MAX_HOMES = 32
"""The most homes one fleet runs (each is a robot process, and all run at once)."""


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
        if self.homes + self.join > MAX_HOMES:
            raise UserError(f"--homes {self.homes}{f' --join {self.join}' if self.join else ''}: at most {MAX_HOMES} homes "
                            "in one fleet (each home is a robot process, all run at once); run several fleets")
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


def _run_local(cmd: list[str], log: Path, env: dict[str, str] | None = None, cwd: str | None = None) -> int:
    with open(log, "ab") as fh:
        fh.write(f"$ {' '.join(cmd)}\n".encode())
        fh.flush()
        return subprocess.run(cmd, stdout=fh, stderr=subprocess.STDOUT, env=env, cwd=cwd).returncode


# What a home's command takes from the fleet's own environment when it runs on a Ray worker, set or
# unset as in the fleet: where bt_robot is imported from, and the thread counts (a Ray worker sets
# OMP_NUM_THREADS=1, which the same command run locally does not have; the learner sets torch's
# threads itself, but numpy's BLAS reads it).
DRIVER_ENV = ("PYTHONPATH", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS", "CUDA_VISIBLE_DEVICES")


class HomeActor:
    """One home on Ray: runs that home's ``bt-robot run`` session commands (the same command lines
    as the local path) in the fleet's working directory and with :data:`DRIVER_ENV` as the fleet
    has them. One is made per home, used for all its sessions, and killed at the end of the fleet."""

    def __init__(self, home: str, driver_env: dict[str, str | None], cwd: str):
        self.home, self.driver_env, self.cwd = home, driver_env, cwd
        self.commands = 0

    def env(self) -> dict[str, str]:
        """The environment a command of this home runs in."""
        env = dict(os.environ)
        for k, v in self.driver_env.items():
            if v is None:
                env.pop(k, None)
            else:
                env[k] = v
        return env

    def run(self, cmd: list[str], log: str) -> int:
        """Runs one session command of this home; its exit code (output appended to ``log``)."""
        self.commands += 1
        return _run_local(cmd, Path(log), env=self.env(), cwd=self.cwd)

    def where(self) -> dict[str, Any]:
        """Where this actor runs (node, pid, its Python), the environment its commands get, and how
        many it ran."""
        import ray

        env = self.env()
        return {"home": self.home, "node_id": ray.get_runtime_context().get_node_id(), "host": socket.gethostname(),
                "pid": os.getpid(), "python": sys.executable, "cwd": self.cwd, "commands": self.commands,
                "env": {k: env.get(k) for k in DRIVER_ENV}}


class LocalRunner:
    """Runs each home's session command as a local process."""

    engine = "local"

    def __call__(self, i: int, cmd: list[str], log: Path) -> int:
        """Runs home ``i``'s command here; its exit code."""
        return _run_local(cmd, log)

    def where(self) -> list[dict[str, Any]]:
        """Nothing to say: the homes ran here."""
        return []

    def close(self) -> None:
        """Nothing to close."""


class RayRunner:
    """Runs each home's session commands on its own Ray actor (:class:`HomeActor`), made at its
    first session and reused for the next ones. The fleet's threads call the actors; ``close``
    kills them and disconnects (stopping the Ray instance that ``--ray local`` started).

    The workers run the same commands, with the fleet's ``sys.executable`` and paths: the run
    directory and the venv must be on a file system they share (no working directory is sent;
    the ``runtime_env`` holds only the fleet's ``PYTHONPATH``, so that a cluster's workers import
    this ``bt_robot``)."""

    engine = "ray"

    def __init__(self, cfg: FleetConfig):
        assert cfg.ray is not None
        if cfg.ray == "local" or _on_loopback(cfg.ray):
            loopback_only()
        try:
            import ray
        except ImportError:
            raise UserError(f"--ray {cfg.ray}: ray is not installed (pip install 'bt-robot[ray]'); without --ray the "
                            "homes run as local processes") from None
        import threading

        self.ray = ray
        self.address = cfg.ray
        homes = cfg.homes + cfg.join
        self.started = not ray.is_initialized()
        if self.started:
            kw: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
            if os.environ.get("PYTHONPATH"):  # the workers import HomeActor from this bt_robot, not the cluster's
                kw["runtime_env"] = {"env_vars": {"PYTHONPATH": os.environ["PYTHONPATH"]}}
            if cfg.ray == "local":  # a new local instance, with a CPU for every home (as the local processes have)
                kw["num_cpus"] = max(os.cpu_count() or 1, homes)
            _check_reachable(cfg.ray)
            try:
                ray.init(address=cfg.ray, **kw)
            except ConnectionError as exc:
                raise UserError(f"--ray {cfg.ray}: no Ray cluster there ({exc}); `--ray local` starts one here") from None
        self.actors: dict[int, Any] = {}
        self.lock = threading.Lock()
        cpus = ray.cluster_resources().get("CPU", 0)
        if cpus < homes:
            self.close()
            raise UserError(f"--ray {cfg.ray}: the cluster has {cpus:g} CPUs; each of the {homes} homes' actors "
                            "takes 1, so they would not all run at once")
        self.driver_env = {k: os.environ.get(k) for k in DRIVER_ENV}
        self.cwd = os.getcwd()
        self.actor_class = ray.remote(num_cpus=1, max_restarts=0)(HomeActor)

    def actor(self, i: int):
        """Home ``i``'s actor, made at the first call."""
        with self.lock:
            if i not in self.actors:
                self.actors[i] = self.actor_class.remote(home_name(i), self.driver_env, self.cwd)
            return self.actors[i]

    def __call__(self, i: int, cmd: list[str], log: Path) -> int:
        """Runs home ``i``'s command on its actor; its exit code."""
        try:
            return int(self.ray.get(self.actor(i).run.remote(cmd, str(Path(log).absolute()))))
        except self.ray.exceptions.RayError as exc:
            raise UserError(f"{home_name(i)}: its Ray actor failed on --ray {self.address}: {exc}") from None

    def where(self) -> list[dict[str, Any]]:
        """Each home's actor: where it ran."""
        return [self.ray.get(a.where.remote()) for _, a in sorted(self.actors.items())]

    def close(self) -> None:
        """Kills the homes' actors and disconnects from Ray (a Ray that was already connected stays)."""
        for a in self.actors.values():
            try:
                self.ray.kill(a)
            except Exception:  # an actor that is already gone
                pass
        self.actors.clear()
        if self.started and self.ray.is_initialized():
            self.ray.shutdown()


LOOPBACK_ENV = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"
"""Ray's switch (off: ``0``) for a node on the loopback: Ray turns a node IP address of 127.0.0.1
(``ray.init(_node_ip_address=...)``, ``ray start --node-ip-address``) into the machine's own address,
and its gRPC servers (GCS, raylet, workers) then listen on every address; with this switch off, Ray
takes 127.0.0.1 as the node's address (as it does on macOS and Windows), and every one of them
listens on 127.0.0.1 only (measured with ``ss -ltnp``; tests/test_fleet_ray.py checks it)."""


def loopback_only() -> None:
    """Keeps the Ray this process starts or joins, and the processes it starts, on the loopback:
    :data:`LOOPBACK_ENV` set to 0 for them, and for this process's Ray when it is imported already."""
    os.environ[LOOPBACK_ENV] = "0"
    constants = sys.modules.get("ray._private.ray_constants")
    if constants is not None:  # read once, at import: the value Ray's own address look-up asks
        setattr(constants, "ENABLE_RAY_CLUSTER", False)


def _on_loopback(address: str) -> bool:
    """Whether a Ray ``HOST:PORT`` address is on this machine's loopback."""
    host = address.rpartition(":")[0].strip("[]")
    return host == "localhost" or host.startswith("127.") or host == "::1"


def _check_reachable(address: str) -> None:
    """A UserError when a HOST:PORT Ray address, or the cluster ``auto`` finds (``RAY_ADDRESS``,
    else the last one started here, as ray.init documents), takes no connection: ray.init would
    retry for minutes."""
    said = address
    if address == "auto":
        current = Path("/tmp/ray/ray_current_cluster")
        address = os.environ.get("RAY_ADDRESS") or (current.read_text().strip() if current.exists() else "")
        if not address:
            return  # ray.init says there is none
    host, sep, port = address.rpartition(":")
    if not sep or "://" in address or not port.isdigit():
        return  # local, or a ray:// client address: ray.init says
    try:
        socket.create_connection((host, int(port)), timeout=5).close()
    except OSError as exc:
        at = "" if said == address else f" (at {address})"
        raise UserError(f"--ray {said}{at}: no Ray cluster answers there ({exc}); `ray start --head` starts one, "
                        "`--ray local` starts one for this fleet only") from None


def _runner(cfg: FleetConfig) -> LocalRunner | RayRunner:
    """What runs one home's session command (home, command, log) -> exit code: here, or on Ray."""
    return LocalRunner() if cfg.ray is None else RayRunner(cfg)


def _refresh_pool(cfg: FleetConfig, shared, i: int, log) -> int:
    """Writes home ``i``'s pooled file from the server (the other homes' general facts); returns
    how many facts it holds. With the server away, the last pooled file stays (or an empty one)."""
    from bt_robot.fleet.pool import read_pooled, write_pooled
    from bt_robot.kb.remote import EndpointDown

    path = pooled_path(cfg, i)
    try:
        facts = shared.pooled_facts(exclude_home=home_name(i))
    except EndpointDown as exc:
        if not path.exists():
            write_pooled(path, [])
        log(f"fleet: {home_name(i)}: the server is away ({exc}); it keeps its last pooled facts")
        return len(read_pooled(path))
    return write_pooled(path, facts)


def _run_session(cfg: FleetConfig, runner: LocalRunner | RayRunner, cohort: list[int], s: int) -> None:
    """Session ``s`` of every home of ``cohort``, all at once; a UserError naming those that failed."""
    logs = {i: cfg.run_dir / f"{home_name(i)}.log" for i in cohort}
    with ThreadPoolExecutor(max_workers=len(cohort)) as pool:
        codes = list(pool.map(lambda i: runner(i, run_command(cfg, i, s), logs[i]), cohort))
    failed = [(home_name(i), code) for i, code in zip(cohort, codes) if code != 0]
    if failed:
        raise UserError(f"fleet session {s}: " + "; ".join(f"{h} exited with {code} (log: {cfg.run_dir / (h + '.log')})"
                                                             for h, code in failed))


def _share_session(cfg: FleetConfig, shared, i: int, s: int, log) -> int:
    """Home ``i``'s general facts of session ``s`` to the shared graph, replayed before the next
    session's pool is read unless the server stays away; how many were sent or journalled."""
    from bt_robot.kb import KnowledgeBase

    with KnowledgeBase.open(cfg.run_dir / home_name(i) / "kb", read_only=True) as kb:
        n = shared.publish(kb.confirmed_in_session(s))
    log(f"fleet: session {s}: {home_name(i)} shared {n} general facts people confirmed")
    try:
        shared.flush(timeout=60)
    except UserError as exc:
        log(f"fleet: {home_name(i)}: {exc}; the next session's pool goes without them")
    return n


def run_fleet(cfg: FleetConfig, log=print) -> dict:
    """Runs the fleet; its summary (also in ``D/summary.json``)."""
    from bt_robot.fleet.server import OxigraphServer, Supervisor
    from bt_robot.fleet.shared import SharedGraph
    from bt_robot.world.scene import generate_scene, save_scene

    cfg.check()
    D = cfg.run_dir
    D.mkdir(parents=True, exist_ok=True)
    atomic.write_json(D / "fleet.json", {**asdict(cfg), "run_dir": str(D)})
    server = supervisor = None
    runner: LocalRunner | RayRunner | None = None
    started = time.monotonic()
    if cfg.serve:
        server = OxigraphServer(D / "server" / "oxigraph").start()
        supervisor = Supervisor(server, delay=cfg.restart_delay).start()
        assert server.proc is not None
        atomic.write_json(D / "server.json", {"url": server.url, "pid": server.proc.pid, "location": str(server.location),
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
                for i in cohort:
                    if cfg.pool:
                        pooled_in[home_name(i)][s] = _refresh_pool(cfg, shared[i], i, log)
                _run_session(cfg, runner, cohort, s)
                for i in cohort:
                    published[home_name(i)][s] = _share_session(cfg, shared[i], i, s, log)
        for g in shared:
            g.flush(timeout=120)
        pooled = shared[0].pooled()
        summary = {
            "homes": cfg.homes, "sessions": cfg.sessions, "server": url, "wall_seconds": round(time.monotonic() - started, 1),
            "engine": runner.engine, "ray": cfg.ray, "actors": runner.where(),
            "shared_facts": len(pooled),
            "published": published,
            "pooled_in": pooled_in,
            "joined": cfg.join,
            "writers": {g.home: asdict(g.writer.stats) for g in shared},
            "server_restarts": supervisor.restarts if supervisor else None,
            "server_down_seconds": round(supervisor.down_seconds, 2) if supervisor else None,
            "server_errors": supervisor.errors if supervisor else [],
        }
        atomic.write_json(D / "summary.json", summary)
        _write_report(D / "report.md", summary)
        return summary
    finally:
        if runner is not None:
            runner.close()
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
