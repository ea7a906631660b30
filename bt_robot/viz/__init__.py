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

    return ViewServer(live, host=host, port=port, recording=recording)


__all__ = ["serve", "load_run", "load_recording", "Recording"]
