"""The absorbing zone at the channel's far end (the paper, section 4.1): over a length L_t
the particle accelerations are cancelled, so the wave dies there instead of reflecting.

With the weight s(x) rising smoothly from 0 at the zone's start x0 to `strength` at x0 + L_t,
s = strength * sin^2(pi/2 (x - x0) / L_t), the acceleration becomes

    du/dt <- (1 - s) du/dt - s u / tau

The first term is the paper's cancellation; the second relaxes the velocity that a particle
carries into the zone to rest over tau (one wave period / 2 pi by default): cancelling the
acceleration alone would leave each particle coasting with its entry velocity. The smooth
ramp keeps the change of medium gradual, which keeps the zone's own reflection small.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit, prange

from josephine.particles.state import U, V, X


class AbsorbingZone(NamedTuple):
    x_start: float  # x0 (m)
    length: float  # L_t (m)
    strength: float  # s at the zone's end, 0..1
    relaxation_time: float  # tau (s)


@njit(parallel=True, cache=True)
def absorb(zone, y, dydt):
    """Apply the zone to the accelerations in dydt (N, 5) of the state y, in place."""
    for i in prange(y.shape[0]):
        xi = (y[i, X] - zone.x_start) / zone.length
        if xi <= 0.0:
            continue
        s = zone.strength * math.sin(0.5 * math.pi * min(xi, 1.0)) ** 2
        dydt[i, U] = (1.0 - s) * dydt[i, U] - s * y[i, U] / zone.relaxation_time
        dydt[i, V] = (1.0 - s) * dydt[i, V] - s * y[i, V] / zone.relaxation_time
