"""The right-hand side of eq. (4) on the device (`josephine.physics.rhs.evaluate_rhs`), and
the absorbing zone (`josephine.boundaries.absorber.absorb`).

One thread a row of the work array, in the gather form: the thread of a fluid particle i sums
over its neighbours j (fluid and ghost) in the 3 x 3 cells around its own, row by row and in
row order within each (the order of the CPU's `neighbours_of`), and writes dydt[i] once. No
two threads write the same particle and nothing is accumulated across threads (no atomics):
each sum runs in the CPU's order whatever the launch. The pair arithmetic is the CPU's, term
by term (`josephine.backends.cuda.terms` for the optional ones); the results differ from the
CPU's by rounding only (the GPU contracts a * b + c into one fused operation, the CPU's
fastmath loop may reorder).
"""

from __future__ import annotations

import math

from numba import cuda

from josephine.backends.cuda import THREADS, blocks
from josephine.backends.cuda.terms import (
    corrected_gradient,
    density_flux_pair,
    shifting_pair,
    shifting_rates,
    shifting_start,
    viscous_pair,
    wall_force_pair,
)
from josephine.kernels.gaussian import dw_dr_over_r
from josephine.neighbours.celllist import WC, WP, WRHO, WU, WV, WVOL, WX, WY
from josephine.particles.state import RHO, U, V, X, Y


@cuda.jit(device=True, inline="always")
def cell_of(nb, px, py):
    """The (cx, cy) cell of a point, clamped to the grid (`celllist.cell_of`)."""
    cx = int((px - nb.x0) * nb.inv_cell)
    cy = int((py - nb.y0) * nb.inv_cell)
    return min(max(cx, 0), nb.ncx - 1), min(max(cy, 0), nb.ncy - 1)


@cuda.jit(cache=True)
def _rhs(nb, kernel, gravity, terms, correction, dydt, pairs):
    """dydt[i] for the fluid particle i of each work row k, and pairs[k] its neighbours."""
    viscosity, density_flux, shifting, wall_force = terms
    k = cuda.grid(1)
    work = nb.work
    if k >= work.shape[0]:
        return
    i = nb.order[k]
    if i >= nb.n_fluid:
        pairs[k] = 0
        return
    g_x, g_y = gravity
    cut2 = kernel.cutoff2
    xi, yi = work[k, WX], work[k, WY]
    ui, vi = work[k, WU], work[k, WV]
    rho_i, p_i, c_i = work[k, WRHO], work[k, WP], work[k, WC]
    m_i = work[k, WVOL] * rho_i
    ax = 0.0
    ay = 0.0
    visc_x = 0.0
    visc_y = 0.0
    wall_x = 0.0
    wall_y = 0.0
    div = 0.0
    flux = 0.0
    shift = shifting_start(shifting)
    m = 0
    cx, cy = cell_of(nb, xi, yi)
    for row in range(max(cy - 1, 0), min(cy + 1, nb.ncy - 1) + 1):
        start = nb.cell_start[row * nb.ncx + max(cx - 1, 0)]
        end = nb.cell_start[row * nb.ncx + min(cx + 1, nb.ncx - 1) + 1]
        for j in range(start, end):
            dx_ij = xi - work[j, WX]
            dy_ij = yi - work[j, WY]
            r2 = dx_ij * dx_ij + dy_ij * dy_ij
            if j == k or not r2 < cut2:  # (a NaN distance is no neighbour, as on the CPU)
                continue
            m += 1
            f = dw_dr_over_r(kernel, r2)
            gwx = f * dx_ij
            gwy = f * dy_ij
            rho_j = work[j, WRHO]
            vol_j = work[j, WVOL]
            u_ij = ui - work[j, WU]
            v_ij = vi - work[j, WV]
            press = (p_i + work[j, WP]) * vol_j
            pgx, pgy = corrected_gradient(correction, k, j, gwx, gwy)
            ax -= press * pgx
            ay -= press * pgy
            div += (u_ij * gwx + v_ij * gwy) * vol_j
            x_dot_grad = f * r2
            flux += density_flux_pair(
                density_flux,
                k,
                j,
                c_i,
                work[j, WC],
                rho_i,
                rho_j,
                dx_ij,
                dy_ij,
                r2,
                x_dot_grad,
                vol_j,
            )
            vx, vy = viscous_pair(
                viscosity,
                vol_j * rho_j,
                rho_i,
                rho_j,
                r2,
                f,
                x_dot_grad,
                dx_ij,
                dy_ij,
                u_ij,
                v_ij,
            )
            visc_x += vx
            visc_y += vy
            wx, wy = wall_force_pair(wall_force, i, j, r2, dx_ij, dy_ij, vol_j * rho_j / m_i)
            wall_x += wx
            wall_y += wy
            shift = shifting_pair(
                shifting, shift, kernel, r2, f, dx_ij, dy_ij, vol_j, rho_j - rho_i, u_ij, v_ij
            )
    pairs[k] = m
    shift_x, shift_y, shift_rho, shift_u, shift_v = shifting_rates(shifting, shift, ui, vi)
    dydt[i, X] = ui + shift_x
    dydt[i, Y] = vi + shift_y
    dydt[i, U] = ax / rho_i + visc_x + wall_x + g_x + shift_u
    dydt[i, V] = ay / rho_i + visc_y + wall_y + g_y + shift_v
    dydt[i, RHO] = rho_i * (div + flux) + shift_rho


def evaluate_rhs(nb, kernel, gravity, terms, correction, dydt, pairs) -> None:
    """Fill dydt (device, (N_fluid, 5)) with the right-hand side on the device
    `Neighbourhood` nb, and pairs[:rows] with each work row's neighbours (0 for ghosts).

    terms: the (viscosity, density_flux, shifting, wall_force) records as kernels take them
    (`terms.device_record`; the wall force's with the owners of nb's rows,
    `josephine.backends.cuda.wall_force`); correction: the kernel-gradient correction's matrices
    (`josephine.backends.cuda.correction`), NO_TERM for none.
    """
    rows = nb.work.shape[0]
    _rhs[blocks(rows), THREADS](nb, kernel, gravity, terms, correction, dydt, pairs)


@cuda.jit(cache=True)
def _absorb(zone, y, dydt):
    """The absorbing zone on the accelerations of particle i (the CPU's `absorb`)."""
    i = cuda.grid(1)
    if i >= y.shape[0]:
        return
    xi = (y[i, X] - zone.x_start) / zone.length
    if xi <= 0.0:
        return
    s = zone.strength * math.sin(0.5 * math.pi * min(xi, 1.0)) ** 2
    dydt[i, U] = (1.0 - s) * dydt[i, U] - s * y[i, U] / zone.relaxation_time
    dydt[i, V] = (1.0 - s) * dydt[i, V] - s * y[i, V] / zone.relaxation_time


def absorb(zone, y, dydt) -> None:
    """Apply the absorbing zone to the accelerations in dydt of the state y (device)."""
    _absorb[blocks(y.shape[0]), THREADS](zone, y, dydt)
