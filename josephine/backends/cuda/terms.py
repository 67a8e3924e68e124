"""The optional terms of eq. (4) on the device: the CPU's records and the CPU's arithmetic,
chosen from the CPU's tables.

The pair-loop kernel (`josephine.backends.cuda.rhs`) calls `viscous_pair`,
`density_flux_pair`, `wall_force_pair` and the `shifting_*` functions below with the records
the scene has, as `josephine.physics.rhs` calls those of `josephine.physics.terms`. Each
picks its implementation from the same table (`VISCOUS_PAIR`, `DENSITY_FLUX_PAIR`,
`WALL_FORCE_PAIR`, `SHIFTING`) with the same `implementation()`: a record with no entry is a
typing error, never another model's arithmetic, and the implementations (`morris_pair`,
`rusanov_pair`, `monaghan_kajtar_pair`, ...) are the CPU's own functions compiled for the
GPU, so that both paths do the same operations in the same order.

Two things differ from the CPU, both forced by numba-cuda 0.30:
- numba-cuda's own `overload` (target cuda) chooses the implementation when the kernel is
  typed: the CPU's `overload(..., inline="always")` does not inline arithmetic into a CUDA
  kernel (its arguments arrive as `omitted`).
- A CUDA kernel takes no None argument: an absent term travels as `NO_TERM`, an empty record
  (`device_record`), and compiles to nothing as None does on the CPU.

Under the simulator the kernels run as Python and nothing is typed: the bodies of the
functions below then choose from the same tables at each call, from the record's numba type.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
from numba import types
from numba.cuda.extending import overload

from josephine.physics.terms import (
    DENSITY_FLUX_PAIR,
    SHIFTING,
    VISCOUS_PAIR,
    WALL_FORCE_PAIR,
    implementation,
)


class NoTerm(NamedTuple):
    """An absent term on the device (a CUDA kernel takes no None)."""


NO_TERM = NoTerm()


def device_record(record):
    """The record a kernel takes for a term: the record itself, NO_TERM for None."""
    return NO_TERM if record is None else record


def is_absent(record_type) -> bool:
    """Whether the numba type of a term's record means the term is left out."""
    return (
        isinstance(record_type, types.NoneType)
        or getattr(record_type, "instance_class", None) is NoTerm
    )


def chosen(table, record_type, term: str, absent):
    """The implementation of a record of `record_type` in the CPU's `table`, `absent` for a
    left-out term; a record with none is a TypeError."""
    return absent if is_absent(record_type) else implementation(table, record_type, term)


# What a left-out term does: nothing, and so it compiles to nothing.
def no_viscosity(viscosity, m_j, rho_i, rho_j, r2, f, x_dot_grad, dx_ij, dy_ij, u_ij, v_ij):
    return 0.0, 0.0


def no_density_flux(flux, k, j, c_i, c_j, rho_i, rho_j, dx_ij, dy_ij, r2, x_dot_grad, vol_j):
    return 0.0


def no_wall_force(wall_force, i, j, r2, dx_ij, dy_ij, share):
    return 0.0, 0.0


def no_shifting_start(shifting):
    return ()


def no_shifting_pair(shifting, sums, kernel, r2, f, dx_ij, dy_ij, vol_j, rho_ji, u_ij, v_ij):
    return sums


def no_shifting_rates(shifting, sums, u_i, v_i):
    return 0.0, 0.0, 0.0, 0.0, 0.0


NO_SHIFTING = (no_shifting_start, no_shifting_pair, no_shifting_rates)


def viscous_pair(viscosity, m_j, rho_i, rho_j, r2, f, x_dot_grad, dx_ij, dy_ij, u_ij, v_ij):
    """Viscous acceleration on i from j, as `josephine.physics.terms.viscous_pair`."""
    impl = chosen(VISCOUS_PAIR, numba.typeof(viscosity), "viscosity", no_viscosity)
    return impl(viscosity, m_j, rho_i, rho_j, r2, f, x_dot_grad, dx_ij, dy_ij, u_ij, v_ij)


def density_flux_pair(flux, k, j, c_i, c_j, rho_i, rho_j, dx_ij, dy_ij, r2, x_dot_grad, vol_j):
    """The density flux's contribution to drho_i/dt / rho_i from j, as
    `josephine.physics.terms.density_flux_pair` (delta-SPH's record carrying the device's
    gradient of the work rows: `josephine.backends.cuda.density_gradient`)."""
    impl = chosen(DENSITY_FLUX_PAIR, numba.typeof(flux), "densityFlux", no_density_flux)
    return impl(flux, k, j, c_i, c_j, rho_i, rho_j, dx_ij, dy_ij, r2, x_dot_grad, vol_j)


def wall_force_pair(wall_force, i, j, r2, dx_ij, dy_ij, share):
    """The wall force's acceleration on fluid particle i from work row j, as
    `josephine.physics.terms.wall_force_pair` (the record's owners those of the device's
    rows: `josephine.backends.cuda.wall_force`)."""
    impl = chosen(WALL_FORCE_PAIR, numba.typeof(wall_force), "wallForce", no_wall_force)
    return impl(wall_force, i, j, r2, dx_ij, dy_ij, share)


def shifting_start(shifting):
    """The shifting sums before the first neighbour, as `josephine.physics.terms`."""
    return chosen(SHIFTING, numba.typeof(shifting), "shifting", NO_SHIFTING)[0](shifting)


def shifting_pair(shifting, sums, kernel, r2, f, dx_ij, dy_ij, vol_j, rho_ji, u_ij, v_ij):
    """The shifting sums with neighbour j added, as `josephine.physics.terms`."""
    impl = chosen(SHIFTING, numba.typeof(shifting), "shifting", NO_SHIFTING)[1]
    return impl(shifting, sums, kernel, r2, f, dx_ij, dy_ij, vol_j, rho_ji, u_ij, v_ij)


def shifting_rates(shifting, sums, u_i, v_i):
    """What the shift adds to particle i, as `josephine.physics.terms.shifting_rates`."""
    impl = chosen(SHIFTING, numba.typeof(shifting), "shifting", NO_SHIFTING)[2]
    return impl(shifting, sums, u_i, v_i)


def corrected_gradient(lmat, k, j, gwx, gwy):
    """The kernel gradient of work rows k and j as the pressure term takes it: corrected,
    (L_k + L_j)/2 grad_w_kj, with lmat the matrices of `josephine.backends.cuda.correction`
    (the CPU's `josephine.physics.terms.corrected_gradient`); grad_w_kj itself when lmat is
    NO_TERM (no correction: compiled out). This body runs under the simulator; on a GPU the
    overload below chooses when the kernel is typed."""
    if isinstance(lmat, NoTerm):
        return gwx, gwy
    return _corrected(lmat, k, j, gwx, gwy)


def _corrected(lmat, k, j, gwx, gwy):
    l_xx = 0.5 * (lmat[k, 0] + lmat[j, 0])
    l_xy = 0.5 * (lmat[k, 1] + lmat[j, 1])
    l_yy = 0.5 * (lmat[k, 2] + lmat[j, 2])
    return l_xx * gwx + l_xy * gwy, l_xy * gwx + l_yy * gwy


# The typing-time choices (their parameters are the stubs', as numba's overload requires).
@overload(viscous_pair, inline="always")
def _viscous_pair(viscosity, m_j, rho_i, rho_j, r2, f, x_dot_grad, dx_ij, dy_ij, u_ij, v_ij):
    return chosen(VISCOUS_PAIR, viscosity, "viscosity", no_viscosity)


@overload(density_flux_pair, inline="always")
def _density_flux_pair(flux, k, j, c_i, c_j, rho_i, rho_j, dx_ij, dy_ij, r2, x_dot_grad, vol_j):
    return chosen(DENSITY_FLUX_PAIR, flux, "densityFlux", no_density_flux)


@overload(wall_force_pair, inline="always")
def _wall_force_pair(wall_force, i, j, r2, dx_ij, dy_ij, share):
    return chosen(WALL_FORCE_PAIR, wall_force, "wallForce", no_wall_force)


@overload(shifting_start, inline="always")
def _shifting_start(shifting):
    return chosen(SHIFTING, shifting, "shifting", NO_SHIFTING)[0]


@overload(shifting_pair, inline="always")
def _shifting_pair(shifting, sums, kernel, r2, f, dx_ij, dy_ij, vol_j, rho_ji, u_ij, v_ij):
    return chosen(SHIFTING, shifting, "shifting", NO_SHIFTING)[1]


@overload(shifting_rates, inline="always")
def _shifting_rates(shifting, sums, u_i, v_i):
    return chosen(SHIFTING, shifting, "shifting", NO_SHIFTING)[2]


@overload(corrected_gradient, inline="always")
def _corrected_gradient(lmat, k, j, gwx, gwy):
    if is_absent(lmat):

        def uncorrected(lmat, k, j, gwx, gwy):
            return gwx, gwy

        return uncorrected
    return _corrected
