"""One process owns a KB directory: an exclusive ``flock`` on ``LOCK``, which names the owner.

The kernel drops the lock when the owner dies (even by SIGKILL), so a lock file left by a dead
process is taken over, with a warning naming the old owner.
"""

from __future__ import annotations

import fcntl
import json
import os
import socket
import sys
import time
import warnings
from pathlib import Path

from bt_robot.errors import UserError

LOCK_FILE = "LOCK"


class StaleLockWarning(UserWarning):
    """A KB directory's lock file named a process that is gone; the lock was taken over."""


def _describe(owner: dict) -> str:
    return f"pid {owner.get('pid', '?')} on {owner.get('host', '?')} ({owner.get('command', '?')}, since {owner.get('since', '?')})"


class DirectoryLock:
    """Holds the exclusive lock of one KB directory until :meth:`release`."""

    def __init__(self, directory: Path) -> None:
        self.directory = Path(directory)
        self.path = self.directory / LOCK_FILE
        self._fd: int | None = None

    def acquire(self) -> None:
        """Takes the lock (an ``flock``) and writes this process as its owner. A live owner's lock
        is a :class:`UserError` naming it; a dead owner's is taken over with a :class:`StaleLockWarning`."""
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            owner = _read(fd)
            os.close(fd)
            raise UserError(
                f"knowledge base {self.directory} is in use by {_describe(owner)}; "
                "one process owns a KB directory: stop that process, or open a copy of the directory"
            ) from None
        previous = _read(fd)
        if previous.get("pid") and previous.get("pid") != os.getpid():
            # The kernel gave us the lock, so the named owner no longer holds it (it died, or
            # the directory was copied from a live run): take over, and say so.
            warnings.warn(
                f"knowledge base {self.directory}: taking over the lock left by {_describe(previous)}, "
                "which no longer holds it",
                StaleLockWarning,
                stacklevel=3,
            )
        owner = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "command": " ".join(sys.argv)[:200] or "python",
            "since": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        }
        os.ftruncate(fd, 0)
        os.pwrite(fd, json.dumps(owner).encode(), 0)
        self._fd = fd

    def release(self) -> None:
        """Empties the owner record and drops the lock (nothing when not held)."""
        if self._fd is None:
            return
        try:
            os.ftruncate(self._fd, 0)
            fcntl.flock(self._fd, fcntl.LOCK_UN)
        finally:
            os.close(self._fd)
            self._fd = None


def _read(fd: int) -> dict:
    try:
        data = os.pread(fd, 4096, 0)
        return json.loads(data.decode()) if data.strip() else {}
    except (OSError, ValueError):
        return {}
