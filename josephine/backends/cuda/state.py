"""Kernels on the fluid state between right-hand sides, one thread a particle: the
Runge-Kutta stage sums (`josephine.integrators.runge_kutta._combine`), the particles put
back across the walls (`josephine.boundaries.ghosts.reflect_at_walls`), the re-sorting
of the fluid by cell (`CpuStepper.sort_by_cell`), and the rows in a box (those an immersed
body's forcing may change, copied to the host and back).
"""

from __future__ import annotations

from numba import cuda

from josephine.backends.cuda import THREADS, blocks
from josephine.particles.state import U, V, X, Y


@cuda.jit(cache=True)
def _combine(out, y0, stages, weights, n_weights):
    """out = y0 + sum_s weights[s] * stages[s] for s < n_weights (the CPU's sum order)."""
    i = cuda.grid(1)
    if i >= y0.shape[0]:
        return
    for q in range(y0.shape[1]):
        acc = y0[i, q]
        for s in range(n_weights):
            acc += weights[s] * stages[s, i, q]
        out[i, q] = acc


def combine(out, y0, stages, weights: tuple[float, ...], n_weights: int) -> None:
    """out = y0 + sum_s weights[s] stages[s], s < n_weights, on the device (out may be y0).
    weights: a tuple of one weight a stage (those from n_weights on are not read)."""
    _combine[blocks(y0.shape[0]), THREADS](out, y0, stages, weights, n_weights)


@cuda.jit(cache=True)
def _reflect(y, walls, max_depth, reflected, deep_wall):
    """Reflect particle i back across each wall it is behind by less than max_depth, wall by
    wall (the CPU's arithmetic); reflected[i]: how many times; deep_wall[i]: the first wall
    it is behind by more (then left there), else -1."""
    i = cuda.grid(1)
    if i >= y.shape[0]:
        return
    count = 0
    deep_wall[i] = -1
    for w in range(walls.point.shape[0]):
        nx = walls.normal[w, 0]
        ny = walls.normal[w, 1]
        d = (y[i, X] - walls.point[w, 0]) * nx + (y[i, Y] - walls.point[w, 1]) * ny
        if d >= 0.0:
            continue
        if d < -max_depth:
            deep_wall[i] = w
            break
        y[i, X] -= 2.0 * d * nx
        y[i, Y] -= 2.0 * d * ny
        un = (y[i, U] - walls.velocity[w, 0]) * nx + (y[i, V] - walls.velocity[w, 1]) * ny
        if un < 0.0:
            y[i, U] -= 2.0 * un * nx
            y[i, V] -= 2.0 * un * ny
        count += 1
    reflected[i] = count


def reflect(y, walls, max_depth: float, reflected, deep_wall) -> None:
    """Put the particles of the device state y back across the device walls (see _reflect)."""
    _reflect[blocks(y.shape[0]), THREADS](y, walls, max_depth, reflected, deep_wall)


@cuda.jit(cache=True)
def _fluid_flags(order, n_fluid, flags):
    """flags[k] = 1 where work row k is a fluid particle."""
    k = cuda.grid(1)
    if k < order.shape[0]:
        flags[k] = 1 if order[k] < n_fluid else 0


@cuda.jit(cache=True)
def _fluid_order(order, n_fluid, scanned_flags, fluid_order):
    """The fluid particles in row order: fluid_order[scanned_flags[k] - 1] = order[k]."""
    k = cuda.grid(1)
    if k < order.shape[0] and order[k] < n_fluid:
        fluid_order[scanned_flags[k] - 1] = order[k]


@cuda.jit(cache=True)
def _gather(y, m, rows, permutation, y_out, m_out, rows_out):
    """Row q of the outputs from row permutation[q] of the inputs."""
    q = cuda.grid(1)
    if q >= y.shape[0]:
        return
    i = permutation[q]
    for c in range(y.shape[1]):
        y_out[q, c] = y[i, c]
    m_out[q] = m[i]
    rows_out[q] = rows[i]


def fluid_in_cell_order(order, n_fluid: int, flags, scan, fluid_order) -> None:
    """fluid_order[:n_fluid] = order[order < n_fluid] (the fluid rows of a cell order, in
    that order) on the device; flags: a scratch int64 array at least as long as order."""
    n = order.shape[0]
    _fluid_flags[blocks(n), THREADS](order, n_fluid, flags)
    scan(flags, n)
    _fluid_order[blocks(n), THREADS](order, n_fluid, flags, fluid_order)


def gather(y, m, rows, permutation, y_out, m_out, rows_out) -> None:
    """y_out, m_out, rows_out = y, m, rows in the row order `permutation`, on the device."""
    _gather[blocks(y.shape[0]), THREADS](y, m, rows, permutation, y_out, m_out, rows_out)


@cuda.jit(cache=True)
def _in_box(y, lo_x, lo_y, hi_x, hi_y, flags):
    """flags[i] = 1 where particle i is strictly inside the box (enforce_no_slip's test)."""
    i = cuda.grid(1)
    if i < y.shape[0]:
        inside = lo_x < y[i, X] < hi_x and lo_y < y[i, Y] < hi_y
        flags[i] = 1 if inside else 0


@cuda.jit(cache=True)
def _flagged_rows(scanned_flags, n, selected):
    """selected[scanned_flags[i] - 1] = i for each flagged i (the flags' inclusive sums)."""
    i = cuda.grid(1)
    if i >= n:
        return
    before = scanned_flags[i - 1] if i > 0 else 0
    if scanned_flags[i] > before:
        selected[before] = i


@cuda.jit(cache=True)
def _take(y, m, rows, y_out, m_out):
    q = cuda.grid(1)
    if q < rows.shape[0]:
        for c in range(y.shape[1]):
            y_out[q, c] = y[rows[q], c]
        m_out[q] = m[rows[q]]


@cuda.jit(cache=True)
def _put(y, rows, values):
    q = cuda.grid(1)
    if q < rows.shape[0]:
        for c in range(y.shape[1]):
            y[rows[q], c] = values[q, c]


def rows_in_box(y, lo, hi, flags, scan, selected) -> int:
    """selected[:count] = the rows of the device state y strictly inside the box (lo, hi),
    in ascending order; returns count. flags: an int64 scratch at least as long as y."""
    n = y.shape[0]
    _in_box[blocks(n), THREADS](y, float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]), flags)
    scan(flags, n)
    count = int(flags[n - 1 : n].copy_to_host()[0]) if n else 0
    _flagged_rows[blocks(n), THREADS](flags, n, selected)
    return count


def take_rows(y, m, rows, y_out, m_out) -> None:
    """y_out, m_out = y[rows], m[rows] on the device."""
    _take[blocks(rows.shape[0]), THREADS](y, m, rows, y_out, m_out)


def put_rows(y, rows, values) -> None:
    """y[rows] = values on the device."""
    _put[blocks(rows.shape[0]), THREADS](y, rows, values)
