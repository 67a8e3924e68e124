"""Prefix sums and reductions on the device: where the CUDA backend's global quantities (the
time step's, the checks', the cell list's, the log's) are formed.

- `InclusiveScan`: in-place prefix sums of int64 arrays (ghost offsets, cell starts, the
  fluid rows of the cell order), Hillis & Steele 1986's scan in each block of SCAN_BLOCK and the
  blocks' totals scanned the same way, level by level (Blelloch 1990 for the hierarchy).
  Integer sums: the result does not depend on the launch.
- `Reductions`: the time-step extremes (`josephine.integrators.timestep.state_extremes`),
  the counts behind the checks (`josephine.simulation.checks.check_state`), the cell list's
  bounds, the number of pairs and the first particle through a wall. Each block reduces its
  threads' values in shared memory and writes one partial; the host finishes over the
  partials (at most REDUCE_BLOCKS rows). Maxima, minima and integer counts are exact, so
  they equal the CPU's whatever the order.
"""

from __future__ import annotations

import math

import numpy as np
from numba import cuda, float64, int64

from josephine.backends.cuda import THREADS, blocks
from josephine.particles.state import RHO, U, V, X, Y

# Elements (and threads) of a block's scan.
SCAN_BLOCK = THREADS
# The most blocks a reduction launches; each thread strides over the particles beyond.
REDUCE_BLOCKS = 1024


@cuda.jit(cache=True)
def _scan_blocks(a, n, totals):
    """Inclusive scan of each block's SCAN_BLOCK elements of a[:n] in place; each block's
    total in totals[block]."""
    tile = cuda.shared.array(SCAN_BLOCK, int64)
    t = cuda.threadIdx.x
    i = cuda.blockIdx.x * SCAN_BLOCK + t
    tile[t] = a[i] if i < n else 0
    cuda.syncthreads()
    offset = 1
    while offset < SCAN_BLOCK:
        earlier = tile[t - offset] if t >= offset else 0
        cuda.syncthreads()
        tile[t] += earlier
        cuda.syncthreads()
        offset *= 2
    if i < n:
        a[i] = tile[t]
    if t == SCAN_BLOCK - 1:
        totals[cuda.blockIdx.x] = tile[t]


@cuda.jit(cache=True)
def _add_earlier_blocks(a, n, scanned_totals):
    """a[i] += the total of the blocks before i's (scanned_totals: their inclusive scan)."""
    b = cuda.blockIdx.x
    i = b * SCAN_BLOCK + cuda.threadIdx.x
    if b > 0 and i < n:
        a[i] += scanned_totals[b - 1]


class InclusiveScan:
    """In-place inclusive prefix sums of int64 device arrays; the blocks' totals of every
    level are kept between calls (reallocated only for a longer array than before)."""

    def __init__(self):
        self.capacity = 0
        self.levels = []

    def __call__(self, a, n: int) -> None:
        """a[:n] = cumsum(a[:n]) on the device."""
        if n > self.capacity:
            self.capacity = n + n // 4
            self.levels = []
            size = self.capacity
            while size > SCAN_BLOCK:
                size = (size + SCAN_BLOCK - 1) // SCAN_BLOCK
                self.levels.append(cuda.device_array(size, np.int64))
            self.levels.append(cuda.device_array(1, np.int64))
        self._scan(a, n, 0)

    def _scan(self, a, n, level):
        n_blocks = (n + SCAN_BLOCK - 1) // SCAN_BLOCK
        totals = self.levels[level]
        _scan_blocks[max(n_blocks, 1), SCAN_BLOCK](a, n, totals)
        if n_blocks > 1:
            self._scan(totals, n_blocks, level + 1)
            _add_earlier_blocks[n_blocks, SCAN_BLOCK](a, n, totals)


@cuda.jit(device=True, inline="always")
def _tree_max(tile, t):
    """tile[0, c] = max of tile[:THREADS, c] for every column c (all threads call it)."""
    cuda.syncthreads()
    half = THREADS // 2
    while half > 0:
        if t < half:
            for c in range(tile.shape[1]):
                tile[t, c] = max(tile[t, c], tile[t + half, c])
        cuda.syncthreads()
        half //= 2


@cuda.jit(device=True, inline="always")
def _tree_sum(tile, t):
    """tile[0, c] = sum of tile[:THREADS, c] for every column c (integers: exact in any
    order)."""
    cuda.syncthreads()
    half = THREADS // 2
    while half > 0:
        if t < half:
            for c in range(tile.shape[1]):
                tile[t, c] += tile[t + half, c]
        cuda.syncthreads()
        half //= 2


@cuda.jit(cache=True)
def _extremes(y, dydt, n, partial):
    """Per block: max u^2 + v^2, max rho, max |du/dt|^2 over its particles."""
    tile = cuda.shared.array((THREADS, 3), float64)
    t = cuda.threadIdx.x
    u2 = 0.0
    rho = 0.0
    a2 = 0.0
    for i in range(cuda.grid(1), n, cuda.gridsize(1)):
        u2 = max(u2, y[i, U] ** 2 + y[i, V] ** 2)
        rho = max(rho, y[i, RHO])
        a2 = max(a2, dydt[i, U] ** 2 + dydt[i, V] ** 2)
    tile[t, 0], tile[t, 1], tile[t, 2] = u2, rho, a2
    _tree_max(tile, t)
    if t < 3:
        partial[cuda.blockIdx.x, t] = tile[0, t]


@cuda.jit(cache=True)
def _check_counts(y, n, rho_low, rho_high, partial):
    """Per block: how many rows of y are not finite, and how many finite ones have a density
    outside [rho_low, rho_high]."""
    tile = cuda.shared.array((THREADS, 2), int64)
    t = cuda.threadIdx.x
    bad = 0
    out = 0
    for i in range(cuda.grid(1), n, cuda.gridsize(1)):
        finite = True
        for q in range(y.shape[1]):
            finite = finite and math.isfinite(y[i, q])
        if not finite:
            bad += 1
        elif y[i, RHO] < rho_low or y[i, RHO] > rho_high:
            out += 1
    tile[t, 0], tile[t, 1] = bad, out
    _tree_sum(tile, t)
    if t < 2:
        partial[cuda.blockIdx.x, t] = tile[0, t]


@cuda.jit(cache=True)
def _bounds(y, n_fluid, ghost_x, n_ghosts, partial):
    """Per block: (-xmin, xmax, -ymin, ymax, 1 if a coordinate is not finite else 0) over
    the fluid rows of y and the ghost positions."""
    tile = cuda.shared.array((THREADS, 5), float64)
    t = cuda.threadIdx.x
    lo_x = hi_x = lo_y = hi_y = -math.inf
    bad = 0.0
    for k in range(cuda.grid(1), n_fluid + n_ghosts, cuda.gridsize(1)):
        if k < n_fluid:
            px, py = y[k, X], y[k, Y]
        else:
            px, py = ghost_x[k - n_fluid, 0], ghost_x[k - n_fluid, 1]
        if math.isfinite(px) and math.isfinite(py):
            lo_x = max(lo_x, -px)
            hi_x = max(hi_x, px)
            lo_y = max(lo_y, -py)
            hi_y = max(hi_y, py)
        else:
            bad = 1.0
    tile[t, 0], tile[t, 1], tile[t, 2], tile[t, 3], tile[t, 4] = lo_x, hi_x, lo_y, hi_y, bad
    _tree_max(tile, t)
    if t < 5:
        partial[cuda.blockIdx.x, t] = tile[0, t]


@cuda.jit(cache=True)
def _sum(values, n, partial):
    """Per block: the sum of values[:n] (int64)."""
    tile = cuda.shared.array((THREADS, 1), int64)
    t = cuda.threadIdx.x
    total = 0
    for i in range(cuda.grid(1), n, cuda.gridsize(1)):
        total += values[i]
    tile[t, 0] = total
    _tree_sum(tile, t)
    if t == 0:
        partial[cuda.blockIdx.x] = tile[0, 0]


@cuda.jit(cache=True)
def _first_nonnegative(values, n, partial):
    """Per block: -(the smallest i with values[i] >= 0), -n where there is none."""
    tile = cuda.shared.array((THREADS, 1), int64)
    t = cuda.threadIdx.x
    best = -n
    for i in range(cuda.grid(1), n, cuda.gridsize(1)):
        if values[i] >= 0:
            best = max(best, -i)
    tile[t, 0] = best
    _tree_max(tile, t)
    if t == 0:
        partial[cuda.blockIdx.x] = tile[0, 0]


class Reductions:
    """The reductions of a step, with their partials allocated once."""

    def __init__(self):
        self.float_partial = cuda.device_array((REDUCE_BLOCKS, 5))
        self.int_partial = cuda.device_array((REDUCE_BLOCKS, 2), np.int64)

    def extremes(self, y, dydt, n: int) -> tuple[float, float, float]:
        """(max |u|, max rho, max |du/dt|) of the state y and its derivative dydt."""
        nb = min(blocks(n), REDUCE_BLOCKS)
        _extremes[nb, THREADS](y, dydt, n, self.float_partial)
        u2, rho, a2 = self.float_partial[:nb, :3].copy_to_host().max(axis=0)
        return math.sqrt(u2), float(rho), math.sqrt(a2)

    def check_counts(self, y, n: int, rho_low: float, rho_high: float) -> tuple[int, int]:
        """(rows not finite, finite rows with rho outside [rho_low, rho_high])."""
        nb = min(blocks(n), REDUCE_BLOCKS)
        _check_counts[nb, THREADS](y, n, rho_low, rho_high, self.int_partial)
        bad, out = self.int_partial[:nb].copy_to_host().sum(axis=0)
        return int(bad), int(out)

    def bounds(self, y, n_fluid: int, ghost_x, n_ghosts: int):
        """(xmin, xmax, ymin, ymax) of the fluid and the ghosts, NaNs if any is not finite
        (as `josephine.neighbours.celllist.particle_bounds`)."""
        nb = min(blocks(n_fluid + n_ghosts), REDUCE_BLOCKS)
        _bounds[nb, THREADS](y, n_fluid, ghost_x, n_ghosts, self.float_partial)
        lo_x, hi_x, lo_y, hi_y, bad = self.float_partial[:nb].copy_to_host().max(axis=0)
        if bad:
            return math.nan, math.nan, math.nan, math.nan
        return -lo_x, hi_x, -lo_y, hi_y

    def first_nonnegative(self, values, n: int) -> int:
        """The smallest i < n with values[i] >= 0 (an int64 device array), -1 if none."""
        nb = min(blocks(n), REDUCE_BLOCKS)
        column = self.int_partial[:, 0]
        _first_nonnegative[nb, THREADS](values, n, column)
        first = -int(column[:nb].copy_to_host().max())
        return first if first < n else -1

    def total(self, values, n: int) -> int:
        """sum(values[:n]) of an int64 device array."""
        nb = min(blocks(n), REDUCE_BLOCKS)
        column = self.int_partial[:, 0]
        _sum[nb, THREADS](values, n, column)
        return int(column[:nb].copy_to_host().sum())
