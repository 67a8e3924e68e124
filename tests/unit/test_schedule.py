"""Tests of josephine.simulation.schedule: a step that would stop a sliver short of the end
time or of an exactly hit event is stretched to reach it."""

from __future__ import annotations

import pytest

from josephine.simulation.schedule import SLIVER, Schedule, stretch_over_sliver


def started(control, interval, t=0.0):
    schedule = Schedule(control, interval)
    schedule.start(t)
    return schedule


def test_step_a_sliver_short_of_the_end_reaches_it():
    # endTime 0.1000001 after the write at 0.1: the last step of 1e-7 s
    dt = 1e-4
    t = 0.1 - dt
    end = 0.1000001
    writes = started("adjustableRunTime", 0.1, t)
    assert writes.limit_step(t, dt) == pytest.approx(dt)
    assert stretch_over_sliver(t, dt, end, [writes]) == pytest.approx(end - t, abs=1e-15)
    assert writes.due(t + stretch_over_sliver(t, dt, end, [writes]), 1)  # it fires at the end


def test_step_a_sliver_short_of_an_event_reaches_it():
    dt = 1e-3
    t = 0.05 - dt - 0.5 * SLIVER * dt  # the event at 0.05 half a sliver after this step
    probes = started("adjustableRunTime", 0.05, t)
    assert stretch_over_sliver(t, dt, 1.0, [probes]) == pytest.approx(0.05 - t, abs=1e-15)


def test_step_more_than_a_sliver_short_is_kept():
    dt = 1e-3
    t = 0.05 - dt - 2 * SLIVER * dt
    probes = started("adjustableRunTime", 0.05, t)
    assert stretch_over_sliver(t, dt, 1.0, [probes]) == dt
    # events not hit exactly (runTime, timeStep) are no stops
    assert stretch_over_sliver(t, dt, 1.0, [started("runTime", 0.05, t)]) == dt
    # nor is anything beyond the step that ends the run
    assert stretch_over_sliver(1.0 - dt, dt, 1.0, [probes]) == dt
