"""Function-object output (probes, forces, ...) in OpenFOAM's column format.

A function object ``<name>`` of a run that starts at time t0 writes its tables under
``postProcessing/<name>/<time_name(t0)>/<file>``: ``#`` header lines, then one row per time::

    # Probe 0 (3.22 0.16 0)
    # Probe 1 (3.22 0.1152 0)
    #           Time              0              1
            0.001          123.4          100.2

Columns are fixed-width; a scalar is a number, a vector is ``(x y z)``.

Restart semantics, as OpenFOAM: a run restarted from t0 writes into the folder of t0. When that
file already exists (a rerun from the same time), it keeps its rows with times before t0 only;
the file is rewritten so atomically before appending. `collect_series` stitches the folders of
successive restarts into one series.

Post-processing over written times (josephineProbes, josephineForces) never replaces what a
run recorded: where ``postProcessing/<name>/`` already holds ``<file>`` under any start time (the
run's record, or an earlier program's where the run had none), it writes ``<file>_<time>``
(``force_0.dat``, ``p_0.02``) in the folder of its first time, as OpenFOAM's postProcess does;
`collect_series` reads ``<file>``, the record, only.

Each row is written with a single ``os.write`` of the whole line, so a run that is killed leaves
whole rows only (at worst one partial last line, which `read_column_file` drops).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from josephine.errors import JosephineError
from josephine.io.atomic import atomic_write_text
from josephine.io.timedirs import parse_time_name

WIDTH = 15
_TIME_DIGITS = 10
_VALUE_DIGITS = 8


def _tolerance(t: float) -> float:
    return 1e-9 * max(1.0, abs(t))


def _field(text: str) -> str:
    return text.rjust(WIDTH) if len(text) < WIDTH else " " + text


def _format_value(value: float | Sequence[float]) -> str:
    if np.ndim(value) == 0:
        return f"{float(value):.{_VALUE_DIGITS}g}"
    return "(" + " ".join(f"{float(v):.{_VALUE_DIGITS}g}" for v in np.ravel(value)) + ")"


def _split_rows(text: str) -> tuple[list[str], list[str]]:
    """Header lines and complete data lines of a column file's text (partial last line dropped)."""
    lines = text.split("\n")[:-1]  # the last piece is '' or a partial row
    header = [line for line in lines if line.lstrip().startswith("#")]
    rows = [line for line in lines if line.strip() and not line.lstrip().startswith("#")]
    return header, rows


class ColumnFile:
    """An appendable table ``postProcessing/<name>/<start_time_name>/<file_name>``.

    `header_lines` are written as ``# <line>``, then a ``#`` line with the column names
    (``Time`` first). If the file exists, rows at times from the start time on are dropped (see
    the module docstring); if rows are kept, the header must be the same as before.

    With `beside_records` (post-processing over written times), the records ``<file_name>``
    of the function object under any start time are left alone (`run_records`) and the table
    is ``<file_name>_<start_time_name>`` instead (see the module docstring).
    """

    def __init__(
        self,
        case: Path,
        name: str,
        start_time_name: str,
        file_name: str,
        header_lines: list[str],
        column_names: list[str],
        *,
        beside_records: bool = False,
    ):
        self._fd: int | None = None
        start = parse_time_name(start_time_name)
        if start is None:
            raise ValueError(f"start time name {start_time_name!r} is not a number")
        self.path = Path(case) / "postProcessing" / name / start_time_name / file_name
        self.run_records: list[Path] = []  # the records this table stands beside
        if beside_records:
            self.run_records = record_files(case, name, file_name)
            if self.run_records:
                stem, dot, extension = file_name.partition(".")
                self.path = self.path.with_name(f"{stem}_{start_time_name}{dot}{extension}")
        self.columns = len(column_names)
        header = [f"# {line}".rstrip() for line in header_lines]
        header.append("#" + "Time".rjust(WIDTH - 1) + "".join(_field(n) for n in column_names))
        kept: list[str] = []
        if self.path.exists():
            old_header, rows = _split_rows(self.path.read_text(encoding="utf-8"))
            kept = [row for row in rows if _row_time(row, self.path) < start - _tolerance(start)]
            if kept and old_header != header:
                raise JosephineError(
                    "the existing file has other columns than this run writes (the function "
                    f"object's settings changed); remove '{self.path.parent}' or restart from "
                    "another time",
                    file=str(self.path),
                )
        atomic_write_text(self.path, "".join(line + "\n" for line in header + kept))
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)

    def append(self, time: float, values: Sequence[float | Sequence[float]]) -> None:
        """Append the row of `time`: one value (scalar or vector) per column."""
        if self._fd is None:
            raise ValueError(f"{self.path} is closed")
        if len(values) != self.columns:
            raise ValueError(f"{self.path}: {len(values)} values for {self.columns} columns")
        line = _field(f"{float(time):.{_TIME_DIGITS}g}")
        line += "".join(_field(_format_value(v)) for v in values) + "\n"
        data = line.encode("utf-8")
        while data:
            data = data[os.write(self._fd, data) :]

    def close(self) -> None:
        """Close the file (idempotent)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> ColumnFile:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        self.close()


def probe_header(locations: np.ndarray) -> tuple[list[str], list[str]]:
    """Header lines (``Probe i (x y z)``) and column names (``i``) for probes at `locations`."""
    locations = np.asarray(locations, dtype=float)
    if locations.ndim != 2:
        raise ValueError(f"probe locations must be an (n, dim) array, got shape {locations.shape}")
    header = [
        f"Probe {i} (" + " ".join(f"{x:.6g}" for x in point) + ")"
        for i, point in enumerate(locations)
    ]
    return header, [str(i) for i in range(len(locations))]


def _row_time(row: str, path: Path) -> float:
    try:
        return float(row.split(None, 1)[0])
    except ValueError:
        raise JosephineError(
            f"cannot read the time of row '{row.strip()}'", file=str(path)
        ) from None


def read_column_file(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Read a column file: times ``(T,)`` and values ``(T, ncol)``.

    ``#`` lines are skipped; a partial last line (a run killed while writing) is dropped.
    Vector columns come back flattened: ``(x y z)`` gives three columns.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise JosephineError("file not found", file=str(path)) from None
    rows = []
    for number, line in enumerate(text.split("\n")[:-1], start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        try:
            row = [float(x) for x in line.replace("(", " ").replace(")", " ").split()]
        except ValueError:
            raise JosephineError("expected a row of numbers", file=str(path), line=number) from None
        if rows and len(row) != len(rows[0]):
            raise JosephineError(
                f"row of {len(row)} numbers, the rows before have {len(rows[0])}",
                file=str(path),
                line=number,
            )
        rows.append(row)
    if not rows:
        return np.empty(0), np.empty((0, 0))
    table = np.array(rows)
    return table[:, 0], table[:, 1:]


def record_files(case: Path, name: str, file_name: str) -> list[Path]:
    """The files ``postProcessing/<name>/<startTime>/<file_name>`` in order of their start
    time: the record `collect_series` stitches."""
    base = Path(case) / "postProcessing" / name
    folders = sorted(
        (start, path)
        for path in (base.iterdir() if base.is_dir() else [])
        if (start := parse_time_name(path.name)) is not None and (path / file_name).is_file()
    )
    return [folder / file_name for _, folder in folders]


def collect_series(case: Path, name: str, file_name: str) -> tuple[np.ndarray, np.ndarray]:
    """Stitch ``postProcessing/<name>/*/<file_name>`` of successive restarts into one series.

    Folders are taken in order of their start time; the rows of a later folder replace the
    earlier rows at times from its start time on.
    """
    files = record_files(case, name, file_name)
    if not files:
        base = Path(case) / "postProcessing" / name
        raise JosephineError(f"no function-object output '{base}/<startTime>/{file_name}'")
    times, values = np.empty(0), None
    for path in files:
        start = parse_time_name(path.parent.name)
        t, v = read_column_file(path)
        if values is None or len(times) == 0:
            times, values = t, v
            continue
        if len(t) and v.shape[1] != values.shape[1]:
            raise JosephineError(
                f"{v.shape[1]} columns where the earlier output has {values.shape[1]}",
                file=str(path),
            )
        keep = times < start - _tolerance(start)
        if len(t):
            times, values = np.concatenate([times[keep], t]), np.concatenate([values[keep], v])
        else:
            times, values = times[keep], values[keep]
    return times, values
