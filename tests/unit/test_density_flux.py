"""The Rusanov flux of eq. (4), with n_ij from i to j, damps density noise; pair forces are
antisymmetric (momentum is conserved by the pair terms)."""

import numpy as np
import pytest
from driver import integrate

from josephine.boundaries.ghosts import Walls
from josephine.kernels.gaussian import gaussian_kernel
from josephine.physics.eos import tait_eos
from josephine.physics.terms import MorrisViscosity, RusanovFlux
from josephine.simulation.scene import Scene, static_walls

RHO0, G = 1000.0, 9.81


def still_column(dx=0.01, width=0.2, height=0.2, noise=0.005, seed=3):
    """A hydrostatic column with random density noise of relative size `noise`."""
    c0 = 10 * np.sqrt(G * height)
    eos = tait_eos(RHO0, c0)
    n = int(round(width / dx)), int(round(height / dx))
    i, j = np.meshgrid(np.arange(n[0]), np.arange(n[1]))
    y = np.zeros((i.size, 5))
    y[:, 0] = (i.ravel() + 0.5) * dx
    y[:, 1] = (j.ravel() + 0.5) * dx
    p = RHO0 * G * (height - y[:, 1])
    rho_h = RHO0 * (1 + p / eos.b) ** (1 / 7)
    y[:, 4] = rho_h * (1 + noise * np.random.default_rng(seed).uniform(-1, 1, len(y)))
    m = rho_h * dx * dx
    walls = static_walls([(0, 0), (width, 0), (0, 0)], [(1, 0), (-1, 0), (0, 1)])
    return y, m, rho_h, eos, walls


def scene(dx, eos, walls, flux):
    kernel = gaussian_kernel(1.33 * dx)
    return Scene(dx, kernel, eos, (0.0, -G), None, flux, walls, ("l", "r", "b"))


def noise_after(flux, steps=60):
    dx = 0.01
    y, m, rho_h, eos, walls = still_column(dx)
    sc = scene(dx, eos, walls, flux)
    dt = 0.2 * sc.kernel.eps / eos.c0

    def f(state, t, dydt):
        sc.derivative(state, m, t, dydt)

    before = np.std(y[:, 4] / rho_h - 1)
    integrate(y, m, f, steps * dt, dt)
    return np.std(y[:, 4] / rho_h - 1) / before


def test_rusanov_flux_damps_density_noise():
    with_flux = noise_after(RusanovFlux(0.0, 0.0))
    without = noise_after(None)
    # 60 steps = 12 eps/c0: the noise has crossed only a few kernel radii acoustically, so
    # without the flux it stays (ratio ~1); the flux's diffusion c eps removes most of it.
    assert with_flux < 0.5
    assert with_flux < 0.5 * without


def test_anti_diffusive_sign_would_amplify_noise():
    """Only n_ij = (x_j - x_i)/r_ij (the paper's words) damps density differences; the sign
    of the paper's formula, (x_i - x_j)/r_ij, makes the density variance grow. Checked on the
    flux term written in numpy, sum_j (rho_j - rho_i) n_ij . grad_w_ij V_j."""
    from test_rhs import random_cloud

    y, m, dx = random_cloud()
    kernel = gaussian_kernel(1.33 * dx)
    x, rho = y[:, :2], y[:, 4]
    x_ij = x[:, None] - x[None]
    r2 = (x_ij**2).sum(-1)
    inside = (r2 < kernel.cutoff2) & ~np.eye(len(m), dtype=bool)
    r = np.sqrt(np.where(inside, r2, 1.0))
    grad = (-2 / kernel.eps**2 * np.exp(-r2 / kernel.eps**2) * kernel.inv_norm)[..., None] * x_ij
    grad[~inside] = 0
    for n_ij, grows in ((-x_ij / r[..., None], False), (x_ij / r[..., None], True)):
        rate = ((rho[None, :] - rho[:, None]) * (n_ij * grad).sum(-1) * (m / rho)[None]).sum(1)
        variance_rate = ((rho - rho.mean()) * rate).sum()  # half d/dt of sum (rho - mean)^2
        assert (variance_rate > 0) == grows


def test_pair_forces_are_antisymmetric():
    """sum_i m_i (du_i/dt - g) = 0 for the pressure and viscous terms on a cloud without
    walls: every pair force appears twice with opposite signs."""
    from test_rhs import no_walls, random_cloud

    y, m, dx = random_cloud()
    eos = tait_eos(RHO0, 20.0)
    sc = Scene(
        dx,
        gaussian_kernel(1.33 * dx),
        eos,
        (0.0, -G),
        MorrisViscosity(1e-3, 0.01 * (1.33 * dx) ** 2),
        RusanovFlux(0.0, 0.0),
        no_walls(),
        (),
    )
    assert isinstance(sc.walls, Walls)
    dydt = np.empty_like(y)
    sc.derivative(y, m, 0.0, dydt)
    force = (m[:, None] * (dydt[:, 2:4] - np.array([0.0, -G]))).sum(0)
    scale = (m[:, None] * np.abs(dydt[:, 2:4])).sum(0)
    np.testing.assert_allclose(force, 0.0, atol=1e-12 * scale.max())
    # The mass flux of the Rusanov term, sum_i V_i (its drho_i/dt), is antisymmetric too.
    only_flux = Scene(dx, sc.kernel, eos, (0.0, 0.0), None, RusanovFlux(0.0, 0.0), no_walls(), ())
    zero_u = y.copy()
    zero_u[:, 2:4] = 0
    only_flux.derivative(zero_u, m, 0.0, dydt)
    mass_rate = (m / zero_u[:, 4] * dydt[:, 4]).sum()
    assert mass_rate == pytest.approx(
        0.0, abs=1e-12 * (m / zero_u[:, 4] * np.abs(dydt[:, 4])).sum()
    )


def test_flux_coefficient_scales_the_flux():
    """psi multiplies the Rusanov term and nothing else: with the velocity zero, drho/dt is the
    flux alone, so psi = 0.1 gives exactly a tenth of psi = 1 (to round-off)."""
    from test_rhs import no_walls, random_cloud

    y, m, dx = random_cloud()
    y[:, 2:4] = 0
    eos = tait_eos(RHO0, 20.0)
    rates = []
    for psi in (1.0, 0.1):
        sc = Scene(
            dx,
            gaussian_kernel(1.33 * dx),
            eos,
            (0.0, 0.0),
            None,
            RusanovFlux(0.0, 0.0, psi),
            no_walls(),
            (),
        )
        dydt = np.empty_like(y)
        sc.derivative(y, m, 0.0, dydt)
        rates.append(dydt[:, 4].copy())
    assert np.abs(rates[0]).max() > 0
    np.testing.assert_allclose(
        rates[1], 0.1 * rates[0], rtol=1e-12, atol=1e-12 * np.abs(rates[0]).max()
    )
