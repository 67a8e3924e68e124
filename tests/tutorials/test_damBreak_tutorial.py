"""The damBreak tutorial end to end from a copy: particles, solver, probes during the run and
afterwards, and a restart from the latest time that gives the uninterrupted run's result."""

import subprocess
from pathlib import Path

import numpy as np
from casebuilder import copy_tutorial, run_program, set_entry

from josephine.io.fields import read_field
from josephine.io.functionobjectfiles import read_column_file


def copy_damBreak(dest: Path, *, end_time: float, resolution: int = 20) -> Path:
    copy_tutorial("damBreak", dest)
    set_entry(dest / "system/particleDict", "resolution", str(resolution))
    set_entry(dest / "system/controlDict", "endTime", f"{end_time:g}")
    set_entry(dest / "system/controlDict", "writeInterval", "0.02")
    return dest


def test_allrun_produces_wall_pressure(tmp_path):
    case = copy_damBreak(tmp_path / "damBreak", end_time=0.02)
    result = subprocess.run(["sh", str(case / "Allrun")], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    t, p = read_column_file(case / "postProcessing/wallPressure/0/p")
    assert t[0] == 0.0 and abs(t[-1] - 0.02) < 1e-12 and p.shape[1] == 3
    log = (case / "log.josephineSolver").read_text()
    assert "Time = 0.02" in log and "interactions/s" in log


def test_restart_from_latest_time_is_bitwise(tmp_path):
    straight = copy_damBreak(tmp_path / "straight", end_time=0.04)
    run_program("josephineParticles", straight)
    run_program("josephineSolver", straight)

    restarted = copy_damBreak(tmp_path / "restarted", end_time=0.02)
    run_program("josephineParticles", restarted)
    run_program("josephineSolver", restarted)
    set_entry(restarted / "system/controlDict", "endTime", "0.04")
    log = run_program("josephineSolver", restarted).stdout
    assert "Starting time loop at t = 0.02 s" in log
    for field in ("x", "U", "rho", "id"):
        a = read_field(straight / "0.04" / field)
        b = read_field(restarted / "0.04" / field)
        assert np.array_equal(a, b), field  # bitwise: the scheme keeps no hidden state
    # the probes continue in a folder of their own, as OpenFOAM's do, with the same values
    t1, p1 = read_column_file(straight / "postProcessing/wallPressure/0/p")
    t2, p2 = read_column_file(restarted / "postProcessing/wallPressure/0.02/p")
    later = t1 >= 0.02 - 1e-12
    assert np.array_equal(t1[later], t2) and np.array_equal(p1[later], p2)


def test_probes_utility_matches_the_run(tmp_path):
    case = copy_damBreak(tmp_path / "damBreak", end_time=0.04)
    # probes in the water, where the values are not trivially zero (one still reads the tank
    # of particleDict: a tank nothing reads would be an unknown keyword)
    set_entry(
        case / "system/controlDict",
        "probeLocations",
        '((0.3 0.1 0) (0 0.3 0) (1.1 #calc "$tank/H - 0.1" 0))',
        nested=True,
    )
    run_program("josephineParticles", case)
    run_program("josephineSolver", case)
    run_program("josephineProbes", case, "-time", "0.02:0.04")
    t_run, p_run = read_column_file(case / "postProcessing/wallPressure/0/p")
    # beside the run's record, never over it (tests/tutorials/test_post_processing.py)
    t_post, p_post = read_column_file(case / "postProcessing/wallPressure/0.02/p_0.02")
    assert len(t_post) == 2 and (p_post > 100.0).all()
    for t, row in zip(t_post, p_post, strict=True):
        k = np.argmin(np.abs(t_run - t))
        assert abs(t_run[k] - t) < 1e-12
        np.testing.assert_array_equal(row, p_run[k])


def test_result_does_not_depend_on_the_thread_count(tmp_path):
    """Each particle sums its neighbours in a fixed order (gather form, no atomics), so one
    and two threads give bitwise the same particles."""
    fields = {}
    for threads in ("1", "2"):
        case = copy_damBreak(tmp_path / f"threads{threads}", end_time=0.04)
        run_program("josephineParticles", case)
        run_program("josephineSolver", case, env={"NUMBA_NUM_THREADS": threads})
        fields[threads] = [read_field(case / "0.04" / f) for f in ("x", "U", "rho")]
    for a, b in zip(fields["1"], fields["2"], strict=True):
        assert np.array_equal(a, b)
