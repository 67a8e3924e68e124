"""Fluid particles on a square lattice of spacing dx, in hydrostatic equilibrium.

Each region is filled with the centres of the lattice cells that lie inside it (anchored at
the region's lower-left corner, so a wall on the region's edge sits dx/2 from the first
particles, as ghost walls need). Density and pressure start hydrostatic below the region's
surface level, `p = rho0 |g| (h - y)` and rho from the inverse of the Tait equation of state;
each particle's mass is rho dx^2, so that its volume is exactly the lattice cell.
"""

from __future__ import annotations

import numpy as np

from josephine.case.settings import PhysicalSettings, RegionSettings
from josephine.particles.state import N_STATE, RHO, Particles, U, V, X, Y
from josephine.physics.eos import tait_eos


def lattice_in_region(region: RegionSettings, dx: float) -> np.ndarray:
    """Lattice cell centres inside the region, shape (n, 2)."""
    pts = np.asarray(region.points)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    nx, ny = (np.floor((hi - lo) / dx + 1e-9)).astype(int)
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    xy = np.column_stack([lo[0] + (i.ravel() + 0.5) * dx, lo[1] + (j.ravel() + 0.5) * dx])
    if region.shape == "polygon":
        xy = xy[inside_polygon(xy, pts)]
    return xy


def inside_polygon(xy: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Even-odd rule: which points lie inside the closed polygon (vertices in order)."""
    x, y = xy[:, 0], xy[:, 1]
    inside = np.zeros(len(xy), dtype=bool)
    for (x1, y1), (x2, y2) in zip(polygon, np.roll(polygon, -1, axis=0), strict=True):
        crosses = (y1 > y) != (y2 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
        inside ^= crosses & (x < x_cross)
    return inside


def generate_particles(
    regions: tuple[RegionSettings, ...], dx: float, physical: PhysicalSettings
) -> Particles:
    """All regions' particles with hydrostatic density, velocity and mass."""
    eos = tait_eos(physical.rho0, physical.c0)
    g = float(np.hypot(*physical.gravity))
    blocks = []
    for region in regions:
        xy = lattice_in_region(region, dx)
        y = np.zeros((len(xy), N_STATE))
        y[:, [X, Y]] = xy
        y[:, [U, V]] = region.velocity
        p = physical.rho0 * g * np.maximum(region.surface_level - xy[:, 1], 0.0)
        y[:, RHO] = eos.rho0 * (1.0 + p / eos.b) ** (1.0 / 7.0)
        blocks.append(y)
    y = np.concatenate(blocks)
    n = len(y)
    return Particles(
        y=y,
        m=y[:, RHO] * dx * dx,
        kind=np.zeros(n, dtype=np.int64),
        id=np.arange(n, dtype=np.int64),
    )
