"""A real ``oxigraph serve`` process for tests (the PyPI package ``oxigraph``'s CLI)."""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path


def oxigraph_cli() -> str | None:
    """The ``oxigraph`` command beside this Python (the venv's), else on PATH."""
    here = Path(sys.executable).parent / "oxigraph"
    return str(here) if here.exists() else shutil.which("oxigraph")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class OxigraphServer:
    """``oxigraph serve --location DIR --bind 127.0.0.1:PORT``; :meth:`kill` is kill -9,
    :meth:`start` again reopens the same directory on the same port."""

    def __init__(self, location: Path, port: int | None = None) -> None:
        self.location, self.port = Path(location), port or free_port()
        self.proc: subprocess.Popen | None = None
        self.log = self.location.parent / f"{self.location.name}.log"

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}/query"

    def start(self, timeout: float = 30.0) -> "OxigraphServer":
        cli = oxigraph_cli()
        if cli is None:
            raise RuntimeError("the oxigraph CLI is not installed (pip install oxigraph)")
        with open(self.log, "ab") as log:
            self.proc = subprocess.Popen([cli, "serve", "--location", str(self.location), "--bind",
                                          f"127.0.0.1:{self.port}"], stdout=log, stderr=log)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"oxigraph serve exited with {self.proc.returncode}: {self.log.read_text()[-500:]}")
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{self.port}/query?query=ASK%7B%7D", timeout=2):
                    return self
            except OSError:
                time.sleep(0.05)
        raise RuntimeError(f"oxigraph serve did not answer on port {self.port} within {timeout} s")

    def kill(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(timeout=30)

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=30)
