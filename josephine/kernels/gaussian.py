"""The Gaussian kernel cut at delta = 3 eps, eq. (2) of the paper, and its gradient, eq. (3).

    eta(s) = (exp(-(s/eps)^2) - exp(-(delta/eps)^2)) / norm,    s < delta = 3 eps

with `norm` the integral of the numerator over the ball of radius delta, so that eta
integrates to one in `dim` dimensions (the paper's denominator for dim = 2). The gradient with
respect to x_i of eta(|x_i - x_j|) is `grad_w_ij = dw_dr_over_r(r_ij^2) * x_ij`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit

CUTOFF_OVER_EPS = 3.0


class GaussianKernel(NamedTuple):
    """Constants of the kernel for a smoothing length `eps` (m), precomputed once."""

    eps: float
    cutoff: float  # delta = 3 eps
    cutoff2: float
    inv_eps2: float
    inv_norm: float  # 1 / norm of eq. (2)
    tail: float  # exp(-(delta/eps)^2) = exp(-9)


def kernel_norm(eps: float, dim: int) -> float:
    """Integral of exp(-(s/eps)^2) - exp(-9) over the ball s < 3 eps in `dim` dimensions."""
    tail = math.exp(-(CUTOFF_OVER_EPS**2))
    root_pi = math.sqrt(math.pi)
    if dim == 1:
        return eps * (root_pi * math.erf(3.0) - 6.0 * tail)
    if dim == 2:
        return math.pi * eps**2 * (1.0 - 10.0 * tail)
    if dim == 3:
        return eps**3 * (math.pi * root_pi * math.erf(3.0) - 42.0 * math.pi * tail)
    raise ValueError(f"dimension must be 1, 2 or 3, not {dim}")


def gaussian_kernel(eps: float, dim: int = 2) -> GaussianKernel:
    """The kernel record for smoothing length `eps` in `dim` dimensions."""
    cutoff = CUTOFF_OVER_EPS * eps
    return GaussianKernel(
        eps=eps,
        cutoff=cutoff,
        cutoff2=cutoff * cutoff,
        inv_eps2=1.0 / (eps * eps),
        inv_norm=1.0 / kernel_norm(eps, dim),
        tail=math.exp(-(CUTOFF_OVER_EPS**2)),
    )


@njit(inline="always", cache=True)
def kernel_value(kernel, r2):
    """eta(r) of eq. (2) for r^2 < delta^2 (the caller tests the cut-off)."""
    return (math.exp(-r2 * kernel.inv_eps2) - kernel.tail) * kernel.inv_norm


@njit(inline="always", cache=True)
def exp_minus(s):
    """exp(-s) for 0 <= s <= 9 (inside the cut-off) without a library call, so that the pair
    loop vectorises: (exp(-s/16))^16 with exp(-s/16) by its Taylor polynomial of degree 13
    (remainder below 4e-15 on [0, 9/16]; relative error of the result below 1e-13)."""
    t = -s * 0.0625
    p = 1.0 + t * (
        1.0
        + t
        * (
            1.0 / 2.0
            + t
            * (
                1.0 / 6.0
                + t
                * (
                    1.0 / 24.0
                    + t
                    * (
                        1.0 / 120.0
                        + t
                        * (
                            1.0 / 720.0
                            + t
                            * (
                                1.0 / 5040.0
                                + t
                                * (
                                    1.0 / 40320.0
                                    + t
                                    * (
                                        1.0 / 362880.0
                                        + t
                                        * (
                                            1.0 / 3628800.0
                                            + t
                                            * (
                                                1.0 / 39916800.0
                                                + t * (1.0 / 479001600.0 + t * (1.0 / 6227020800.0))
                                            )
                                        )
                                    )
                                )
                            )
                        )
                    )
                )
            )
        )
    )
    p = p * p
    p = p * p
    p = p * p
    return p * p


@njit(inline="always", cache=True)
def dw_dr_over_r(kernel, r2):
    """eta'(r) / r, negative: grad_w_ij = dw_dr_over_r(r_ij^2) * x_ij (eq. 3), for
    r2 < cutoff2."""
    return -2.0 * kernel.inv_eps2 * exp_minus(r2 * kernel.inv_eps2) * kernel.inv_norm
