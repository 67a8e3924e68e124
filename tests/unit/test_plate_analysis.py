"""Loads against the waves (josephine.analysis.plate) on signals with a known answer."""

import math

import numpy as np
import pytest

from josephine.analysis.plate import wave_loads

F = 1.75
OMEGA = 2 * math.pi * F


def test_phase_crest_values_and_drag_in_quadrature():
    t = np.arange(0.0, 14.0, 0.01)
    eta = 0.011 * np.cos(OMEGA * (t - 0.1))
    tf = np.arange(0.0, 14.0, 0.004)  # the loads on their own times
    lift = 0.2 - 7.2 * np.cos(OMEGA * (tf - 0.1))  # pushed down under the crests
    drag = 1.5 * np.sin(OMEGA * (tf - 0.1))  # zero at crests and troughs
    loads = wave_loads(t, eta, tf, np.column_stack([drag, lift]), F, periods=10)
    assert loads.periods == 10
    assert loads.eta_amplitude == pytest.approx(0.011, rel=1e-3)
    assert loads.lift_amplitude == pytest.approx(7.2, rel=1e-3)
    assert loads.drag_amplitude == pytest.approx(1.5, rel=1e-3)
    assert abs(abs(loads.lift_phase) - 180.0) < 1.0
    assert abs(abs(loads.drag_phase) - 90.0) < 1.0
    # sampled every 0.01 s, a crest is caught within half a sample of its time: 1 % of 7.2
    assert loads.lift_at_crests == pytest.approx(-7.2, rel=0.01)
    assert loads.lift_at_troughs == pytest.approx(7.2, rel=0.01)
    assert loads.drag_at_crests_troughs < 0.05 * 1.5
    assert loads.mean_lift == pytest.approx(0.2, abs=1e-3)
    assert "lift amplitude 7.199 N/m" in loads.report()


def test_too_short_a_record():
    t = np.arange(0.0, 0.3, 0.01)
    with pytest.raises(ValueError, match="fewer than 10"):
        wave_loads(t, np.zeros_like(t), t, np.zeros((len(t), 2)), F, periods=10)
