"""Layout of the particle state that the time integrator advances.

The state of N fluid particles is one float64 array `y` of shape (N, 5), a row per particle:
position (x, y), velocity (u, v) and density rho. Its time derivative has the same layout:
(u, v, du/dt, dv/dt, drho/dt). Masses, kinds and ids do not change and live beside it. One flat
row per particle keeps a particle's data in one cache line and lets the state be packed and
exchanged whole.
"""

from dataclasses import dataclass

import numpy as np

DIM = 2
X, Y, U, V, RHO = 0, 1, 2, 3, 4
N_STATE = 5
POSITION = slice(X, Y + 1)
VELOCITY = slice(U, V + 1)


@dataclass
class Particles:
    """The fluid particles: state `y` (N, 5), masses `m` (kg per metre of depth in 2D), kind
    (0: fluid) and a persistent id, all in the same (cell-sorted) order."""

    y: np.ndarray
    m: np.ndarray
    kind: np.ndarray
    id: np.ndarray

    def __len__(self) -> int:
        return len(self.y)

    def reorder(self, order: np.ndarray) -> None:
        """Permute all arrays by `order` (e.g. to sort by cell)."""
        self.y = self.y[order]
        self.m = self.m[order]
        self.kind = self.kind[order]
        self.id = self.id[order]
