"""Progress on stderr: :class:`Stages` for long symbolic derivations (with a CPU-time budget),
:class:`SweepProgress` a progress bar for sweeps and simulations."""

from __future__ import annotations

import os
import sys

from rich.console import Console

from robotspec.spec.errors import RobotspecError


class Stages:
    """'robotspec: fk of NAME (N links, symbolic): STAGE ...' lines on stderr for long symbolic derivations.

    Shown when the chain has more than LONG links and stderr is a terminal, or whenever
    ROBOTSPEC_PROGRESS=1 (never with ROBOTSPEC_PROGRESS=0): a line when a stage starts, one
    every HEARTBEAT seconds while it runs, and the elapsed time when the derivation ends
    or is interrupted.

    With a ``budget`` (seconds of CPU time from the block's start, > 0) the derivation is
    stopped when it has used that much (a profiling timer, SIGPROF): a RobotspecError naming the
    budget, the stage it was in and ``alternative`` (the numeric command that answers instead).
    """

    LONG = 8
    HEARTBEAT = 15.0

    def __init__(self, robot, command: str, budget: float = 0.0, alternative: str = ""):
        setting = os.environ.get("ROBOTSPEC_PROGRESS")
        self.enabled = setting == "1" or (setting != "0" and len(robot.links) > self.LONG and sys.stderr.isatty())
        self.prefix = f"robotspec: {command} of {robot.name} ({len(robot.links)} links, symbolic)"
        self.budget, self.alternative, self.current = budget, alternative, "starting"
        self._timer = None

    def __enter__(self):
        import signal
        import time
        self.start = time.monotonic()
        if self.budget > 0:
            self._previous = signal.signal(signal.SIGPROF, self._over_budget)
            signal.setitimer(signal.ITIMER_PROF, self.budget, 1.0)  # again each second, should a handler swallow it
        return self

    def _over_budget(self, *_) -> None:
        raise RobotspecError(f"{self.prefix[len('robotspec: '):]} stopped at its budget of {self.budget:g} s of "
                             f"CPU time while {self.current} (--budget SECONDS sets it, 0 for none); {self.alternative}")

    def _elapsed(self) -> float:
        import time
        return time.monotonic() - self.start

    def _beat(self, text: str) -> None:
        import threading
        self._timer = threading.Timer(self.HEARTBEAT, self._tick, args=(text,))
        self._timer.daemon = True
        self._timer.start()

    def _tick(self, text: str) -> None:
        print(f"{self.prefix}: still {text}, {self._elapsed():.0f} s", file=sys.stderr, flush=True)
        self._beat(text)

    def stage(self, text: str) -> None:
        self.current = text
        if self.enabled:
            if self._timer is not None:
                self._timer.cancel()
            print(f"{self.prefix}: {text} ...", file=sys.stderr, flush=True)
            self._beat(text)

    def __exit__(self, kind, *exc) -> None:
        if self.budget > 0:
            import signal
            signal.setitimer(signal.ITIMER_PROF, 0)
            signal.signal(signal.SIGPROF, self._previous)
        if self._timer is not None:
            self._timer.cancel()
        if self.enabled:
            state = "done" if kind is None else "stopped"
            print(f"{self.prefix}: {state} after {self._elapsed():.1f} s", file=sys.stderr, flush=True)


class SweepProgress:
    """A rich progress bar on stderr that appears only once a sweep has taken more than a moment.

    Disabled with --quiet or when stderr is not a terminal.
    """

    DELAY = 0.5

    def __init__(self, enabled: bool):
        self._progress = None
        if enabled:
            import threading

            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
            self._progress = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                                      TimeElapsedColumn(), console=Console(stderr=True), transient=True)
            self._timer = threading.Timer(self.DELAY, self._progress.start)

    def __enter__(self):
        if self._progress is not None:
            self._timer.start()
        return self

    def __exit__(self, *exc) -> None:
        if self._progress is not None:
            self._timer.cancel()
            self._timer.join()
            self._progress.stop()

    def stage(self, description: str, total: int | None = None):
        """Start a stage; returns progress(done, total) for it (None when disabled)."""
        if self._progress is None:
            return None
        for task in self._progress.tasks:  # the stages before this one are done
            self._progress.update(task.id, completed=task.total or 1, total=task.total or 1)
        task = self._progress.add_task(description, total=total)
        return lambda done, total: self._progress.update(task, completed=done, total=total)
