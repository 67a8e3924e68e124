"""Particle packing of the start lattice against oblique walls (`packing { ... }` in
system/particleDict).

A square lattice leaves stairs along a slope: particles a fraction of dx from the wall, whose
kernel sums over the fluid and the ghosts run from 0.8 to 1.3 (1 in the bulk). Released,
they are thrown about by the pressure those sums imply. Packing moves each particle down the
gradient of its kernel sum, sum_j w_ij V_j over the fluid and the ghosts: the overdamped
motion under a uniform background pressure of Colagrossi, Bouscasse, Antuono & Marrone
(2012), whose rest state is a particle set with uniform kernel sums, the ghosts mirrored at
every iteration as in the run. Each iteration moves a particle by

    delta x_i = -C eps^2 sum_j grad_w_ij V_j,   C = 0.3, |delta x_i| <= dx / 10

(about 0.6 of the way to its balance: a Gaussian's sum has curvature near 2 / eps^2).

The start is first moved off the walls (`off_the_walls`): the lattice's stairs leave sites a
few hundredths of dx from a slope (or from the lid in a shoreline's wedge), which pair with
their own images at r -> 0, where the Gaussian's gradient vanishes, so that nothing pushes
them off the wall; each site nearer a wall than dx / 2 is moved out to dx / 2 (halfway
between two walls nearer together than dx).

The still surface is mirrored as a lid while packing (the highest surfaceLevel, a region's
top standing for one not given), so that the particles under it stay at rest; what the lid
cannot stand for stays on the lattice (`held`): the particles within the kernel's reach of
any other free surface (a point of the lattice that no region fills and no wall hides). A
shoreline's wedge between the lid and a sloping bed is packed as the rest once its start
is off the walls (held on the lattice from the stairs instead, its kernel sums stayed at
0.75-1.24 where the water is 1 to 4 dx deep; packed, 0.89-1.01). No move may take a
particle nearer a wall than dx / 4 unless it was nearer already.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from josephine.boundaries.ghosts import Walls
from josephine.boundaries.polylines import (
    Polylines,
    distances_to_walls,
    static_polylines,
    wall_ghosts,
)
from josephine.case.settings import (
    PackingSettings,
    PhysicalSettings,
    RegionSettings,
    WallSettings,
)
from josephine.case.settings import still_water_level as still_level
from josephine.cli.log import Progress
from josephine.kernels.gaussian import GaussianKernel, dw_dr_over_r, kernel_value
from josephine.neighbours.celllist import (
    WVOL,
    WX,
    WY,
    build_neighbourhood,
    max_candidates,
    neighbours_of,
)
from josephine.particles.generate import inside_regions
from josephine.particles.state import DIM, N_STATE, RHO
from josephine.physics.eos import tait_eos
from josephine.simulation.scene import static_walls

STEP_FACTOR = 0.3  # C
LARGEST_MOVE = 0.1  # of dx, per iteration
CLOSEST_TO_A_WALL = 0.25  # of dx
CONVERGED = 1e-4  # of dx: the largest move at which packing stops
SOUND_START_ITERATIONS = 50  # most rounds of `off_the_walls`
BLOCK = 64


@dataclass(frozen=True)
class PackingReport:
    iterations: int
    held: int  # particles left on the lattice
    moved: int  # the others
    # the moving particles' kernel sums: least, largest and RMS deviation from one
    sums_before: tuple[float, float, float]
    sums_after: tuple[float, float, float]
    largest_shift: float  # the farthest any particle ended from its lattice site (m)


def pack_particles(
    xy: np.ndarray,
    regions: tuple[RegionSettings, ...],
    walls: tuple[WallSettings, ...],
    dx: float,
    kernel: GaussianKernel,
    physical: PhysicalSettings,
    settings: PackingSettings,
    *,
    log=print,
    progress_stream=None,
) -> tuple[np.ndarray, PackingReport]:
    """The packed positions of the lattice sites `xy` (n, 2) of the fluid `regions` against
    `walls`, and what packing did. Every particle has the lattice cell's volume dx^2."""
    planes, lines = walls_with_lid(walls, still_level(regions))
    cutoff = kernel.cutoff
    start = off_the_walls(xy, planes, lines, dx)
    held = held_on_the_lattice(start, regions, planes, lines, dx, cutoff)
    eos = tait_eos(physical.rho0, physical.c0)
    gravity = np.zeros(DIM)  # the ghosts' density is not used: only their volume dx^2
    y = np.zeros((len(xy), N_STATE))
    y[:, :2] = start
    y[:, RHO] = eos.rho0
    m = np.full(len(xy), eos.rho0 * dx * dx)
    moving = ~held
    distance = distances_to_walls(start, planes, lines).min(axis=1)

    def sums_and_gradients():
        ghosts = wall_ghosts(y, m, planes, lines, cutoff, eos, gravity)
        nb, ok = build_neighbourhood(y, m, ghosts, eos, cutoff)
        if not ok:
            raise RuntimeError("packing: the particles do not fit a cell list")
        return kernel_sums(nb, kernel, len(y))

    sums_before, gradient = sums_and_gradients()
    sums = sums_before
    progress = Progress(settings.iterations, 0, label="Iteration", stream=progress_stream)
    done = 0
    for done in range(1, settings.iterations + 1):
        move = -STEP_FACTOR * kernel.eps**2 * gradient
        move[held] = 0.0
        length = np.hypot(move[:, 0], move[:, 1])
        too_far = length > LARGEST_MOVE * dx
        move[too_far] *= (LARGEST_MOVE * dx / length[too_far])[:, None]
        new_distance = distances_to_walls(y[:, :2] + move, planes, lines).min(axis=1)
        nearer = new_distance < np.minimum(distance, CLOSEST_TO_A_WALL * dx)
        move[nearer] = 0.0
        y[:, :2] += move
        distance = np.where(nearer, distance, new_distance)
        largest = float(np.hypot(move[:, 0], move[:, 1]).max(initial=0.0))
        progress.update(done, f"largest move {largest / dx:.1e} dx")
        sums, gradient = sums_and_gradients()
        if largest < CONVERGED * dx:
            break
    progress.close()
    report = PackingReport(
        done,
        int(held.sum()),
        int(moving.sum()),
        spread(sums_before, moving),
        spread(sums, moving),
        float(np.hypot(*(y[:, :2] - xy).T).max(initial=0.0)),
    )
    log(
        f"Packing: {report.moved} particles packed in {report.iterations} iterations, "
        f"{report.held} held on the lattice; their kernel sums from "
        f"{report.sums_before[0]:.3f}-{report.sums_before[1]:.3f} (RMS deviation "
        f"{report.sums_before[2]:.2g}) to {report.sums_after[0]:.3f}-{report.sums_after[1]:.3f} "
        f"({report.sums_after[2]:.2g}); largest shift {report.largest_shift / dx:.2f} dx"
    )
    return y[:, :2].copy(), report


def spread(sums, moving) -> tuple[float, float, float]:
    """The least and largest kernel sums of the moving particles (all where none moves)
    and their RMS deviation from one."""
    s = sums[moving] if moving.any() else sums
    return float(s.min()), float(s.max()), float(np.sqrt(np.mean((s - 1.0) ** 2)))


def off_the_walls(xy: np.ndarray, planes: Walls, lines, dx: float) -> np.ndarray:
    """The sites `xy` with those nearer a wall (the lid among them) than dx / 2 moved out to
    dx / 2 from it along its normal, or to halfway between two walls nearer together than
    dx: descent of the penalty E = 1/2 sum_w (dx / 2 - d_w)^2 over the walls nearer than
    dx / 2,

        x <- x + 1/2 sum_w (dx / 2 - d_w) grad d_w,

    until no site moves by more than CONVERGED dx (grad d_w, the wall's unit normal at the
    site's nearest wall point, by central differences of `distances_to_walls`; the step 1/2
    halves the gap to dx / 2 from one wall and lands halfway between two facing walls at
    once). dx / 2 is where the lattice's first row stands from a wall along its own lines.
    Sites dx / 2 or farther from every wall stay put."""
    xy = np.array(xy, dtype=float)
    h = 1e-3 * dx
    for _ in range(SOUND_START_ITERATIONS):
        short = np.clip(0.5 * dx - distances_to_walls(xy, planes, lines), 0.0, None)
        near = short.max(axis=1) > 0.0
        if not near.any():
            break
        p = xy[near]
        across = [  # 2 h grad d_w, along x and y
            distances_to_walls(p + e, planes, lines) - distances_to_walls(p - e, planes, lines)
            for e in ((h, 0.0), (0.0, h))
        ]
        move = 0.5 * np.column_stack([(short[near] * a).sum(axis=1) / (2.0 * h) for a in across])
        xy[near] += move
        if np.hypot(move[:, 0], move[:, 1]).max() < CONVERGED * dx:
            break
    return xy


def walls_with_lid(walls: tuple[WallSettings, ...], level: float) -> tuple[Walls, Polylines]:
    """The walls at rest with the still surface y = level mirrored as one more plane (the
    last of the planes), and the polylines (None without any)."""
    planes = [w for w in walls if w.shape == "plane"]
    lid = static_walls(
        [w.point for w in planes] + [(0.0, level)], [w.normal for w in planes] + [(0.0, -1.0)]
    )
    n = len(planes) + 1
    lines = [(w.points, w.fluid_side) for w in walls if w.shape == "polyline"]
    return lid, static_polylines(lines, n) if lines else None


def held_on_the_lattice(xy, regions, planes: Walls, lines, dx, cutoff) -> np.ndarray:
    """Which sites stay on the lattice: those within `cutoff` of a free surface the lid does
    not mirror (a lattice point there that no region fills and that lies in front of every
    wall and under the lid)."""
    reach = int(np.ceil(cutoff / dx))
    i, j = np.meshgrid(np.arange(-reach, reach + 1), np.arange(-reach, reach + 1))
    near = (i**2 + j**2) * dx * dx < cutoff * cutoff
    offsets = dx * np.column_stack([i[near], j[near]])
    held = np.zeros(len(xy), dtype=bool)
    chunk = max(1, 200_000 // len(offsets))
    for first in range(0, len(xy), chunk):
        sites = xy[first : first + chunk]
        points = (sites[:, None, :] + offsets[None, :, :]).reshape(-1, 2)
        open_ = ~inside_regions(points, regions)
        open_ &= (distances_to_walls(points, planes, lines) > 0.0).all(axis=1)
        held[first : first + chunk] = open_.reshape(len(sites), -1).any(axis=1)
    return held


@njit(parallel=True, cache=True)
def kernel_sums(nb, kernel, n):
    """Each fluid particle's kernel sum sum_j w_ij V_j (itself included) and its gradient
    sum_j grad_w_ij V_j over the fluid and the ghosts (eq. 3), in the particles' order."""
    work = nb.work
    rows = work.shape[0]
    cut2 = kernel.cutoff2
    width = max_candidates(nb)
    sums = np.empty(n)
    gradient = np.empty((n, 2))
    for b in prange((rows + BLOCK - 1) // BLOCK):
        near = np.empty(width, np.int64)
        first = np.int64(b) * BLOCK
        for k in range(first, min(first + BLOCK, rows)):
            i = nb.order[k]
            if i >= nb.n_fluid:
                continue
            m = neighbours_of(nb, k, cut2, near)
            s = kernel_value(kernel, 0.0) * work[k, WVOL]
            g_x = 0.0
            g_y = 0.0
            for q in range(m):
                j = near[q]
                dx = work[k, WX] - work[j, WX]
                dy = work[k, WY] - work[j, WY]
                r2 = dx * dx + dy * dy
                s += kernel_value(kernel, r2) * work[j, WVOL]
                f = dw_dr_over_r(kernel, r2) * work[j, WVOL]
                g_x += f * dx
                g_y += f * dy
            sums[i] = s
            gradient[i, 0] = g_x
            gradient[i, 1] = g_y
    return sums, gradient
