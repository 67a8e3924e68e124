"""An OpenFOAM-like log: the header banner, the closing ``End`` and a progress display.

The banner and ``End`` go to stdout (the log); the progress display goes to stderr by default,
so a log redirected to a file stays free of progress lines while the terminal shows them.
"""

from __future__ import annotations

import datetime as _dt
import os
import shutil
import socket
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

import josephine

_RULE = "-" * 75


def banner(program: str, case: str) -> str:
    """The header block a program prints first, framed like OpenFOAM's.

    Names the program, the josephine version, the case (absolute path), date, time, host,
    process id and number of processes (the solver logs the threads it uses). Returned
    without trailing newline.
    """
    now = _dt.datetime.now()
    box = [
        "josephine: weakly compressible SPH for water waves",
        f"Version: {josephine.__version__}",
        f"Program: {program}",
    ]
    lines = ["/*" + _RULE + "*\\"]
    lines += [f"| {text:<75} |" for text in box]
    lines.append("\\*" + _RULE + "*/")
    info = [
        ("Exec", program),
        ("Date", now.strftime("%b %d %Y")),
        ("Time", now.strftime("%H:%M:%S")),
        ("Host", socket.gethostname()),
        ("PID", str(os.getpid())),
        ("Case", str(Path(case).resolve())),
        ("nProcs", "1"),
    ]
    lines += [f"{key:<7}: {value}" for key, value in info]
    lines += ["", "// " + " ".join("*" * 37) + " //"]
    return "\n".join(lines)


def end_banner() -> str:
    """The last line of a successful run's log, as OpenFOAM's ``End``."""
    return "End"


def _hms(seconds: float) -> str:
    s = max(0, int(round(seconds)))
    return f"{s // 3600:02d}:{s // 60 % 60:02d}:{s % 60:02d}"


def _percent(fraction: float) -> int:
    return int(fraction * 100 + 1e-9)


class Progress:
    """Progress of a run towards `total` (e.g. the end time), with an estimated end.

    The estimate extrapolates the wall-clock rate of progress of `value` since the Progress
    was created. On a terminal, one line is redrawn in place, at most every `min_interval_s`::

        [########............]  42%  Time = 1.26/3  ETA 00:01:23 (ends 14:05:12)  <extra>

    On any other stream (a log file, CI) a plain line is printed each time another 10 % is
    done, so logs stay readable::

        Progress 40%  ETA 00:01:23 (ends 14:05:12)  <extra>

    `stream` defaults to ``sys.stderr`` at construction; `clock` (monotonic seconds) is there
    for tests.
    """

    width = 20

    def __init__(
        self,
        total: float,
        start: float = 0.0,
        *,
        label: str = "Time",
        stream: TextIO | None = None,
        min_interval_s: float = 0.5,
        clock: Callable[[], float] = time.monotonic,
    ):
        self.total = float(total)
        self.start = float(start)
        self.label = label
        self.stream = sys.stderr if stream is None else stream
        self.min_interval_s = min_interval_s
        self._clock = clock
        self._t0 = clock()
        try:
            self._tty = bool(self.stream.isatty())
        except (AttributeError, ValueError):
            self._tty = False
        self._last_draw = -float("inf")
        self._drawn = 0  # length of the line on screen (TTY)
        self._decile = 0  # last 10 % step printed (plain)
        self._value = self.start
        self._extra = ""
        self._closed = False

    def fraction(self, value: float) -> float:
        """Fraction of the run done at `value`, in [0, 1]."""
        span = self.total - self.start
        if span <= 0:
            return 1.0
        return min(1.0, max(0.0, (value - self.start) / span))

    def _timing(self, fraction: float, now: float) -> str:
        elapsed = now - self._t0
        if fraction >= 1.0:
            return f"elapsed {_hms(elapsed)}"
        if fraction <= 0.0 or elapsed <= 0.0:
            return "ETA --:--:--"
        remaining = elapsed * (1.0 - fraction) / fraction
        end = _dt.datetime.now() + _dt.timedelta(seconds=remaining)
        ends = end.strftime("%H:%M:%S" if end.date() == _dt.date.today() else "%b %d %H:%M")
        return f"ETA {_hms(remaining)} (ends {ends})"

    def update(self, value: float, extra: str = "") -> None:
        """Report that the run has reached `value`; `extra` is appended to the line."""
        if self._closed:
            return
        self._value, self._extra = float(value), extra
        now = self._clock()
        fraction = self.fraction(self._value)
        if self._tty:
            if fraction >= 1.0 or now - self._last_draw >= self.min_interval_s:
                self._draw(fraction, now)
            return
        decile = int(fraction * 10 + 1e-9)
        if decile > self._decile:
            self._decile = decile
            line = f"Progress {_percent(fraction):d}%  {self._timing(fraction, now)}"
            self._write(f"{line}  {extra}".rstrip() + "\n")

    def _draw(self, fraction: float, now: float) -> None:
        done = int(fraction * self.width)
        bar = "#" * done + "." * (self.width - done)
        line = (
            f"[{bar}] {_percent(fraction):3d}%  "
            f"{self.label} = {self._value:.6g}/{self.total:.6g}  "
            f"{self._timing(fraction, now)}  {self._extra}"
        ).rstrip()
        line = line[: shutil.get_terminal_size((120, 24)).columns - 1]
        self._write("\r" + line.ljust(self._drawn))
        self._drawn = len(line)
        self._last_draw = now

    def _write(self, text: str) -> None:
        self.stream.write(text)
        self.stream.flush()

    def close(self) -> None:
        """Finish the display (on a terminal: redraw the last state and end the line)."""
        if self._closed:
            return
        if self._tty and self._drawn:
            self._draw(self.fraction(self._value), self._clock())
            self._write("\n")
        self._closed = True

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
