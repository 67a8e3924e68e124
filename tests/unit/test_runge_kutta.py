"""Each Runge-Kutta scheme converges at its order on a harmonic oscillator."""

import numpy as np
import pytest

from josephine.integrators.runge_kutta import TABLEAUX, RungeKutta


def oscillator(y, t, dydt):
    dydt[:, 0] = y[:, 1]
    dydt[:, 1] = -y[:, 0]


def final_error(name, n_steps, t_end=2.0):
    rk = RungeKutta(name, (1, 2))
    y = np.array([[1.0, 0.0]])
    dt = t_end / n_steps
    t = 0.0
    for _ in range(n_steps):
        oscillator(y, t, rk.first_stage)
        rk.step(y, t, dt, oscillator)
        t += dt
    return abs(y[0, 0] - np.cos(t_end)) + abs(y[0, 1] + np.sin(t_end))


@pytest.mark.parametrize("name", sorted(TABLEAUX))
def test_order_on_oscillator(name):
    errors = [final_error(name, n) for n in (20, 40, 80)]
    observed = np.log2(errors[1] / errors[2])
    # Halving dt divides the error by 2^order; 0.15 allows for the pre-asymptotic range.
    assert observed == pytest.approx(TABLEAUX[name].order, abs=0.15)
