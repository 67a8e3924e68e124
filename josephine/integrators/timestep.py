"""The time step: the smallest of the acoustic, viscous and force limits.

    dt_a = maxCo * eps / (c_max + |u|_max)            (acoustic CFL)
    dt_v = viscousNumber * eps^2 / nu                  (explicit viscous diffusion)
    dt_f = forceNumber * sqrt(eps / |du/dt|_max)       (body and pressure forces)

with c_max = c0 (rho_max / rho0)^3 from the Tait equation of state (eq. 4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit, prange

from josephine.particles.state import RHO, U, V


@njit(parallel=True, cache=True)
def state_extremes(y, dydt):
    """(max |u|, max rho, max |du/dt|) over the particles."""
    n = y.shape[0]
    u2 = 0.0
    rho = 0.0
    a2 = 0.0
    for i in prange(n):
        u2 = max(u2, y[i, U] ** 2 + y[i, V] ** 2)
        rho = max(rho, y[i, RHO])
        a2 = max(a2, dydt[i, U] ** 2 + dydt[i, V] ** 2)
    return math.sqrt(u2), rho, math.sqrt(a2)


@dataclass(frozen=True)
class TimeStepLimits:
    eps: float
    c0: float
    rho0: float
    nu: float
    max_co: float
    viscous_number: float
    force_number: float

    def limits(self, u_max: float, rho_max: float, a_max: float) -> dict[str, float]:
        """Each limit (s) for a state of these extremes (`state_extremes` of the state and
        its derivative, over all the particles of the run)."""
        c_max = self.c0 * (rho_max / self.rho0) ** 3
        out = {"acoustic": self.max_co * self.eps / (c_max + u_max)}
        if self.nu > 0.0:
            out["viscous"] = self.viscous_number * self.eps**2 / self.nu
        if a_max > 0.0:
            out["force"] = self.force_number * math.sqrt(self.eps / a_max)
        return out
