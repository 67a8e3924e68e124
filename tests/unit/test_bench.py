"""The benchmark's problems are the ones it claims to time (no timing is asserted here)."""

import ctypes
import ctypes.util
import shutil

import numpy as np
import pytest
from josephine.utilities.josephineBench import (
    REFERENCE,
    SteppedCase,
    checksum,
    compile_reference,
    dam_break,
    evaluate,
    glibc_rand,
    interactions,
    lattice_problem,
    neighbourhood,
    run_reference,
)


def brute_force_pairs(problem) -> int:
    """Ordered pairs (i, j), i != j, closer than 3 eps, over all N^2 pairs."""
    x = problem.y[:, :2]
    r2 = ((x[:, None, :] - x[None, :, :]) ** 2).sum(-1)
    return int((r2 < problem.kernel.cutoff2).sum() - len(x))


@pytest.mark.parametrize("nx, ny, eps_over_dx", [(12, 7, 1.33), (9, 9, 1.0), (16, 5, 1.6)])
def test_interaction_count_is_the_brute_force_count(nx, ny, eps_over_dx):
    problem = lattice_problem(nx, ny, eps_over_dx)
    assert problem.n == nx * ny
    pairs = interactions(problem)
    assert pairs == brute_force_pairs(problem)
    assert pairs > 10 * problem.n  # the lattice is dense enough to mean something


def test_perturbation_is_five_percent_of_dx():
    nx, ny = 30, 20
    problem = lattice_problem(nx, ny, 1.33)
    dx = 1.0 / nx
    offset = (problem.y[:, :2] / dx - 0.5) - np.round(problem.y[:, :2] / dx - 0.5)
    assert np.abs(offset).max() <= 0.025 + 1e-12
    assert np.abs(offset).max() > 0.02


@pytest.mark.skipif(ctypes.util.find_library("c") is None, reason="no C library")
def test_random_numbers_are_glibc_rand():
    libc = ctypes.CDLL(ctypes.util.find_library("c"))
    if not hasattr(libc, "gnu_get_libc_version"):
        pytest.skip("not glibc")
    libc.srand(12345)
    expected = [libc.rand() for _ in range(2000)]
    np.testing.assert_array_equal(glibc_rand(12345, 2000), expected)


@pytest.mark.skipif(shutil.which("gcc") is None or not REFERENCE.is_file(), reason="no gcc or C")
def test_lattice_and_sums_agree_with_the_c_yardstick(tmp_path):
    exe, why = compile_reference(REFERENCE, tmp_path)
    assert exe is not None, why
    nx, ny = 24, 12
    c = run_reference(exe, nx, ny, 1.33, 1, 1)
    problem = lattice_problem(nx, ny, 1.33)
    dydt = np.empty_like(problem.y)
    pairs = evaluate(problem, neighbourhood(problem), dydt)
    assert c.particles == problem.n
    assert c.neighbours == pytest.approx(pairs / problem.n, abs=0.05)
    assert checksum(dydt) == pytest.approx(c.checksum, rel=1e-5)


def test_whole_step_accounts_for_its_parts():
    case = SteppedCase(*dam_break(16, 8, 1.33))
    total = case.step()
    assert case.evaluations == 4  # rk4
    assert case.ghosts > 0 and case.pairs > 0
    assert 0.0 < sum(case.seconds.values()) <= total
