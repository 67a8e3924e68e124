"""SPH interpolation of particle fields at arbitrary points, eq. (3) of the paper with Shepard
normalisation:

    <f(x)> = sum_j f_j eta(x - x_j) V_j / sum_j eta(x - x_j) V_j

over fluid and ghost particles. Near a slip wall the ghosts complete the kernel support, so a
probe on the wall itself reads the mirrored field (for the pressure: the wall pressure).
Where the kernel sum sum_j eta V_j is below DRY_THRESHOLD the point is not in the water and
the value is 0 (gauge pressure of the air, still air).

`surface_heights` finds the free surface above given x from the same kernel sums: the wave
gauges' method, which the absorbing paddle uses too. Both sample a state through a `Sampler`
(a decomposed run's samples each point on the rank that owns it:
`josephine.parallel.stepper.DecomposedSampler`).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from josephine.kernels.gaussian import kernel_value
from josephine.neighbours.celllist import WVOL, WX, WY, Neighbourhood, cell_of, row_range

DRY_THRESHOLD = 0.5


@njit(parallel=True, cache=True)
def interpolate(nb, kernel, points, columns, out):
    """out[p, q] = <work[:, columns[q]]>(points[p]) for points (P, 2); returns the kernel sums."""
    work = nb.work
    n_points = points.shape[0]
    n_cols = columns.shape[0]
    sums = np.zeros(n_points)
    for p in prange(n_points):
        px, py = points[p, 0], points[p, 1]
        cx, cy = cell_of(nb, px, py)
        acc = np.zeros(n_cols)
        total = 0.0
        for row in range(max(cy - 1, 0), min(cy + 1, nb.ncy - 1) + 1):
            start, end = row_range(nb, cx, row)
            for j in range(start, end):
                dx = px - work[j, WX]
                dy = py - work[j, WY]
                r2 = dx * dx + dy * dy
                if r2 >= kernel.cutoff2:
                    continue
                w = kernel_value(kernel, r2) * work[j, WVOL]
                total += w
                for q in range(n_cols):
                    acc[q] += w * work[j, columns[q]]
        sums[p] = total
        for q in range(n_cols):
            out[p, q] = acc[q] / total if total >= DRY_THRESHOLD else 0.0
    return sums


class Sampler:
    """Kernel sums and interpolated fields at points of a state, from its neighbourhood `nb`
    (fluid and ghosts) and the `kernel`: what the function objects and the absorbing paddle
    read of the state."""

    def __init__(self, nb: Neighbourhood, kernel):
        self.nb = nb
        self.kernel = kernel

    def interpolate(self, points: np.ndarray, columns: np.ndarray) -> tuple[np.ndarray, ...]:
        """(the fields of the work array's `columns` at `points` (P, 2), (P, C); the kernel
        sums there, (P,)), by `interpolate`."""
        out = np.empty((len(points), len(columns)))
        sums = interpolate(self.nb, self.kernel, points, columns, out)
        return out, sums

    def highest(self) -> float:
        """The highest y of the work rows (fluid and ghosts), -inf where there are none."""
        return float(self.nb.work[:, WY].max()) if len(self.nb.work) else -np.inf


def surface_heights(sampler: Sampler, xs: np.ndarray, step: float) -> np.ndarray:
    """The height y of the free surface above each x of `xs` (m); nan where there is no water.

    Along the vertical through each x the kernel sum sum_j eta(x - x_j) V_j (fluid and ghosts)
    is sampled every `step` from y = 0 to the cut-off above the highest particle; it is 1
    inside the water and falls to 1/2 where the kernel's support is half in the water, which
    is taken as the surface: the highest crossing of DRY_THRESHOLD, linear between samples."""
    top = sampler.highest() + sampler.kernel.cutoff
    heights = np.arange(0.0, top, step)
    points = np.column_stack([np.repeat(xs, len(heights)), np.tile(heights, len(xs))])
    sums = sampler.interpolate(points, np.empty(0, np.int64))[1]
    sums = sums.reshape(len(xs), len(heights))
    surface = np.full(len(xs), np.nan)
    for g, column in enumerate(sums):
        wet = np.flatnonzero(column >= DRY_THRESHOLD)
        if len(wet) == 0:
            continue
        k = wet[-1]
        if k + 1 < len(heights):
            frac = (column[k] - DRY_THRESHOLD) / (column[k] - column[k + 1])
            surface[g] = heights[k] + frac * step
        else:
            surface[g] = heights[k]
    return surface
