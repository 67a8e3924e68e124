"""Optional terms of eq. (4), each an immutable record, absent = None.

The pair loop calls `viscous_pair` and `density_flux_pair` with whatever record the scene
has. The `overload`s below choose the implementation from the record's type when numba types
the loop, so an absent term (None) compiles to nothing: no branch, no arithmetic, and the
kernel compiled for a scene without it is a different, smaller function.
"""

from __future__ import annotations

from typing import NamedTuple

from numba import types
from numba.extending import overload


class MorrisViscosity(NamedTuple):
    """Viscous term of eq. (4) in Morris's form, with the dissipative sign:

        visc_i = sum_j m_j 2 mu / (rho_i rho_j) u_ij (x_ij . grad_w_ij) / (r_ij^2 + eta^2)

    (x_ij . grad_w_ij < 0, so the sum opposes relative motion; the paper prints a minus sign
    in front, which with its own definitions would accelerate it). eta^2 = 0.01 eps^2 keeps the
    denominator away from zero.

    mu: dynamic viscosity (Pa s); eta2: regularisation (m^2).
    """

    mu: float
    eta2: float


class RusanovFlux(NamedTuple):
    """Rusanov flux in the continuity equation of eq. (4) (Ferrari et al. 2009):

        drho_i/dt += rho_i sum_j psi n_ij c_ij / rho_i (rho_j - rho_i) . grad_w_ij V_j

    with n_ij = (x_j - x_i) / r_ij (the direction that damps density differences:
    n_ij . grad_w_ij > 0) and c_ij = max(c_i, c_j).

    With the hydrostatic correction the flux acts on the departure from hydrostatic
    equilibrium, rho_j - rho_i - kappa_ij g . (x_j - x_i) with kappa_ij = (rho_i + rho_j) /
    (c_i^2 + c_j^2), the hydrostatic density gradient rho g / c^2 at the pair's mean state
    (after Fourtakas et al. 2019, here with the local sound speed so that the Tait equation's
    curvature leaves no residual flux). Without it, the flux diffuses the hydrostatic density
    gradient itself: at a still free surface the truncated kernel then feeds density into the
    surface layer and the pressure drifts up (17 % in 3 s in a 0.3 m tank). (g_x, g_y) = (0, 0)
    is the paper's flux.

    `coefficient` psi multiplies the flux (psi = 1: eq. (4)). The Rusanov flux is the
    delta-SPH diffusion of Molteni & Colagrossi (2009), 2 delta h c (rho_j - rho_i) x_ji .
    grad_w_ij / r_ij^2, with delta h = r_ij / 2: about delta = 0.5 where delta-SPH takes 0.1.
    Under gravity waves that damps the wave: in tutorials/waveChannel (H/dx 20, 1.75 Hz, the
    five periods before t = 9 s) the height falls by 13 % a wavelength with psi = 1, 7.5 %
    with 0.5 and 0.9 % with 0.1; without the flux (densityFlux none) the pressure noise grows
    and the waves decay again (13 % at t = 15 s).
    """

    g_x: float
    g_y: float
    coefficient: float = 1.0


def viscous_pair(viscosity, m_j, rho_i, rho_j, r2, x_dot_grad, u_ij, v_ij):
    """Viscous acceleration on i from j: returns (ax, ay). Implemented by the overload."""
    raise NotImplementedError


def density_flux_pair(flux, c_i, c_j, rho_i, rho_j, dx_ij, dy_ij, r2, x_dot_grad, vol_j):
    """Rusanov contribution to drho_i/dt / rho_i from j. Implemented by the overload."""
    raise NotImplementedError


@overload(viscous_pair, inline="always")
def _viscous_pair(viscosity, m_j, rho_i, rho_j, r2, x_dot_grad, u_ij, v_ij):
    if isinstance(viscosity, types.NoneType):

        def absent(viscosity, m_j, rho_i, rho_j, r2, x_dot_grad, u_ij, v_ij):
            return 0.0, 0.0

        return absent

    def morris(viscosity, m_j, rho_i, rho_j, r2, x_dot_grad, u_ij, v_ij):
        s = m_j * 2.0 * viscosity.mu / (rho_i * rho_j) * x_dot_grad / (r2 + viscosity.eta2)
        return s * u_ij, s * v_ij

    return morris


@overload(density_flux_pair, inline="always")
def _density_flux_pair(flux, c_i, c_j, rho_i, rho_j, dx_ij, dy_ij, r2, x_dot_grad, vol_j):
    if isinstance(flux, types.NoneType):

        def absent(flux, c_i, c_j, rho_i, rho_j, dx_ij, dy_ij, r2, x_dot_grad, vol_j):
            return 0.0

        return absent

    def rusanov(flux, c_i, c_j, rho_i, rho_j, dx_ij, dy_ij, r2, x_dot_grad, vol_j):
        # n_ij . grad_w_ij = -(x_ij . grad_w_ij) / r_ij; x_j - x_i = -x_ij.
        kappa = (rho_i + rho_j) / (c_i * c_i + c_j * c_j)
        drho = rho_j - rho_i + kappa * (flux.g_x * dx_ij + flux.g_y * dy_ij)
        return -flux.coefficient * max(c_i, c_j) / rho_i * drho * x_dot_grad / (r2**0.5) * vol_j

    return rusanov
