"""What a running simulation shows on stderr: a note while numba compiles the
kernels (the first run after install: a minute or more that would look like a
hang), and a progress bar for runs longer than BAR_AFTER seconds. Both off with
-q; the bar also when stderr is not a terminal."""
from __future__ import annotations

import sys
import threading
import time

import click

#: seconds of integration after which the progress bar appears
BAR_AFTER = 2.0
#: seconds of loading the kernels after which the compile note appears
NOTE_AFTER = 1.0
WIDTH = 24


class RunProgress:
    """A progress callback for fe2flex.simulation.run.simulate (it receives
    compiled.Progress), drawing on ``stream`` (stderr)."""

    def __init__(self, quiet: bool = False, stream=None, label: str = ""):
        self.quiet = quiet
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.label = label
        self._timer = None
        self._drawn = False
        self._started = None

    def _say(self, text: str) -> None:
        click.echo(text, file=self.stream)

    def _note_compiling(self) -> None:
        from ..simulation.compiled import cache_location
        where = cache_location()
        self._say("fe2flex: preparing the compiled simulation kernels (numba compiles them once after "
                  "install, a minute or more; then they load from its cache"
                  + (f" in {where}" if where else "") + ") ...")

    def __call__(self, p) -> None:
        if self.quiet:
            return
        if p.phase == "compile":
            if p.wall == 0.0 and not p.note:
                self._timer = threading.Timer(NOTE_AFTER, self._note_compiling)
                self._timer.daemon = True
                self._timer.start()
                return
            if self._timer is not None:
                self._timer.cancel()
                self._timer = None
            if p.note == "compiled" and p.wall > NOTE_AFTER:
                self._say(f"fe2flex: kernels compiled in {p.wall:.1f} s (once: later runs load them from "
                          "numba's cache)")
            return
        if p.phase == "integrate":
            if self._started is None:
                self._started = time.perf_counter() - p.wall
            if self.tty and p.wall >= BAR_AFTER:
                self._draw(p)
            return
        if p.phase in ("done", "stopped") and self._drawn:
            if p.phase == "done":
                self._draw(p)
            self.stream.write("\n")          # the error's line (if any) on a line of its own
            self.stream.flush()
            self._drawn = False

    def _draw(self, p) -> None:
        frac = min(max(p.time / p.duration, 0.0), 1.0) if p.duration > 0 else 1.0
        n = int(round(frac * WIDTH))
        tried = p.steps + p.rejected
        rej = f"{100.0 * p.rejected / tried:.0f} %" if tried else "-"
        line = (f"\r{self.label}[{'#' * n}{'.' * (WIDTH - n)}] t = {p.time:.4g} / {p.duration:.4g} s, "
                f"{p.steps} steps ({rej} rejected), {p.wall:.1f} s")
        self._drawn = True                   # first: Ctrl-C may land while the bar is written
        self.stream.write(line + "\x1b[K")
        self.stream.flush()
