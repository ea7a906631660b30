"""``oxigraph serve`` (the CLI of the PyPI package ``oxigraph``) as the fleet's SPARQL server.

:class:`OxigraphServer` starts ``oxigraph serve --location DIR --bind 127.0.0.1:PORT`` and waits
until it answers; :class:`Supervisor` restarts it on the same directory and port when it dies
(kill -9 included), and counts how long it was away. Oxigraph writes each update to RocksDB's
log before it answers, so a restarted server has everything it acknowledged.
"""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

from bt_robot.errors import UserError


def oxigraph_cli() -> str | None:
    """The ``oxigraph`` command beside this Python (a venv's), else on PATH; None without one."""
    here = Path(sys.executable).parent / "oxigraph"
    return str(here) if here.exists() else shutil.which("oxigraph")


def free_port() -> int:
    """A TCP port on 127.0.0.1 free now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _ends_with_parent():
    """For a server started from the main thread on Linux: the kernel ends it (SIGTERM) when this
    process dies, however it dies (a killed fleet or test leaves no server behind). From another
    thread, None: the kernel's "parent" is the thread, which may end before the process does."""
    import sys
    import threading

    if not sys.platform.startswith("linux") or threading.current_thread() is not threading.main_thread():
        return None

    def set_death_signal() -> None:
        import ctypes
        import signal

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG

    return set_death_signal


class OxigraphServer:
    """One ``oxigraph serve`` process on 127.0.0.1. :meth:`kill` is kill -9; :meth:`start` again
    reopens the same directory on the same port."""

    def __init__(self, location: Path, port: int | None = None) -> None:
        self.location, self.port = Path(location), port or free_port()
        self.proc: subprocess.Popen | None = None
        self.log = self.location.parent / f"{self.location.name}.log"

    @property
    def url(self) -> str:
        """The query URL (the update URL is the same with /update)."""
        return f"http://127.0.0.1:{self.port}/query"

    @property
    def alive(self) -> bool:
        """Whether the process is running."""
        return self.proc is not None and self.proc.poll() is None

    def start(self, timeout: float = 30.0) -> "OxigraphServer":
        """Starts the server and waits until it answers a query (a UserError saying why when not)."""
        cli = oxigraph_cli()
        if cli is None:
            raise UserError("the oxigraph CLI is not installed (it comes with the PyPI package `oxigraph`: "
                            "pip install 'oxigraph>=0.5,<0.6'), so --serve cannot start a server; give --server URL")
        self.location.parent.mkdir(parents=True, exist_ok=True)
        with open(self.log, "ab") as log:
            self.proc = subprocess.Popen([cli, "serve", "--location", str(self.location), "--bind",
                                          f"127.0.0.1:{self.port}"], stdout=log, stderr=log,
                                         preexec_fn=_ends_with_parent())
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                tail = self.log.read_text(errors="replace")[-400:]
                raise UserError(f"oxigraph serve --location {self.location} --bind 127.0.0.1:{self.port} exited with "
                                f"{self.proc.returncode}: {tail.strip()}")
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{self.port}/query?query=ASK%7B%7D", timeout=2):
                    return self
            except OSError:
                time.sleep(0.05)
        self.kill()
        raise UserError(f"oxigraph serve on 127.0.0.1:{self.port} did not answer within {timeout:g} s (log: {self.log})")

    def kill(self) -> None:
        """kill -9 (what a crash does)."""
        if self.alive:
            assert self.proc is not None
            self.proc.kill()
            self.proc.wait(timeout=30)

    def stop(self) -> None:
        """SIGTERM, then kill -9 after 10 s."""
        if self.alive:
            assert self.proc is not None
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=30)


class Supervisor:
    """Restarts ``server`` (on its directory and port) ``delay`` seconds after it died."""

    def __init__(self, server: OxigraphServer, delay: float = 2.0, poll: float = 0.2) -> None:
        self.server, self.delay, self.poll = server, delay, poll
        self.restarts = 0
        self.down_seconds = 0.0
        self.errors: list[str] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, name="oxigraph-supervisor", daemon=True)

    def start(self) -> "Supervisor":
        """Starts watching (a daemon thread)."""
        self._thread.start()
        return self

    def _watch(self) -> None:
        while not self._stop.wait(self.poll):
            if self.server.alive:
                continue
            died = time.monotonic()
            if self._stop.wait(self.delay):
                return
            try:
                self.server.start()
                self.restarts += 1
            except UserError as exc:
                self.errors.append(str(exc))
            self.down_seconds += time.monotonic() - died

    def stop(self) -> None:
        """Stops watching (the server is left as it is)."""
        self._stop.set()
        self._thread.join(timeout=10)
