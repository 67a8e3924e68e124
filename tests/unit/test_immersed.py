"""The immersed-boundary transfers and forcing (josephine.boundaries.immersed) on a lattice."""

import math

import numpy as np
import pytest

from josephine.boundaries.immersed import (
    body_loads,
    enforce_no_slip,
    make_body,
    marker_points,
    marker_velocities,
    transfer_weights,
)
from josephine.case.settings import BodySettings
from josephine.particles.state import N_STATE, RHO, U, V, X, Y

DX = 0.01


def body(shape="line", points=((0.4, 0.5), (0.6, 0.5)), radius=None, omega=0.0, velocity=(0, 0)):
    settings = BodySettings("b", shape, points, radius, DX, 2.0, velocity, omega, None)
    return make_body(settings, DX)


def lattice(n=100, jitter=0.1, seed=1):
    """Particles on a jittered n x n lattice of spacing DX, water density."""
    g = (np.arange(n) + 0.5) * DX
    xx, yy = np.meshgrid(g, g)
    y = np.zeros((xx.size, N_STATE))
    y[:, X], y[:, Y] = xx.ravel(), yy.ravel()
    y[:, :2] += jitter * DX * np.random.default_rng(seed).standard_normal((len(y), 2))
    y[:, RHO] = 1000.0
    return y, np.full(len(y), 1000.0 * DX * DX)


def test_markers_follow_the_shape():
    line = marker_points(
        BodySettings("p", "line", ((0, 0), (0.1, 0)), None, DX, 2, (0, 0), 0, None)
    )
    assert len(line) == 11 and np.allclose(np.diff(line[:, 0]), DX)
    circle = marker_points(BodySettings("c", "circle", ((1, 1),), 0.1, DX, 2, (0, 0), 0, None))
    assert np.allclose(np.hypot(circle[:, 0] - 1, circle[:, 1] - 1), 0.1)
    assert len(circle) == math.ceil(2 * math.pi * 0.1 / DX)
    square = ((0, 0), (0.1, 0), (0.1, 0.1), (0, 0.1))
    poly = marker_points(BodySettings("s", "polygon", square, None, DX, 2, (0, 0), 0, None))
    assert len(poly) == 40  # closed: each corner once
    assert len({tuple(np.round(p, 12)) for p in poly}) == 40


def test_least_squares_reproduces_linear_fields_exactly():
    """Second order: the fit is exact for a linear velocity field on a disordered lattice."""
    y, _ = lattice()
    y[:, U] = 1.0 + 2.0 * y[:, X] - 3.0 * y[:, Y]
    y[:, V] = -0.5 + 0.7 * y[:, Y]
    b = body(shape="circle", points=((0.5, 0.5),), radius=0.2)
    x_m, _, _ = b.at(0.0)
    candidates = np.arange(len(y))
    count, local, phi = transfer_weights(x_m, y, candidates, b.weights)
    assert count.min() >= 6  # R = 2 dx holds 12.6 on average: twice the fit's 3 unknowns
    sums = np.array([phi[m, : count[m]].sum() for m in range(len(x_m))])
    assert np.allclose(sums, 1.0, atol=1e-12)
    u = marker_velocities(count, local, phi, y, candidates)
    assert np.allclose(u[:, 0], 1.0 + 2.0 * x_m[:, 0] - 3.0 * x_m[:, 1], atol=1e-12)
    assert np.allclose(u[:, 1], -0.5 + 0.7 * x_m[:, 1], atol=1e-12)


def test_forcing_brings_the_markers_to_the_body_velocity_and_conserves_momentum():
    y, m = lattice()
    rng = np.random.default_rng(3)
    y[:, U : V + 1] = 0.05 * rng.standard_normal((len(y), 2))
    b = body(shape="circle", points=((0.5, 0.5),), radius=0.15, omega=0.7)
    t, dt = 0.3, 1e-3
    before = (m[:, None] * y[:, U : V + 1]).sum(axis=0)
    r0 = y[:, :2] - b.origin
    spin_before = (m * (r0[:, 0] * y[:, V] - r0[:, 1] * y[:, U])).sum()
    enforce_no_slip(b, y, m, t, dt)
    x_m, u_b, origin = b.at(t)
    candidates = np.arange(len(y))
    u = marker_velocities(*transfer_weights(x_m, y, candidates, b.weights), y, candidates)
    assert np.abs(u - u_b).max() < 1e-12
    # the fluid gains exactly the momentum the body loses: force of the fluid = -dP/dt
    gained = (m[:, None] * y[:, U : V + 1]).sum(axis=0) - before
    force, moment = body_loads(x_m, b.force, origin)
    assert np.allclose(gained, -force * dt, rtol=1e-10, atol=1e-14)
    # and the angular momentum about the origin matches the moment up to the spreading's
    # lever arm (markers and particles are within R of each other): a few percent
    spin = (m * (r0[:, 0] * y[:, V] - r0[:, 1] * y[:, U])).sum() - spin_before
    assert spin == pytest.approx(-moment * dt, rel=0.05)


def test_rotating_body_moves_its_markers_rigidly():
    b = body(shape="circle", points=((0.5, 0.5),), radius=0.1, omega=2.0, velocity=(0.1, 0))
    x, u, origin = b.at(0.25)
    assert np.allclose(origin, [0.525, 0.5])
    assert np.allclose(np.hypot(*(x - origin).T), 0.1)
    r = x - origin
    assert np.allclose(u, [0.1, 0] + 2.0 * np.column_stack([-r[:, 1], r[:, 0]]))
    angle = np.angle(complex(*(x[0] - origin)))
    assert angle == pytest.approx(0.5)


def test_markers_out_of_the_water_take_no_part():
    y, m = lattice(n=40)  # water up to 0.4 m
    b = body(points=((0.1, 0.2), (0.3, 0.2)))
    dry = body(points=((0.1, 0.8), (0.3, 0.8)))
    y[:, U] = 0.1
    enforce_no_slip(dry, y, m, 0.0, 1e-3)
    assert np.all(dry.force == 0.0) and np.all(y[:, U] == 0.1)
    enforce_no_slip(b, y, m, 0.0, 1e-3)
    # the drag on a plate the water flows along, from the impulse that stops it there
    assert b.force[:, 0].sum() > 0.0 and np.all(np.isfinite(b.force))
