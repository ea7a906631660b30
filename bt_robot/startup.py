"""A run's start-up: Python's cyclic garbage collector held off while it lasts, and its length.

Start-up (``bt-robot run``: the imports of torch and the run's own modules, the KB, the exams,
the embedding read from the prior cache) makes about 190,000 objects the collector tracks, most
of them kept to the end. The collector's full passes (generation 2) walk every one of them:
measured on ``run --no-render --max-ticks 1``, its four full passes took 0.14-0.22 s, and all its
passes 0.20-0.30 s, against 0.07 s in ``import torch`` alone (docs/results/speed/s12/gc.txt).
So the run command turns the collector off (:func:`collector_held`) and the run turns it back
on before its first tick (:func:`start_up_over`), or before it trains session 0 when the prior
cache has no entry for it (training makes garbage, and may last), after :func:`gc.freeze`: what start-up made is
moved to the permanent generation, which later passes skip (they walk only what the run makes
after it; the seeded 2-session run's whole process takes 0.89-0.90x the CPU it took before, its
peak memory 3.5 MiB more: docs/results/speed/startup_whole_s12.txt). Reference counting frees everything without a
cycle all along; what start-up left in cycles (18,838 objects, which a full collection at the
first tick would take 0.1 s to find: s12/frozen.txt) is kept while the run lasts instead of
being collected, and so is a frozen object that the run later drops while it is in a cycle.
Neither changes what a run computes (the seeded runs' files are byte-identical). When the
command returns, the collector is put back as it was (on, nothing frozen): a caller in the same
process is left as before.

:func:`start_up_over` also logs, at debug level (``--log-level debug``), the seconds from the
process's start (as the operating system counts it, to its clock tick) to the first tick.
"""

from __future__ import annotations

import gc
import logging
import os
import time
from collections.abc import Iterator
from contextlib import contextmanager

log = logging.getLogger(__name__)

_held = False  # hold_collector turned the collector off, and it is still off
_froze = False  # start_up_over froze what start-up made (and there was nothing frozen before)


def hold_collector() -> None:
    """Turns the cyclic garbage collector off until :func:`start_up_over` (nothing when it is off already)."""
    global _held
    if gc.isenabled():
        gc.disable()
        _held = True


def holding() -> bool:
    """Whether :func:`hold_collector` turned the collector off and it is still off."""
    return _held


def resume_collector() -> None:
    """The collector, when :func:`hold_collector` turned it off, turned on again with what exists
    now frozen (:func:`gc.freeze`); nothing otherwise. Called before the first tick, and before
    work that makes garbage and may last, such as training session 0 when the prior cache has
    no entry for it."""
    global _held, _froze
    if _held:
        _held = False
        _froze = gc.get_freeze_count() == 0  # someone else's freeze is theirs to undo
        gc.freeze()
        gc.enable()


def start_up_over() -> None:
    """Ends the start-up: :func:`resume_collector`, and the time since the process started logged
    at debug level."""
    resume_collector()
    if log.isEnabledFor(logging.DEBUG):
        since = process_age()
        log.debug("first tick: %s after the process started",
                  f"{since:.3f} s" if since is not None else "(unknown: no /proc/self/stat)")


def restore_collector() -> None:
    """Puts the collector back as it was before :func:`hold_collector`: on, nothing frozen by
    :func:`start_up_over` (a run that ended before its first tick, a caller in the same process
    that goes on)."""
    global _held, _froze
    if _held:
        _held = False
        gc.enable()
    if _froze:
        _froze = False
        gc.unfreeze()


@contextmanager
def collector_held() -> Iterator[None]:
    """:func:`hold_collector` on entry, :func:`restore_collector` on exit."""
    hold_collector()
    try:
        yield
    finally:
        restore_collector()


def process_age() -> float | None:
    """Seconds since this process started, from /proc/self/stat's start time (clock ticks since
    boot) and CLOCK_BOOTTIME; None where there is no /proc (the resolution is the clock tick,
    10 ms on most Linux kernels)."""
    try:
        with open("/proc/self/stat", "rb") as f:
            stat = f.read()
        # the command's name (field 2) is in parentheses and may hold spaces: fields after the last ')'
        fields = stat[stat.rindex(b")") + 2:].split()
        start_ticks = int(fields[19])  # field 22 of proc(5): starttime
        return time.clock_gettime(time.CLOCK_BOOTTIME) - start_ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return None
