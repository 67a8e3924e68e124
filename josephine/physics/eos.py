"""Tait equation of state, the last line of eq. (4) of the paper.

    P = rho0 c0^2 / 7 ((rho / rho0)^7 - 1),    c = c0 (rho / rho0)^3

c0 is chosen at least ten times the largest expected velocity, so that density varies by
less than about 1 % (the paper, section 2.2).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, prange

GAMMA = 7.0


class TaitEOS(NamedTuple):
    rho0: float  # reference density (kg/m^3)
    c0: float  # numerical speed of sound (m/s)
    b: float  # rho0 c0^2 / 7 (Pa)
    inv_rho0: float


def tait_eos(rho0: float, c0: float) -> TaitEOS:
    return TaitEOS(rho0=rho0, c0=c0, b=rho0 * c0 * c0 / GAMMA, inv_rho0=1.0 / rho0)


@njit(inline="always", cache=True)
def pressure(eos, rho):
    q = rho * eos.inv_rho0
    q3 = q * q * q
    return eos.b * (q3 * q3 * q - 1.0)


@njit(inline="always", cache=True)
def sound_speed(eos, rho):
    q = rho * eos.inv_rho0
    return eos.c0 * q * q * q


@njit(inline="always", cache=True)
def density(eos, p):
    """Inverse of `pressure`: the density at pressure p."""
    return eos.rho0 * (1.0 + p / eos.b) ** (1.0 / GAMMA)


@njit(parallel=True, cache=True)
def pressure_of(eos, y):
    """Pressures of a state array y (N, 5) whose last column is the density."""
    n = y.shape[0]
    p = np.empty(n)
    for i in prange(n):
        p[i] = pressure(eos, y[i, 4])
    return p
