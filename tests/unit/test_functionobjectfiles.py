"""Tests of josephine.io.functionobjectfiles: column tables, restarts, stitched series."""

from __future__ import annotations

import numpy as np
import pytest

from josephine.errors import JosephineError
from josephine.io.functionobjectfiles import (
    ColumnFile,
    collect_series,
    probe_header,
    read_column_file,
)

LOCATIONS = np.array([[3.22, 0.16, 0.0], [3.22, 0.1152, 0.0]])


def probes(case, start="0"):
    header, columns = probe_header(LOCATIONS)
    return ColumnFile(case, "probes", start, "p", header, columns)


def test_probe_header():
    header, columns = probe_header(LOCATIONS)
    assert header == ["Probe 0 (3.22 0.16 0)", "Probe 1 (3.22 0.1152 0)"]
    assert columns == ["0", "1"]
    with pytest.raises(ValueError):
        probe_header(np.zeros(3))


def test_round_trip(tmp_path):
    with probes(tmp_path) as f:
        f.append(0.001, [123.4, 100.2])
        f.append(0.002, [-1e-5, 1e7])
    path = tmp_path / "postProcessing" / "probes" / "0" / "p"
    lines = path.read_text().splitlines()
    assert lines[:2] == ["# Probe 0 (3.22 0.16 0)", "# Probe 1 (3.22 0.1152 0)"]
    assert lines[2].split() == ["#", "Time", "0", "1"]
    assert lines[3].split() == ["0.001", "123.4", "100.2"]
    assert len({len(line) for line in lines[2:]}) == 1  # fixed-width columns
    times, values = read_column_file(path)
    np.testing.assert_array_equal(times, [0.001, 0.002])
    np.testing.assert_array_equal(values, [[123.4, 100.2], [-1e-5, 1e7]])


def test_vector_columns(tmp_path):
    with ColumnFile(tmp_path, "forces", "0", "force", [], ["total"]) as f:
        f.append(0.5, [(1.0, -2.0, 3.5)])
    path = tmp_path / "postProcessing" / "forces" / "0" / "force"
    assert "(1 -2 3.5)" in path.read_text()
    times, values = read_column_file(path)
    np.testing.assert_array_equal(values, [[1.0, -2.0, 3.5]])


def test_append_checks(tmp_path):
    f = probes(tmp_path)
    with pytest.raises(ValueError):
        f.append(0.1, [1.0])
    f.close()
    with pytest.raises(ValueError):
        f.append(0.1, [1.0, 2.0])


def test_partial_trailing_row_dropped(tmp_path):
    with probes(tmp_path) as f:
        f.append(0.1, [1.0, 2.0])
    path = f.path
    with open(path, "a") as raw:
        raw.write("        0.2        3.0")  # killed mid-row
    times, values = read_column_file(path)
    np.testing.assert_array_equal(times, [0.1])
    assert values.shape == (1, 2)


def test_read_errors(tmp_path):
    with pytest.raises(JosephineError, match="file not found"):
        read_column_file(tmp_path / "missing")
    bad = tmp_path / "bad"
    bad.write_text("# header\n0.1 1 2\n0.2 x 3\n")
    with pytest.raises(JosephineError, match=r"bad:3: expected a row"):
        read_column_file(bad)
    bad.write_text("0.1 1 2\n0.2 3\n")
    with pytest.raises(JosephineError, match="row of 2 numbers"):
        read_column_file(bad)
    empty = tmp_path / "empty"
    empty.write_text("# only a header\n")
    times, values = read_column_file(empty)
    assert times.shape == (0,)


def test_rerun_from_same_start_truncates(tmp_path):
    with probes(tmp_path, "0.5") as f:
        for t in (0.5, 0.6, 0.7):
            f.append(t, [t, 2 * t])
    with probes(tmp_path, "0.5") as f:
        assert read_column_file(f.path)[0].size == 0  # rows from 0.5 on dropped
        f.append(0.5, [9.0, 9.0])
    times, values = read_column_file(f.path)
    np.testing.assert_array_equal(times, [0.5])
    assert f.path.read_text().count("# Probe 0") == 1


def test_rerun_keeps_rows_before_start(tmp_path):
    path = tmp_path / "postProcessing" / "probes" / "0.5" / "p"
    with probes(tmp_path, "0.5") as f:
        pass
    with open(path, "a") as raw:  # rows before the start time (e.g. written by hand)
        raw.write("0.4 1 1\n0.6 2 2\n")
    with probes(tmp_path, "0.5") as f:
        f.append(0.5, [3.0, 3.0])
    np.testing.assert_array_equal(read_column_file(path)[0], [0.4, 0.5])


def test_rerun_with_other_columns_refused(tmp_path):
    path = tmp_path / "postProcessing" / "probes" / "0.5" / "p"
    with probes(tmp_path, "0.5"):
        pass
    with open(path, "a") as raw:
        raw.write("0.4 1 1\n")
    with pytest.raises(JosephineError, match="other columns"):
        ColumnFile(tmp_path, "probes", "0.5", "p", ["Probe 0 (0 0 0)"], ["0"])


def test_collect_series_stitches_restarts(tmp_path):
    with probes(tmp_path, "0") as f:
        for t in (0.0, 0.1, 0.2, 0.3, 0.4):
            f.append(t, [t, -t])
    with probes(tmp_path, "0.25") as f:  # restart from 0.25 overrides 0.3 and 0.4
        for t in (0.25, 0.35):
            f.append(t, [10 + t, -10 - t])
    # A rerun from 1e-05, killed before its first row, supersedes 0.1 and 0.2 of folder 0.
    with probes(tmp_path, "1e-05"):
        pass
    (tmp_path / "postProcessing" / "probes" / "notATime").mkdir()
    times, values = collect_series(tmp_path, "probes", "p")
    np.testing.assert_allclose(times, [0.0, 0.25, 0.35])
    np.testing.assert_allclose(values[:, 0], [0.0, 10.25, 10.35])


def test_collect_series_missing(tmp_path):
    with pytest.raises(JosephineError, match="no function-object output"):
        collect_series(tmp_path, "probes", "p")
