"""Cell lists: the fluid and ghost particles binned in square cells of side 3 eps, sorted by
cell into one contiguous work array.

Each particle's neighbours within the cut-off lie in the 3 x 3 block of cells around its own;
since particles are sorted by cell (row-major), the three cells of a row are one contiguous
range of the work array. The work array holds, per particle, everything a pair interaction
reads (x, y, u, v, rho, P, c, V = m / rho) in one 64-byte row.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, prange

from josephine.particles.state import RHO, U, V, X, Y
from josephine.physics.eos import pressure, sound_speed

# Columns of the work array.
WX, WY, WU, WV, WRHO, WP, WC, WVOL = range(8)
N_WORK = 8

# A grid larger than this many cells per particle means particles have flown far from the rest.
MAX_CELLS_PER_PARTICLE = 64


class Neighbourhood(NamedTuple):
    """Fluid and ghost particles sorted by cell.

    work: (n, 8) rows sorted by cell; order[k]: the particle of row k, fluid particles first
    (index < n_fluid) then ghosts (index n_fluid + g); cell_start: (n_cells + 1,) first row of
    each cell; ncx, ncy: grid size; x0, y0: grid origin; inv_cell: 1 / cell side.
    """

    work: np.ndarray
    order: np.ndarray
    cell_start: np.ndarray
    ncx: int
    ncy: int
    x0: float
    y0: float
    inv_cell: float
    n_fluid: int


@njit(cache=True)
def particle_bounds(y, ghosts):
    """(xmin, xmax, ymin, ymax) of the fluid and the ghosts; NaN if any is not finite."""
    xmin = ymin = np.inf
    xmax = ymax = -np.inf
    total = 0.0  # NaN if any coordinate is (min and max would pass NaN over)
    for i in range(y.shape[0]):
        total += y[i, X] + y[i, Y]
        xmin = min(xmin, y[i, X])
        xmax = max(xmax, y[i, X])
        ymin = min(ymin, y[i, Y])
        ymax = max(ymax, y[i, Y])
    for g in range(ghosts.x.shape[0]):
        total += ghosts.x[g, 0] + ghosts.x[g, 1]
        xmin = min(xmin, ghosts.x[g, 0])
        xmax = max(xmax, ghosts.x[g, 0])
        ymin = min(ymin, ghosts.x[g, 1])
        ymax = max(ymax, ghosts.x[g, 1])
    if not np.isfinite(total):
        return np.nan, np.nan, np.nan, np.nan
    return xmin, xmax, ymin, ymax


@njit(cache=True)
def grid_fits(bounds, cutoff, n):
    """Whether cells of side `cutoff` over `bounds` (xmin, xmax, ymin, ymax) make a grid a
    cell list of `n` particles can hold: finite, at most MAX_CELLS_PER_PARTICLE cells each
    (particles far from the rest or not finite otherwise)."""
    xmin, xmax, ymin, ymax = bounds
    inv_cell = 1.0 / cutoff
    span_x = (xmax - xmin) * inv_cell
    span_y = (ymax - ymin) * inv_cell
    ok = np.isfinite(span_x) and np.isfinite(span_y)
    return ok and (span_x + 1.0) * (span_y + 1.0) <= MAX_CELLS_PER_PARTICLE * n + 1024


@njit(cache=True)
def build_neighbourhood(y, m, ghosts, eos, cutoff):
    """Bin the fluid state `y` (N, 5) with masses `m` and the `ghosts` in cells of side
    `cutoff` over their own bounds, sort them by cell and fill the work array (pressure and
    sound speed from `eos`).

    Returns (neighbourhood, ok); ok is False when the grid does not fit (`grid_fits`), and
    the neighbourhood is then empty.
    """
    n_fluid = y.shape[0]
    bounds = particle_bounds(y, ghosts)
    if not grid_fits(bounds, cutoff, n_fluid + ghosts.x.shape[0]):
        empty = Neighbourhood(
            np.empty((0, N_WORK)),
            np.empty(0, np.int64),
            np.zeros(1, np.int64),
            0,
            0,
            0.0,
            0.0,
            1.0 / cutoff,
            n_fluid,
        )
        return empty, False
    return neighbourhood_on_grid(y, m, ghosts, eos, cutoff, bounds), True


@njit(parallel=True, cache=True)
def neighbourhood_on_grid(y, m, ghosts, eos, cutoff, bounds):
    """The neighbourhood of `build_neighbourhood` on the grid of cells of side `cutoff` from
    the corner (xmin, ymin) of `bounds` (xmin, xmax, ymin, ymax), which must hold every
    particle and fit (`grid_fits`): a decomposed run's ranks share the grid of all their
    particles, so that each sums a particle's neighbours in the order of the whole run's."""
    n_fluid = y.shape[0]
    n = n_fluid + ghosts.x.shape[0]
    xmin, xmax, ymin, ymax = bounds
    inv_cell = 1.0 / cutoff
    ncx = int((xmax - xmin) * inv_cell) + 1
    ncy = int((ymax - ymin) * inv_cell) + 1
    cell = np.empty(n, np.int64)
    for i in prange(n):
        if i < n_fluid:
            px, py = y[i, X], y[i, Y]
        else:
            px, py = ghosts.x[i - n_fluid, 0], ghosts.x[i - n_fluid, 1]
        cx = min(int((px - xmin) * inv_cell), ncx - 1)
        cy = min(int((py - ymin) * inv_cell), ncy - 1)
        cell[i] = cy * ncx + cx
    cell_start = np.zeros(ncx * ncy + 1, np.int64)
    for i in range(n):
        cell_start[cell[i] + 1] += 1
    for c in range(ncx * ncy):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    work = np.empty((n, N_WORK))
    for k in prange(n):
        i = order[k]
        if i < n_fluid:
            work[k, WX], work[k, WY] = y[i, X], y[i, Y]
            work[k, WU], work[k, WV] = y[i, U], y[i, V]
            rho, mass = y[i, RHO], m[i]
        else:
            g = i - n_fluid
            work[k, WX], work[k, WY] = ghosts.x[g, 0], ghosts.x[g, 1]
            work[k, WU], work[k, WV] = ghosts.u[g, 0], ghosts.u[g, 1]
            rho, mass = ghosts.rho[g], ghosts.m[g]
        work[k, WRHO] = rho
        work[k, WP] = pressure(eos, rho)
        work[k, WC] = sound_speed(eos, rho)
        work[k, WVOL] = mass / rho
    return Neighbourhood(work, order, cell_start, ncx, ncy, xmin, ymin, inv_cell, n_fluid)


@njit(inline="always", cache=True)
def cell_of(nb, px, py):
    """The (cx, cy) cell of a point, clamped to the grid."""
    cx = int((px - nb.x0) * nb.inv_cell)
    cy = int((py - nb.y0) * nb.inv_cell)
    return min(max(cx, 0), nb.ncx - 1), min(max(cy, 0), nb.ncy - 1)


@njit(inline="always", cache=True)
def row_range(nb, cx, row):
    """The contiguous range of work rows in cells (cx-1..cx+1, row)."""
    gx0 = max(cx - 1, 0)
    gx1 = min(cx + 1, nb.ncx - 1)
    return nb.cell_start[row * nb.ncx + gx0], nb.cell_start[row * nb.ncx + gx1 + 1]


@njit(cache=True)
def max_candidates(nb):
    """The most rows any particle's 3 x 3 block of cells holds: the size of the buffer that
    `neighbours_of` fills."""
    most = 1
    for cy in range(nb.ncy):
        for cx in range(nb.ncx):
            total = 0
            for row in range(max(cy - 1, 0), min(cy + 1, nb.ncy - 1) + 1):
                start, end = row_range(nb, cx, row)
                total += end - start
            most = max(most, total)
    return most


@njit(inline="always", cache=True)
def neighbours_of(nb, k, cut2, near):
    """Fill near[:m] with the rows j != k within sqrt(cut2) of row k and return m. Branch
    free, so that the distance test vectorises and the pair loop over near[:m] that follows
    does the arithmetic of real neighbours only (2.9 candidates per neighbour otherwise)."""
    work = nb.work
    xk, yk = work[k, WX], work[k, WY]
    m = 0
    cx, cy = cell_of(nb, xk, yk)
    for row in range(max(cy - 1, 0), min(cy + 1, nb.ncy - 1) + 1):
        start, end = row_range(nb, cx, row)
        for j in range(start, end):
            dx = xk - work[j, WX]
            dy = yk - work[j, WY]
            near[m] = j
            m += (dx * dx + dy * dy < cut2) & (j != k)
    return m
