"""A person at a terminal: the question is printed, the answer read in a background thread."""

from __future__ import annotations

import io
import queue
import sys
import threading
from typing import IO

from bt_robot.hri.questions import Question

MAX_LINE = 4096
"""Characters of a line read as the answer."""


class TerminalHuman:
    """Reads one line per question; the tick thread only polls a queue, so it never blocks.

    The reader thread starts at the first question and reads a line only while a question is
    pending, so text typed earlier is not taken for an answer to a later question. At end of
    input (Ctrl-D, a closed pipe) the human stays silent from then on. Bytes that are not text
    in the input's encoding are read as U+FFFD, and a line is read at most :data:`MAX_LINE`
    characters far (the rest of it is skipped): whatever is typed is an answer.
    """

    def __init__(self, input: IO[str] = sys.stdin, output: IO[str] = sys.stdout, name: str = "terminal",
                 prompt: str = "you> ") -> None:
        self.name = name
        self.input, self.output, self.prompt = input, output, prompt
        self._wanted = threading.Event()
        self._answers: queue.Queue[tuple[str, str]] = queue.Queue()
        self._current: str | None = None
        self._thread: threading.Thread | None = None
        self._closed = threading.Event()
        self._arrived = threading.Event()  # set when the reader has put an answer in the queue
        self.eof = False
        reconfigure = getattr(input, "reconfigure", None)  # a text stream over bytes (sys.stdin)
        if reconfigure is not None:
            try:
                reconfigure(errors="replace")
            except (ValueError, OSError, io.UnsupportedOperation):  # a stream that cannot change: read as it is
                pass

    def ask(self, q: Question, now: float) -> None:
        """Put the question ``q`` to the person (``now``: the simulated time, seconds)."""
        self._current = q.id
        self.output.write(f"robot> {q.text}\n{self.prompt}")
        self.output.flush()
        if self._thread is None:
            self._thread = threading.Thread(target=self._read, name="terminal-human", daemon=True)
            self._thread.start()
        self._wanted.set()

    def poll(self, now: float) -> str | None:
        """The person's answer when there is one, else None (never blocks)."""
        while True:
            try:
                qid, text = self._answers.get_nowait()
            except queue.Empty:
                return None
            if qid == self._current:
                self._current = None
                return text

    def wait(self, timeout: float) -> None:
        """Blocks the caller at most ``timeout`` seconds while a question waits for its answer and
        none has been read yet, so the tick thread lets the reader run instead of spinning (the
        loop's ticks per answer no longer depend on how soon the reader thread gets the GIL)."""
        if self._current is not None and not self.eof and self._answers.empty():
            self._arrived.wait(timeout)
        self._arrived.clear()

    @property
    def gone(self) -> bool:
        """Whether the input ended (Ctrl-D, a closed pipe) with no answer left to read: nothing this
        person types can reach the robot any more."""
        return self.eof and self._answers.empty()

    def close(self) -> None:
        """Stop asking (nothing is pending after this)."""
        self._closed.set()
        self._wanted.set()
        self._current = None

    def _read(self) -> None:
        while not self._closed.is_set():
            self._wanted.wait()
            if self._closed.is_set():
                return
            self._wanted.clear()
            line = self._line()
            if line is None:
                self.eof = True
                return
            qid = self._current  # the line answers the question on screen when it was typed
            if qid is not None:
                self._answers.put((qid, line))
                self._arrived.set()

    def _line(self) -> str | None:
        """The next line (at most :data:`MAX_LINE` characters of it), None at end of input."""
        try:
            line = self.input.readline(MAX_LINE)
            if not line:
                return None
            rest = line
            while not rest.endswith("\n"):  # a long line: skip the rest of it
                rest = self.input.readline(MAX_LINE)
                if not rest:
                    break
        except (OSError, ValueError):  # the input was closed under the reader
            return None
        return line.rstrip("\n")
