"""Explicit Runge-Kutta time integration of dy/dt = f(y, t).

Eq. (4) is integrated in time with an explicit scheme (the paper does not say which;
Colagrossi & Landrini 2003 used the classical fourth-order Runge-Kutta). Each scheme is a
Butcher tableau; stage arrays are allocated once and reused, so a step allocates nothing.

| name     | stages | order | notes                                                  |
|----------|--------|-------|--------------------------------------------------------|
| midpoint | 2      | 2     | predictor-corrector                                    |
| heun     | 2      | 2     | strong-stability-preserving (SSP) RK2                  |
| ssprk3   | 3      | 3     | Shu & Osher; its stability region holds part of the    |
|          |        |       | imaginary axis (|lambda dt| < sqrt 3), as acoustics need |
| rk4      | 4      | 4     | classical; imaginary axis up to 2 sqrt 2               |
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit, prange


@dataclass(frozen=True)
class Tableau:
    a: tuple[tuple[float, ...], ...]  # a[s] : coefficients of the stages before s
    b: tuple[float, ...]
    c: tuple[float, ...]
    order: int


TABLEAUX = {
    "midpoint": Tableau(a=((), (0.5,)), b=(0.0, 1.0), c=(0.0, 0.5), order=2),
    "heun": Tableau(a=((), (1.0,)), b=(0.5, 0.5), c=(0.0, 1.0), order=2),
    "ssprk3": Tableau(
        a=((), (1.0,), (0.25, 0.25)), b=(1 / 6, 1 / 6, 2 / 3), c=(0.0, 1.0, 0.5), order=3
    ),
    "rk4": Tableau(
        a=((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)),
        b=(1 / 6, 1 / 3, 1 / 3, 1 / 6),
        c=(0.0, 0.5, 0.5, 1.0),
        order=4,
    ),
}


@njit(parallel=True, cache=True)
def _combine(out, y0, stages, weights, n_weights):
    """out = y0 + sum_s weights[s] * stages[s] for s < n_weights, row-parallel."""
    n, m = y0.shape
    for i in prange(n):
        for q in range(m):
            acc = y0[i, q]
            for s in range(n_weights):
                acc += weights[s] * stages[s, i, q]
            out[i, q] = acc


class RungeKutta:
    """An explicit Runge-Kutta scheme for a state of fixed shape.

    `f(y, t, dydt)` fills dydt in place. The first stage is evaluated by the caller (so that
    the time step can be chosen from it) and passed to `step` as `stages[0]`.
    """

    def __init__(self, name: str, shape: tuple[int, ...]):
        self.name = name
        self.tableau = TABLEAUX[name]
        n_stages = len(self.tableau.b)
        self.stages = np.empty((n_stages, *shape))
        self.y_stage = np.empty(shape)  # the state of the last stage evaluated
        self._weights = np.zeros(n_stages)

    @property
    def first_stage(self) -> np.ndarray:
        return self.stages[0]

    def step(
        self,
        y: np.ndarray,
        t: float,
        dt: float,
        f: Callable[[np.ndarray, float, np.ndarray], object],
    ) -> None:
        """Advance y (in place) from t to t + dt; stages[0] must hold f(y, t)."""
        tab = self.tableau
        w = self._weights
        for s in range(1, len(tab.b)):
            w[:s] = np.asarray(tab.a[s]) * dt
            _combine(self.y_stage, y, self.stages, w, s)
            f(self.y_stage, t + tab.c[s] * dt, self.stages[s])
        w[:] = np.asarray(tab.b) * dt
        _combine(y, y, self.stages, w, len(tab.b))
