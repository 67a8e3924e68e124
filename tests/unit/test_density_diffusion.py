"""delta-SPH's density diffusion (densityFlux deltaSPH, with the renormalised density
gradient; densityFlux fourtakas, on the dynamic density) against plain-numpy O(N^2)
evaluations, beside walls (a corner: ghosts mirrored once and twice), and the properties
that make it delta-SPH's: no diffusion of a linear density field, mass conserved by pairs,
density noise damped."""

import numpy as np
import pytest

from josephine.boundaries.ghosts import make_ghosts
from josephine.case.settings import PhysicalSettings, SchemeSettings
from josephine.kernels.gaussian import gaussian_kernel
from josephine.neighbours.celllist import build_neighbourhood
from josephine.physics.density_gradient import with_density_gradient
from josephine.physics.eos import tait_eos
from josephine.physics.rhs import evaluate_rhs
from josephine.physics.schemes import SCHEMES
from josephine.physics.terms import DeltaSPHDiffusion, FourtakasDiffusion
from tests.unit.test_correction import corner_walls
from tests.unit.test_rhs import C0, RHO0, G, no_walls, random_cloud

DELTA = 0.1
PHYSICAL = PhysicalSettings(RHO0, 0.0, C0, G)


def record(name, kernel):
    """The registry's record of densityFlux `name`, delta = DELTA."""
    schemes = SchemeSettings("gaussian", 1.33, name, 1.0, "none", density_diffusion_delta=DELTA)
    return SCHEMES["densityFlux"][name](schemes, PHYSICAL, kernel, None)


def diffusion_rate(y, m, kernel, walls, flux):
    """drho/dt with the velocities zero and no other term: the diffusion alone."""
    y = y.copy()
    y[:, 2:4] = 0.0
    eos = tait_eos(RHO0, C0)
    ghosts = make_ghosts(y, m, walls, kernel.cutoff, eos, np.array(G))
    nb, ok = build_neighbourhood(y, m, ghosts, eos, kernel.cutoff)
    assert ok
    flux = with_density_gradient(flux, nb, kernel, ghosts, G)
    dydt = np.empty_like(y)
    evaluate_rhs(nb, kernel, G, None, flux, None, None, dydt)
    return dydt[:, 4], ghosts


def pairs(y, kernel, ghosts):
    """Positions, densities, volumes of fluid and ghosts; x_ij, r2 and grad_w_ij of the
    fluid rows i against all."""
    n = len(y)
    x = np.concatenate([y[:, :2], ghosts.x])
    rho = np.concatenate([y[:, 4], ghosts.rho])
    x_ij = x[:n, None, :] - x[None, :, :]
    r2 = (x_ij**2).sum(-1)
    inside = r2 < kernel.cutoff2
    inside[np.arange(n), np.arange(n)] = False
    eps2 = kernel.eps**2
    grad = (-2.0 / eps2 * np.exp(-r2 / eps2) * kernel.inv_norm)[..., None] * x_ij
    grad[~inside] = 0.0
    return rho, x_ij, np.where(inside, r2, 1.0), grad


def reference_delta_sph(y, m, kernel, ghosts, flux):
    """D_i = delta h c0 sum_j psi_ij . grad_w_ij V_j, psi_ij = 2 (rho_j - rho_i) x_ji / r^2 -
    (G_i + G_j), G_i = L_i sum_j (rho_j - rho_i) grad_w_ij V_j with L_i blended between
    B_i^-1 and I by the smallest eigenvalue of B_i, and G_g = R G_s + rho_s / c_s^2 (g - R g)
    for a ghost."""
    n = len(y)
    eos = tait_eos(RHO0, C0)
    rho, x_ij, r2, grad = pairs(y, kernel, ghosts)
    vol = np.concatenate([m, ghosts.m]) / rho
    drho = rho[None, :] - rho[:n, None]
    b = np.einsum("ija,ijb,j->iab", -x_ij, grad, vol)
    lam = np.linalg.eigvalsh(b)[:, 0]
    s = np.clip((lam - flux.lambda_surface) / (flux.lambda_bulk - flux.lambda_surface), 0, 1)
    eye = np.eye(2)
    safe = np.where(s[:, None, None] > 0, b, eye)
    lf = s[:, None, None] * np.linalg.inv(safe) + (1 - s)[:, None, None] * eye
    gf = np.einsum("iab,ib->ia", lf, np.einsum("ij,ija,j->ia", drho, grad, vol))
    rot = ghosts.reflection.reshape(-1, 2, 2)
    src = ghosts.source
    c_s = eos.c0 * (y[src, 4] / RHO0) ** 3
    g = np.array(G)
    hydro = (y[src, 4] / c_s**2)[:, None] * (g[None, :] - rot @ g)
    gg = np.einsum("gab,gb->ga", rot, gf[src]) + hydro
    gall = np.concatenate([gf, gg])
    psi = 2.0 * drho[..., None] * -x_ij / r2[..., None] - (gf[:, None, :] + gall[None, :, :])
    return flux.delta_h_c0 * ((psi * grad).sum(-1) * vol[None, :]).sum(1), s


def reference_fourtakas(y, m, kernel, ghosts, flux):
    """D_i = delta h c0 sum_j 2 (rho_j - rho_i - kappa_ij g . x_ji) x_ji . grad_w_ij / r^2
    V_j, kappa_ij = (rho_i + rho_j) / (c_i^2 + c_j^2)."""
    n = len(y)
    rho, x_ij, r2, grad = pairs(y, kernel, ghosts)
    vol = np.concatenate([m, ghosts.m]) / rho
    c = C0 * (rho / RHO0) ** 3
    kappa = (rho[:n, None] + rho[None, :]) / (c[:n, None] ** 2 + c[None, :] ** 2)
    dynamic = rho[None, :] - rho[:n, None] - kappa * (-x_ij @ np.array(G))
    x_ji_grad = (-x_ij * grad).sum(-1)
    return flux.delta_h_c0 * (2.0 * dynamic * x_ji_grad / r2 * vol[None, :]).sum(1)


def cloud_in_corner():
    y, m, dx = random_cloud()
    y[:, :2] += 0.5 * dx  # the first rows within the cut-off of both walls
    y[:, 0] += 0.4 * y[:, 1]  # clear of the leaning wall
    return y, m, gaussian_kernel(1.33 * dx)


def test_delta_sph_diffusion_matches_numpy_reference_beside_a_corner():
    y, m, kernel = cloud_in_corner()
    flux = record("deltaSPH", kernel)
    assert isinstance(flux, DeltaSPHDiffusion) and flux.delta_h_c0 == DELTA * kernel.eps * C0
    got, ghosts = diffusion_rate(y, m, kernel, corner_walls(), flux)
    expected, s = reference_delta_sph(y, m, kernel, ghosts, flux)
    # the cloud's bulk, its edges and corners: the renormalisation whole and blended
    assert (s == 1).sum() > 100 and (s < 1).sum() > 0
    assert np.abs(ghosts.reflection[:, 1]).max() > 0.1  # the leaning wall's and the corner's
    # 1e-9 of the largest rate: round-off of sums of ~60 terms in another order
    scale = np.abs(expected).max()
    assert scale > 0
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9 * scale)


def test_fourtakas_diffusion_matches_numpy_reference_beside_a_corner():
    y, m, kernel = cloud_in_corner()
    flux = record("fourtakas", kernel)
    assert isinstance(flux, FourtakasDiffusion)
    got, ghosts = diffusion_rate(y, m, kernel, corner_walls(), flux)
    expected = reference_fourtakas(y, m, kernel, ghosts, flux)
    scale = np.abs(expected).max()
    assert scale > 0
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9 * scale)


def test_delta_sph_does_not_diffuse_a_linear_density_field():
    """With the renormalised gradient, psi_ij . grad_w_ij vanishes for rho linear in x
    wherever L = B^-1 for i and its neighbours (here everywhere but near the cloud's corners,
    edges included): the diffusion acts on the second derivatives only. Without the gradient
    term (fourtakas, no gravity) the same field is diffused at the cloud's edges."""
    y, m, kernel = cloud_in_corner()
    y[:, 4] = RHO0 * (1.0 + 0.002 * (3.0 * y[:, 0] - 5.0 * y[:, 1]) / 0.14)
    flux = record("deltaSPH", kernel)
    got, ghosts = diffusion_rate(y, m, kernel, no_walls(), flux)
    _, s = reference_delta_sph(y, m, kernel, ghosts, flux)
    r2 = ((y[:, None, :2] - y[None, :, :2]) ** 2).sum(-1)
    whole = ~((r2 < kernel.cutoff2) & (s[None, :] < 1)).any(1)
    plain = FourtakasDiffusion(flux.delta_h_c0, 0.0, 0.0)
    edges, _ = diffusion_rate(y, m, kernel, no_walls(), plain)
    scale = np.abs(edges[whole]).max()
    assert whole.sum() > 100 and scale > 0
    assert np.abs(got[whole]).max() < 1e-9 * scale


@pytest.mark.parametrize("name", ["deltaSPH", "fourtakas"])
def test_diffusion_conserves_mass(name):
    """psi_ij . grad_w_ij is antisymmetric in i and j: without walls sum_i V_i drho_i/dt = 0
    (the volume the diffusion moves between particles adds to nothing)."""
    y, m, kernel = cloud_in_corner()
    rate, _ = diffusion_rate(y, m, kernel, no_walls(), record(name, kernel))
    vol = m / y[:, 4]
    assert np.abs(rate).max() > 0
    assert abs((vol * rate).sum()) < 1e-12 * (vol * np.abs(rate)).sum()
