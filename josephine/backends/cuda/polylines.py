"""Polyline walls on the device (`josephine.boundaries.polylines`): their ghosts by the mirror
rule, one thread a fluid particle in two passes (count, then write from each particle's
first row after a prefix sum), and the reflection safeguard, one thread a particle.

The loops over the walls' arrays are those of the CPU's functions of the same names; each
step of them is the CPU's own function of scalars (`along`, `nearer_feature`, `in_front`,
`rigid_motion`, `mirrored_state`, `turns_away`, `wedge_share`, `point_share`,
`band_share`, `reflected_back`), since
under numba's simulator an njit function called from a kernel takes no device array. The
ghosts come in the CPU's order, source by source, segments before corners; the
planes then mirror the fluid and these ghosts (`josephine.backends.cuda.ghosts`, as
`ghosts_with_polylines`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import cuda

from josephine.backends.cuda import THREADS, blocks
from josephine.boundaries.ghosts import composed, reflection_across
from josephine.boundaries.polylines import (
    BLENDED_FROM,
    Polylines,
    band_share,
    in_front,
    mirrored_state,
    nearer_feature,
    point_share,
    reflected_back,
    rigid_motion,
    turns_away,
    wedge_share,
)
from josephine.particles.state import RHO, U, V, X, Y


class DevicePolylines:
    """The polyline walls of each instant on the device: the vertices and the segments'
    normal, centre, velocity, acceleration and spin (stacked, (5, n_s, 2)) copied where they
    changed (a flap turning), the segments' topology and the corners' angles once."""

    def __init__(self, rest: Polylines):
        self.vertex = cuda.device_array_like(rest.vertex)
        self.motion = cuda.device_array((5, len(rest.segment), 2))
        self.segment = cuda.to_device(rest.segment)
        self.joins = cuda.to_device(rest.joins)
        self.wall = cuda.to_device(rest.wall)
        self.angle = cuda.to_device(rest.angle)  # kept by the walls' rigid motions
        self.host = None  # the host walls last copied

    def at(self, lines: Polylines) -> Polylines:
        """The host `lines` (the scene's at one instant) on the device."""
        if lines is not self.host:
            self.vertex.copy_to_device(np.ascontiguousarray(lines.vertex))
            stacked = np.stack(
                [lines.normal, lines.centre, lines.velocity, lines.acceleration, lines.spin]
            )
            self.motion.copy_to_device(np.ascontiguousarray(stacked))
            self.host = lines
        normal, centre, velocity, acceleration, spin = (self.motion[q] for q in range(5))
        return Polylines(
            self.vertex,
            self.segment,
            normal,
            self.joins,
            self.wall,
            centre,
            velocity,
            acceleration,
            spin,
            self.angle,
            lines.tie,
        )

    def buffers(self) -> list:
        """The device arrays it holds (for the memory count)."""
        return [self.vertex, self.motion, self.segment, self.joins, self.wall, self.angle]


@cuda.jit(device=True, inline="always")
def is_corner(walls, v):
    return walls.joins[v, 0] >= 0 and walls.joins[v, 1] >= 0


@cuda.jit(device=True, inline="always")
def is_convex(walls, v):
    before, after = walls.joins[v, 0], walls.joins[v, 1]
    a, b = walls.segment[after, 0], walls.segment[after, 1]
    ex = walls.vertex[b, 0] - walls.vertex[a, 0]
    ey = walls.vertex[b, 1] - walls.vertex[a, 1]
    return turns_away(ex, ey, walls.normal[before, 0], walls.normal[before, 1])


@cuda.jit(device=True, inline="always")
def nearest_feature(walls, px, py):
    """(feature, segment, qx, qy, distance) of the wall feature nearest to (px, py), among
    all the segments (the CPU's `nearest_feature`)."""
    n_s = walls.segment.shape[0]
    nearest = (math.inf, -1, -1, 0.0, 0.0)
    for k in range(n_s):
        a = walls.segment[k, 0]
        b = walls.segment[k, 1]
        ax, ay = walls.vertex[a, 0], walls.vertex[a, 1]
        ex, ey = walls.vertex[b, 0] - ax, walls.vertex[b, 1] - ay
        nearest = nearer_feature(walls.tie, n_s, k, a, b, ax, ay, ex, ey, px, py, nearest)
    best, feature, seg, qx, qy = nearest
    return feature, seg, qx, qy, best


@cuda.jit(device=True, inline="always")
def wall_motion_at(walls, s, qx, qy):
    c, v, a, spin = walls.centre, walls.velocity, walls.acceleration, walls.spin
    return rigid_motion(
        c[s, 0], c[s, 1], v[s, 0], v[s, 1], a[s, 0], a[s, 1], spin[s, 0], spin[s, 1], qx, qy
    )


@cuda.jit(device=True, inline="always")
def convex_share(walls, k, gx, gy, cutoff):
    for e in range(2):
        v = walls.segment[k, e]
        if not is_corner(walls, v) or not is_convex(walls, v):
            continue
        other = walls.joins[v, 1] if e == 1 else walls.joins[v, 0]
        qx, qy = walls.vertex[v, 0], walls.vertex[v, 1]
        far = walls.segment[k, 1 - e]
        kx, ky = walls.vertex[far, 0] - qx, walls.vertex[far, 1] - qy
        ox = walls.vertex[walls.segment[other, e], 0] - qx
        oy = walls.vertex[walls.segment[other, e], 1] - qy
        nkx, nky = walls.normal[k, 0], walls.normal[k, 1]
        nox, noy = walls.normal[other, 0], walls.normal[other, 1]
        share = wedge_share(qx, qy, kx, ky, ox, oy, nkx, nky, nox, noy, gx, gy, cutoff)
        if share >= 0.0:
            return share
    return -1.0


@cuda.jit(device=True, inline="always")
def corner_point_share(walls, v, px, py, cutoff):
    k, o = walls.joins[v, 0], walls.joins[v, 1]
    qx, qy = walls.vertex[v, 0], walls.vertex[v, 1]
    kx = walls.vertex[walls.segment[k, 0], 0] - qx
    ky = walls.vertex[walls.segment[k, 0], 1] - qy
    ox = walls.vertex[walls.segment[o, 1], 0] - qx
    oy = walls.vertex[walls.segment[o, 1], 1] - qy
    rx, ry = px - qx, py - qy
    if rx * kx + ry * ky >= 0.0 or rx * ox + ry * oy >= 0.0:
        return 0.0
    nkx, nky = walls.normal[k, 0], walls.normal[k, 1]
    nox, noy = walls.normal[o, 0], walls.normal[o, 1]
    return point_share(qx, qy, kx, ky, ox, oy, nkx, nky, nox, noy, qx - rx, qy - ry, cutoff)


@cuda.jit(device=True, inline="always")
def is_blended(walls, v):
    return is_corner(walls, v) and not is_convex(walls, v) and walls.angle[v] >= BLENDED_FROM


@cuda.jit(device=True, inline="always")
def concave_share(walls, k, gx, gy, cutoff):
    for e in range(2):
        v = walls.segment[k, e]
        if not is_blended(walls, v):
            continue
        other = walls.joins[v, 1] if e == 1 else walls.joins[v, 0]
        qx, qy = walls.vertex[v, 0], walls.vertex[v, 1]
        far = walls.segment[k, 1 - e]
        kx, ky = walls.vertex[far, 0] - qx, walls.vertex[far, 1] - qy
        nkx, nky = walls.normal[k, 0], walls.normal[k, 1]
        nox, noy = walls.normal[other, 0], walls.normal[other, 1]
        alpha = walls.angle[v]
        share = band_share(qx, qy, kx, ky, nkx, nky, nox, noy, alpha, gx, gy, cutoff)
        if share >= 0.0:
            return share
    return -1.0


@cuda.jit(device=True, inline="always")
def _put(ghosts, row, state, mass, source, r):
    """Write one ghost: its (x, y, u, v, rho), mass, source and reflection r (row-major)."""
    ghosts.x[row, 0], ghosts.x[row, 1], ghosts.u[row, 0], ghosts.u[row, 1], ghosts.rho[row] = state
    ghosts.m[row] = mass
    ghosts.source[row] = source
    ghosts.reflection[row, 0], ghosts.reflection[row, 1] = r[0], r[1]
    ghosts.reflection[row, 2], ghosts.reflection[row, 3] = r[2], r[3]


@cuda.jit(device=True, inline="always")
def _candidates(walls, cutoff, eos, gravity, y, m, i, ghosts, first, write):
    """The ghosts of fluid particle i that the mirror rule keeps (the CPU's `_candidates`);
    with `write`, written from row `first` of `ghosts` on. Returns how many."""
    g_x, g_y = gravity
    px, py, pu, pv, prho = y[i, X], y[i, Y], y[i, U], y[i, V], y[i, RHO]
    n_s = walls.segment.shape[0]
    kept = 0
    for k in range(n_s):  # mirrored across segment k: its foot inside the segment, in front
        a = walls.segment[k, 0]
        ax, ay = walls.vertex[a, 0], walls.vertex[a, 1]
        ex = walls.vertex[walls.segment[k, 1], 0] - ax
        ey = walls.vertex[walls.segment[k, 1], 1] - ay
        nx, ny = walls.normal[k, 0], walls.normal[k, 1]
        open_start = is_blended(walls, a)
        open_end = is_blended(walls, walls.segment[k, 1])
        d, beyond = in_front(
            walls.tie, ax, ay, ex, ey, nx, ny, px, py, cutoff, open_start, open_end
        )
        if d < 0.0:
            continue
        gx_, gy_ = px - 2.0 * d * nx, py - 2.0 * d * ny
        share = convex_share(walls, k, gx_, gy_, cutoff)
        if share < 0.0:
            share = concave_share(walls, k, gx_, gy_, cutoff)
        if share < 0.0:  # away from the corners' blends: the ghost's nearest feature is k
            if beyond or nearest_feature(walls, gx_, gy_)[0] != k:
                continue
            share = 1.0
        elif share == 0.0:
            continue
        if write:
            qx, qy = px - d * nx, py - d * ny
            wu, wv, wax, way = wall_motion_at(walls, k, qx, qy)
            state = mirrored_state(
                eos, g_x, g_y, False, wu, wv, wax, way, qx, qy, nx, ny, px, py, pu, pv, prho
            )
            _put(ghosts, first + kept, state, share * m[i], i, reflection_across(nx, ny))
        kept += 1
    for v in range(walls.vertex.shape[0]):  # mirrored through corner v
        if not is_corner(walls, v) or is_blended(walls, v):
            continue
        qx, qy = walls.vertex[v, 0], walls.vertex[v, 1]
        r = math.sqrt((px - qx) ** 2 + (py - qy) ** 2)
        if r >= cutoff or r == 0.0:
            continue
        share = 1.0
        if is_convex(walls, v):
            share = corner_point_share(walls, v, px, py, cutoff)
            if share == 0.0:
                continue
            s = walls.joins[v, 0]
        else:
            feature, s, _, _, _ = nearest_feature(walls, 2.0 * qx - px, 2.0 * qy - py)
            if feature != n_s + v:
                continue
        if write:
            nx, ny = (px - qx) / r, (py - qy) / r
            wu, wv, wax, way = wall_motion_at(walls, s, qx, qy)
            state = mirrored_state(
                eos, g_x, g_y, True, wu, wv, wax, way, qx, qy, nx, ny, px, py, pu, pv, prho
            )
            _put(ghosts, first + kept, state, share * m[i], i, (-1.0, 0.0, 0.0, -1.0))  # -I
        kept += 1
    return kept


@cuda.jit(cache=True)
def _count(y, m, walls, cutoff, eos, gravity, ghosts, counts):
    """counts[i + 1] = the number of polyline ghosts of fluid particle i; counts[0] = 0."""
    i = cuda.grid(1)
    if i == 0:
        counts[0] = 0
    if i < y.shape[0]:
        counts[i + 1] = _candidates(walls, cutoff, eos, gravity, y, m, i, ghosts, 0, False)


@cuda.jit(cache=True)
def _fill(y, m, walls, cutoff, eos, gravity, ghosts, offsets):
    """Write the polyline ghosts of fluid particle i from row offsets[i] on."""
    i = cuda.grid(1)
    if i < y.shape[0] and offsets[i] < offsets[i + 1]:
        _candidates(walls, cutoff, eos, gravity, y, m, i, ghosts, offsets[i], True)


def polyline_ghosts(y, m, walls, cutoff, eos, gravity, counts, scan, reserve) -> int:
    """The polyline ghosts of the device fluid state y (masses m) across the device `walls`,
    written from row 0 of the ghost buffers `reserve(total)` returns; returns total.
    counts: an int64 scratch of at least len(y) + 1 rows; scan: the prefix sum."""
    n = y.shape[0]
    ghosts = reserve(0)
    _count[blocks(n), THREADS](y, m, walls, cutoff, eos, gravity, ghosts, counts)
    scan(counts, n + 1)
    total = int(counts[n : n + 1].copy_to_host()[0])
    _fill[blocks(n), THREADS](y, m, walls, cutoff, eos, gravity, reserve(total), counts)
    return total


@cuda.jit(cache=True)
def _stack(y, m, ghosts, out_y, out_m):
    """Rows of out_y, out_m: the fluid's, then the ghosts' (the state a plane mirrors)."""
    k = cuda.grid(1)
    n = y.shape[0]
    if k < n:
        for c in range(y.shape[1]):
            out_y[k, c] = y[k, c]
        out_m[k] = m[k]
    elif k < out_y.shape[0]:
        g = k - n
        out_y[k, X], out_y[k, Y] = ghosts.x[g, 0], ghosts.x[g, 1]
        out_y[k, U], out_y[k, V] = ghosts.u[g, 0], ghosts.u[g, 1]
        out_y[k, RHO] = ghosts.rho[g]
        out_m[k] = ghosts.m[g]


def stack(y, m, ghosts, out_y, out_m) -> None:
    """out_y, out_m = the fluid state y and masses m, then the device `ghosts`' rows."""
    _stack[blocks(out_y.shape[0]), THREADS](y, m, ghosts, out_y, out_m)


@cuda.jit(cache=True)
def _compose(ghosts, first, total, n_fluid):
    """Rows first to total of `ghosts`, a plane's ghosts of the fluid and of the rows before
    first (a polyline's ghosts, numbered from n_fluid on): a ghost of a ghost takes the
    fluid source of that one, and the two mirrors composed, R_plane R_polyline."""
    k = first + cuda.grid(1)
    if k >= total or ghosts.source[k] < n_fluid:
        return
    inner = ghosts.source[k] - n_fluid
    ghosts.source[k] = ghosts.source[inner]
    r = ghosts.reflection
    outer = (r[k, 0], r[k, 1], r[k, 2], r[k, 3])
    r[k, 0], r[k, 1], r[k, 2], r[k, 3] = composed(
        outer, (r[inner, 0], r[inner, 1], r[inner, 2], r[inner, 3])
    )


def compose(ghosts, first: int, total: int, n_fluid: int) -> None:
    """See _compose."""
    _compose[blocks(total - first), THREADS](ghosts, first, total, n_fluid)


@cuda.jit(cache=True)
def _reflect(y, walls, max_depth, reflected, deep_wall):
    """`reflect_at_polylines` for particle i: reflected[i] = 1 where it was put back,
    deep_wall[i] = the wall it is behind by more than max_depth (then left there), or -1."""
    i = cuda.grid(1)
    if i >= y.shape[0]:
        return
    reflected[i] = 0
    deep_wall[i] = -1
    px, py = y[i, X], y[i, Y]
    feature, s, qx, qy, d = nearest_feature(walls, px, py)
    n_s = walls.segment.shape[0]
    if feature < 0 or (feature >= n_s and not is_corner(walls, feature - n_s)):
        return
    if (px - qx) * walls.normal[s, 0] + (py - qy) * walls.normal[s, 1] >= 0.0:
        return
    if d > max_depth:
        deep_wall[i] = walls.wall[s]
        return
    if d == 0.0:
        return
    wu, wv, _, _ = wall_motion_at(walls, s, qx, qy)
    y[i, X], y[i, Y], y[i, U], y[i, V] = reflected_back(px, py, y[i, U], y[i, V], qx, qy, d, wu, wv)
    reflected[i] = 1


def reflect(y, walls, max_depth: float, reflected, deep_wall) -> None:
    """Put the particles of the device state y back across the device polyline `walls`
    (see _reflect)."""
    _reflect[blocks(y.shape[0]), THREADS](y, walls, max_depth, reflected, deep_wall)
