"""The live view on viser: watch the robot learn and answer its questions in a browser.

- :func:`serve` mirrors a running robot's :class:`~bt_robot.live.LiveState` on a page.
- :func:`load_run` reads a finished run's directory back into a ``LiveState``
  (:func:`load_recording` also returns the recorded tree snapshots and robot path).
- :class:`~bt_robot.viz.demo.ScriptedRun` is a scripted robot for the view without a simulator.

viser is imported only when a server starts.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from bt_robot.viz.run_dir import Recording, load_recording, load_run

if TYPE_CHECKING:
    from bt_robot.live import LiveState
    from bt_robot.viz.server import ViewServer


def serve(live: "LiveState", host: str = "127.0.0.1", port: int = 0, *, recording: Recording | None = None) -> "ViewServer":
    """Starts the page for ``live`` on ``host:port`` (port 0: a free one) and returns at once.

    The returned server has ``.url``, ``.port`` and ``.stop()``; it runs in its own threads
    and only reads ``live`` (answers go back through ``live.submit_answer``)."""
    from bt_robot.viz.server import ViewServer

    check_bindable(host, port)
    return ViewServer(live, host=host, port=port, recording=recording)


def check_bindable(host: str, port: int) -> None:
    """Raises :class:`~bt_robot.errors.UserError` when ``host`` is not an address of this machine
    or ``port`` is out of range (viser would otherwise fail inside its own thread)."""
    import socket

    from bt_robot.errors import UserError

    if not isinstance(port, int) or not 0 <= port <= 65535:
        raise UserError(f"port {port!r} is not a port number; use 0..65535 (0 = a free port)")
    try:
        infos = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as exc:
        raise UserError(f"cannot listen on {host!r}: not a known address ({exc}); use 127.0.0.1 (this machine) or 0.0.0.0 (all interfaces)") from None
    family, _, _, _, addr = infos[0]
    with socket.socket(family, socket.SOCK_STREAM) as sock:
        try:
            sock.bind((addr[0], 0))
        except OSError as exc:
            raise UserError(f"cannot listen on {host!r}: {exc.strerror or exc}; use 127.0.0.1 (this machine) or 0.0.0.0 (all interfaces)") from None


__all__ = ["serve", "load_run", "load_recording", "Recording"]
