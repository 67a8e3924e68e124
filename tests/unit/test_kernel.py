"""The Gaussian kernel of eq. (2): unit integral and a gradient that matches its values."""

import math

import numpy as np
import pytest

from josephine.kernels.gaussian import dw_dr_over_r, gaussian_kernel, kernel_value


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_kernel_integrates_to_one(dim):
    eps = 0.7
    k = gaussian_kernel(eps, dim)
    r = np.linspace(0.0, k.cutoff, 200001)
    w = (np.exp(-(r**2) / eps**2) - k.tail) * k.inv_norm
    surface = {1: 2.0, 2: 2.0 * math.pi * r, 3: 4.0 * math.pi * r**2}[dim]
    integral = np.trapezoid(w * surface, r)
    # trapezoid rule on 2e5 intervals: error far below 1e-8
    assert integral == pytest.approx(1.0, abs=1e-8)


def test_kernel_integrates_to_one_on_a_lattice():
    """The discrete sum of eq. (3) with V_j = dx^2 at eps = 1.33 dx is one to 1e-5: the
    Gaussian part's lattice error is exp(-(pi eps/dx)^2) ~ 3e-8, the cut-off (where the
    kernel's slope jumps) adds the rest (6e-6 measured)."""
    dx = 0.01
    k = gaussian_kernel(1.33 * dx, 2)
    i = np.arange(-6, 7)
    x, y = np.meshgrid(i * dx, i * dx)
    r2 = (x**2 + y**2).ravel()
    r2 = r2[r2 < k.cutoff2]
    total = sum(kernel_value(k, q) for q in r2) * dx * dx
    assert total == pytest.approx(1.0, abs=1e-5)


def test_gradient_matches_finite_differences():
    k = gaussian_kernel(0.5, 2)
    rng = np.random.default_rng(0)
    h = 1e-6
    for _ in range(50):
        p = rng.uniform(-1.4, 1.4, 2)
        r2 = p @ p
        if r2 >= (k.cutoff - 2 * h) ** 2:
            continue
        grad = dw_dr_over_r(k, r2) * p
        fd = np.array(
            [
                (kernel_value(k, (p + e) @ (p + e)) - kernel_value(k, (p - e) @ (p - e))) / (2 * h)
                for e in (np.array([h, 0.0]), np.array([0.0, h]))
            ]
        )
        # central differences with h = 1e-6: truncation ~h^2, round-off ~1e-16/h
        np.testing.assert_allclose(grad, fd, rtol=1e-6, atol=1e-8)


def test_kernel_vanishes_at_cutoff():
    k = gaussian_kernel(0.3, 2)
    assert kernel_value(k, k.cutoff2) == pytest.approx(0.0, abs=1e-15)
