"""Slip walls along polylines (a beach, a step, a submerged breakwater, a flap) by ghost
particles, as the paper's walls are (section 3.1, `josephine.boundaries.ghosts` for planes),
on finite segments joined at corners.

**The mirror rule.** A ghost at a point g of the solid takes the state of the fluid point
mirrored across the wall's tangent at g's nearest wall point q (the local tangent-plane
mirror, Vela Vela et al. 2019; each fixed ghost of Marrone et al. 2011 takes its values
there):

    q inside segment s:      x = g + 2 d n_s        (mirrored across the segment's line)
    q a corner (a vertex
    joining two segments):   x = 2 q - g            (mirrored through the corner)

Built from the fluid side: each fluid particle x within the cut-off of a segment (its foot on
the segment) or of a corner gives the candidate ghosts x - 2 d n_s and 2 q - x, and a
candidate is kept only if its own nearest wall feature (segment inside or corner) is the one
that made it. Each point of the solid near the wall is then the image of exactly one point of
the fluid by a reflection, which keeps areas, so the ghosts fill the solid at the fluid's
spacing, once:

- a straight segment: the planar mirror;
- a concave corner (the fluid's angle alpha below 180 degrees: a bed meeting a wall, the toe
  of a slope): the solid's 360 - alpha degrees are the two slabs behind the segments,
  mirrored across them, and the wedge between the two outward normals (180 - alpha),
  mirrored through the corner. At 90 degrees this is the planar walls' corner rule (the
  double mirror across two perpendicular planes is the mirror through their corner). The
  slabs' images must lie in the fluid: corners sharper than 90 degrees would leave gaps and
  are refused in system/particleDict. From 135 degrees on (BLENDED_FROM: a beach's toe, a
  1:2 slope's) the two segments' images are blended instead over a band reaching 45
  degrees past each normal, sharing their sources' mass by a partition of unity
  (`concave_share`), with no point image: there the nearest-point rule's images jump as
  particles cross a normal, however flat the corner;
- a convex corner (alpha above 180 degrees: the top of a step, the crest of a breakwater):
  each segment's mirror image covers the solid's wedge from its own side up to its normal
  at the corner, and where the two images overlap their ghosts share their sources' mass by
  a partition of unity (`convex_share`), so that the wedge is filled once and a ghost
  crossing it fades from one image into the other. The split at the bisector that the
  nearest-point rule alone gives fills it once too, but there ghosts of different sources
  appear and vanish as particles move (a still tank over a step then starts to move within
  a few hundred steps). The fluid in the corner's own wedge (between the two inward
  normals, past both segments' ends) is mirrored through the corner, x -> 2 q - x, as
  some ghost-particle codes do at convex corners: its image lands in the band between
  the two outward normals, where the segments' images overlap, and takes a third share of
  the partition of unity there (`wedge_weights`), so that a particle in that wedge has an
  image of its own (without one, a still tank over a step grew exponentially from such a
  particle: 42 % of sqrt(gH) over 1e4 steps, 22 % with it). Mirroring every particle
  across the lines of all the segments near it instead would put ghosts in the fluid and
  fill the solid wedge two or three times over.

A segment's ghost keeps the tangential velocity of its source and reflects the normal
velocity relative to the wall's rigid-body velocity at q; a corner's ghost reverses the
velocity relative to the wall, as the image through the corner moves (so that the density
flux sees the ghost move as it does). The ghost's density carries the hydrostatic increment
over the mirror distance with the wall's acceleration at q, as for planes.

A polyline's two end vertices mirror nothing: each end must lie on another wall (a plane) or
out of the water. Where a polyline meets a plane, the plane mirrors the polyline's ghosts as
it mirrors the fluid (`ghosts_with_polylines`): the planar corner rule, exact where they meet
at right angles.

**Known limits** (README, "Walls"; tests/stability/test_still_bathymetry.py). Still water
over a step holds the flat tank's bounds for 2000 steps, then a slow instability still grows
at the convex corner (22 % of sqrt(gH) by 1e4 steps): there a ghost's share depends on where
it lies, so the forces between a particle and the image of another are no longer the
mirror pairs of a plane, which keep the mirrored system conservative (a 1:20 ramp's convex
top, 183 degrees, too). Along a slope the lattice of josephineParticles stairs down the
wall and leaves particles a fraction of dx from it, which the first steps throw about (as
beside an infinite inclined plane): `packing {}` (josephine.particles.packing) moves them
off the wall and fits the start to the ghosts. Such particles also pair with their own
images, the Gaussian's gradient vanishing at r -> 0. At a blended
concave corner a particle within a spacing of the corner loses the share of its image
across the farther segment as it approaches the nearer one, so that its own images stop
pushing it off the wall and it is drawn in (the breakwater's 1:2 toes). A boundary that
keeps the pairs symmetric at convex corners, and one that keeps a particle's own images
repelling it at blended corners, are what is missing.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from josephine.boundaries.ghosts import (
    Ghosts,
    Walls,
    make_ghosts,
    reflection_across,
    wall_distances,
)
from josephine.geometry.polygons import fluid_angle
from josephine.particles.state import N_STATE, RHO, U, V, X, Y
from josephine.physics.eos import sound_speed

# The column of a ghost's share of its source's mass, after the state's (x, y, u, v, rho).
SHARE = N_STATE
# and the mirror's linear part R, row-major (Ghosts.reflection), in the next four columns
R00 = N_STATE + 1
N_CANDIDATE = N_STATE + 5

# Two distances to the wall closer than this fraction of the walls' extent are equal: the
# wall feature with the lower index is then the nearest, the same one whichever of two
# candidates (on a bisector, from two sources) asks.
TIE = 1e-9

# Concave corners this wide or wider (the fluid's angle: a beach's toe, 177 degrees; a 1:2
# slope's, 153) blend the two segments' images (`concave_share`); narrower ones keep the
# nearest-point rule with the corner's point image, the planar corner rule at 90 degrees.
BLENDED_FROM = 0.75 * math.pi
# How far the blend reaches past each segment's normal at the corner (rad).
BLEND_REACH = 0.25 * math.pi


class Polylines(NamedTuple):
    """The polyline walls at one instant (all of them, one record).

    vertex (n_v, 2) m; segment (n_s, 2): its start and end vertex; normal (n_s, 2): unit,
    into the fluid; joins (n_v, 2): the segments ending and starting at each vertex (-1 at a
    polyline's end); wall (n_s,): the segment's wall, an index of `Scene.wall_names`; the
    segment's rigid-body motion, turning about `centre` (n_s, 2) m: `velocity` and
    `acceleration` (n_s, 2) of the point at the centre (m/s, m/s^2) and `spin` (n_s, 2), the
    angular velocity and acceleration (rad/s, rad/s^2, counter-clockwise); angle (n_v,): the
    fluid's angle at each corner (rad, 0 to 2 pi; -1 at a polyline's end), which the walls'
    rigid motions keep; tie: distances closer than this are equal (m).
    """

    vertex: np.ndarray
    segment: np.ndarray
    normal: np.ndarray
    joins: np.ndarray
    wall: np.ndarray
    centre: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    spin: np.ndarray
    angle: np.ndarray
    tie: float


def static_polylines(lines, first_wall: int) -> Polylines:
    """Polylines at rest from `lines`, each a ((x, y), ...) of its vertices in order and its
    fluid side ("left" or "right" of that order); their walls are numbered from
    `first_wall` on."""
    vertex, segment, normal, joins, wall, angle = [], [], [], [], [], []
    for w, (points, side) in enumerate(lines):
        pts = np.asarray(points, dtype=float)
        first = len(vertex)
        turn = 1.0 if side == "left" else -1.0  # the tangent turned +90 degrees is "left"
        for k in range(len(pts)):
            vertex.append(pts[k])
            corner = 0 < k < len(pts) - 1
            angle.append(
                fluid_angle(pts[k - 1] - pts[k], pts[k + 1] - pts[k], side) if corner else -1.0
            )
            joins.append(
                [len(segment) - 1 if k > 0 else -1, len(segment) if k < len(pts) - 1 else -1]
            )
            if k == len(pts) - 1:
                break
            tx, ty = (pts[k + 1] - pts[k]) / np.hypot(*(pts[k + 1] - pts[k]))
            segment.append([first + k, first + k + 1])
            normal.append([-turn * ty, turn * tx])
            wall.append(first_wall + w)
    vertex = np.asarray(vertex).reshape(-1, 2)
    n_s = len(segment)
    extent = float(np.ptp(vertex, axis=0).max()) if len(vertex) else 1.0
    return Polylines(
        vertex=vertex,
        segment=np.asarray(segment, dtype=np.int64).reshape(n_s, 2),
        normal=np.asarray(normal, dtype=float).reshape(n_s, 2),
        joins=np.asarray(joins, dtype=np.int64).reshape(-1, 2),
        wall=np.asarray(wall, dtype=np.int64),
        centre=np.zeros((n_s, 2)),
        velocity=np.zeros((n_s, 2)),
        acceleration=np.zeros((n_s, 2)),
        spin=np.zeros((n_s, 2)),
        angle=np.asarray(angle, dtype=float),
        tie=TIE * max(extent, 1e-300),
    )


# The mirror rule's arithmetic is in functions of scalars (`along`, `nearer_feature`,
# `rigid_motion`, `mirrored_state`, `turns_away`, `wedge_share`, `point_share`, `band_share`,
# `in_front`, `reflected_back`), which the device's kernels share
# (`josephine.backends.cuda.polylines`: under numba's simulator an njit function called from
# a kernel takes no device array); the functions of the walls' arrays below loop over them.
@njit(inline="always", cache=True)
def along(tie, ex, ey, rx, ry):
    """(t, end): how far along the segment e the foot of r lies (0 to 1 on it), and how
    close to an end (in t) counts as the end: within `tie` of it. A point over a segment's
    end (a lattice point above a corner, to round-off) is then the corner's, whether it
    asks as a source or as a ghost."""
    length2 = ex * ex + ey * ey
    return (rx * ex + ry * ey) / length2, tie / math.sqrt(length2)


@njit(inline="always", cache=True)
def nearer_feature(tie, n_s, k, a, b, ax, ay, ex, ey, px, py, nearest):
    """`nearest` = (distance, feature, segment, qx, qy) so far (`nearest_feature`), or the
    nearest feature of segment k (from vertex a at (ax, ay) to vertex b, along e) to
    (px, py) where it is nearer: by more than `tie`, or as near with a lower feature."""
    best, feature = nearest[0], nearest[1]
    t, end = along(tie, ex, ey, px - ax, py - ay)
    if t <= end:
        f, cx, cy = n_s + a, ax, ay
    elif t >= 1.0 - end:
        f, cx, cy = n_s + b, ax + ex, ay + ey
    else:
        f, cx, cy = k, ax + t * ex, ay + t * ey
    d = math.sqrt((px - cx) ** 2 + (py - cy) ** 2)
    if d < best - tie or (d <= best + tie and f < feature):
        return d, f, k, cx, cy
    return nearest


@njit(inline="always", cache=True)
def nearest_feature(walls, px, py, only_wall):
    """The wall feature nearest to (px, py), among the segments of wall `only_wall` (all
    walls when -1): (feature, s, qx, qy, distance). feature is s < n_s for the inside of
    segment s, n_s + v for vertex v (found on its segment s); q is the nearest wall point."""
    n_s = walls.segment.shape[0]
    nearest = (math.inf, -1, -1, 0.0, 0.0)
    for k in range(n_s):
        if only_wall >= 0 and walls.wall[k] != only_wall:
            continue
        a = walls.segment[k, 0]
        b = walls.segment[k, 1]
        ax, ay = walls.vertex[a, 0], walls.vertex[a, 1]
        ex, ey = walls.vertex[b, 0] - ax, walls.vertex[b, 1] - ay
        nearest = nearer_feature(walls.tie, n_s, k, a, b, ax, ay, ex, ey, px, py, nearest)
    best, feature, seg, qx, qy = nearest
    return feature, seg, qx, qy, best


@njit(inline="always", cache=True)
def is_corner(walls, v):
    return walls.joins[v, 0] >= 0 and walls.joins[v, 1] >= 0


@njit(inline="always", cache=True)
def wall_motion_at(walls, s, qx, qy):
    """Velocity and acceleration (m/s, m/s^2) of segment s's wall at the point q: the
    rigid-body motion v_c + w x r, a_c + dw/dt x r - w^2 r, r = q - centre."""
    c, v, a, spin = walls.centre, walls.velocity, walls.acceleration, walls.spin
    return rigid_motion(
        c[s, 0], c[s, 1], v[s, 0], v[s, 1], a[s, 0], a[s, 1], spin[s, 0], spin[s, 1], qx, qy
    )


@njit(inline="always", cache=True)
def rigid_motion(cx, cy, vx, vy, ax, ay, w, dw, qx, qy):
    """`wall_motion_at` of a segment turning about (cx, cy), that point moving with velocity
    v and acceleration a, at angular velocity w and acceleration dw."""
    rx = qx - cx
    ry = qy - cy
    return vx - w * ry, vy + w * rx, ax - dw * ry - w * w * rx, ay + dw * rx - w * w * ry


@njit(inline="always", cache=True)
def _ghost_of(walls, eos, gravity, corner, s, qx, qy, nx, ny, px, py, pu, pv, prho):
    """The ghost of the particle (p, u, rho) mirrored across the tangent of unit normal n at
    the wall point q of segment s: x, y, u, v, rho. A segment's ghost reflects the velocity
    relative to the wall across the tangent (slip); a corner's reverses it, as the image of
    its source through the corner moves (at a right-angled corner, the planar walls' double
    mirror)."""
    wu, wv, wax, way = wall_motion_at(walls, s, qx, qy)
    g_x, g_y = gravity[0], gravity[1]
    return mirrored_state(
        eos, g_x, g_y, corner, wu, wv, wax, way, qx, qy, nx, ny, px, py, pu, pv, prho
    )


@njit(inline="always", cache=True)
def mirrored_state(eos, g_x, g_y, corner, wu, wv, wax, way, qx, qy, nx, ny, px, py, pu, pv, prho):
    """`_ghost_of` with the wall's velocity (wu, wv) and acceleration (wax, way) at q and
    gravity (g_x, g_y) (m/s^2)."""
    d = (px - qx) * nx + (py - qy) * ny
    gx_ = px - 2.0 * d * nx
    gy_ = py - 2.0 * d * ny
    if corner:
        gu, gv = 2.0 * wu - pu, 2.0 * wv - pv
    else:
        un = (pu - wu) * nx + (pv - wv) * ny
        gu, gv = pu - 2.0 * un * nx, pv - 2.0 * un * ny
    c = sound_speed(eos, prho)
    grho = prho + prho / (c * c) * ((g_x - wax) * (gx_ - px) + (g_y - way) * (gy_ - py))
    return gx_, gy_, gu, gv, grho


@njit(inline="always", cache=True)
def is_convex(walls, v):
    """Whether corner v turns away from the fluid (the fluid's angle above 180 degrees)."""
    before, after = walls.joins[v, 0], walls.joins[v, 1]
    a, b = walls.segment[after, 0], walls.segment[after, 1]
    ex = walls.vertex[b, 0] - walls.vertex[a, 0]
    ey = walls.vertex[b, 1] - walls.vertex[a, 1]
    return turns_away(ex, ey, walls.normal[before, 0], walls.normal[before, 1])


@njit(inline="always", cache=True)
def turns_away(ex, ey, nx, ny):
    """Whether the segment after a corner (along e) turns away from the fluid of the one
    before (its normal n): the corner is convex."""
    return ex * nx + ey * ny < 0.0


@njit(inline="always", cache=True)
def _angle(ax, ay, bx, by):
    """The angle (rad, 0 to pi) between the vectors a and b."""
    return math.atan2(abs(ax * by - ay * bx), ax * bx + ay * by)


@njit(inline="always", cache=True)
def convex_share(walls, k, gx, gy, cutoff):
    """The share of segment k's ghost at g in the solid wedge of a convex corner at one of
    k's ends (-1 where g lies in no such wedge): w_k = psi_k / (psi_k + psi_o) of a partition
    of unity between the mirror images of k and of the other segment o there, with

        psi = c(phi) (1 - d / cutoff)^2   (0 beyond the cut-off),

    d the distance of g to the segment's line and c the segment's angular weight: each
    segment's image covers the wedge from its own side up to its normal at the corner, and
    where the two images overlap c falls from 1 to 0 as a half cosine of the angle phi from
    the segment (c_k + c_o = 1). A ghost crossing the wedge so fades out of one image into
    the other, never appearing or vanishing at once, and psi_o vanishes where o's image has
    no ghost (beyond the cut-off), so that the shares add up to one wherever a fluid particle
    can see the wedge."""
    for e in range(2):
        v = walls.segment[k, e]
        if not is_corner(walls, v) or not is_convex(walls, v):
            continue
        other = walls.joins[v, 1] if e == 1 else walls.joins[v, 0]
        qx, qy = walls.vertex[v, 0], walls.vertex[v, 1]
        far = walls.segment[k, 1 - e]  # along k, away from the corner
        kx, ky = walls.vertex[far, 0] - qx, walls.vertex[far, 1] - qy
        ox = walls.vertex[walls.segment[other, e], 0] - qx  # along the other segment
        oy = walls.vertex[walls.segment[other, e], 1] - qy
        n_k, n_o = walls.normal[k], walls.normal[other]
        share = wedge_share(qx, qy, kx, ky, ox, oy, n_k[0], n_k[1], n_o[0], n_o[1], gx, gy, cutoff)
        if share >= 0.0:
            return share
    return -1.0


@njit(inline="always", cache=True)
def wedge_share(qx, qy, kx, ky, ox, oy, nkx, nky, nox, noy, gx, gy, cutoff):
    """`convex_share` at the convex corner q between segment k (along k from q, normal n_k)
    and the other segment o (along o, normal n_o): -1 where g is outside their wedge or
    o's image there."""
    psi_k, psi_o, psi_c = wedge_weights(qx, qy, kx, ky, ox, oy, nkx, nky, nox, noy, gx, gy, cutoff)
    if psi_k < 0.0:
        return -1.0
    if psi_k == 0.0:
        return 0.0
    return psi_k / (psi_k + psi_o + psi_c)


@njit(inline="always", cache=True)
def point_share(qx, qy, kx, ky, ox, oy, nkx, nky, nox, noy, gx, gy, cutoff):
    """The share of the point image g = 2 q - x through the convex corner q (`wedge_weights`)
    of a particle x in the corner's own wedge; 0 where g lies outside the solid's wedge."""
    psi_k, psi_o, psi_c = wedge_weights(qx, qy, kx, ky, ox, oy, nkx, nky, nox, noy, gx, gy, cutoff)
    if psi_k < 0.0 or psi_c == 0.0:
        return 0.0
    return psi_c / (psi_k + psi_o + psi_c)


@njit(inline="always", cache=True)
def wedge_weights(qx, qy, kx, ky, ox, oy, nkx, nky, nox, noy, gx, gy, cutoff):
    """The partition of unity's weights (psi_k, psi_o, psi_c) at g in the solid wedge of the
    convex corner q between segment k and the other o (`convex_share`), psi_k = -1 where g
    is outside the wedge or beyond o's reach:

        psi_k = c_k (1 - d_k / cutoff)^2,  psi_o = c_o (1 - d_o / cutoff)^2,
        psi_c = c_c (1 - |g - q| / cutoff)^2   (0 beyond the cut-off),

    u = (phi - lo) / (hi - lo) the angle from k's side across the band [lo, hi] where the
    images overlap (both segments' and the corner's point image of the fluid between the two
    inward normals), c_k = (1 - c_c) cos^2(pi u / 2), c_o = (1 - c_c) sin^2(pi u / 2) and
    the point image's angular weight c_c = sin^2(pi u) (hi - lo) / (pi / 2): whole at a
    right angle, whose three images land on the same lattice; in proportion to the band
    otherwise, which a lattice samples coarsely (at the breakwater's 207 degree crest,
    the band 27 degrees wide, a whole c_c gave a kernel sum of 0.948 at the particle
    beside the corner, against 0.972 so and 0.982 without the point image)."""
    rx, ry = gx - qx, gy - qy
    d_k = -(rx * nkx + ry * nky)
    d_o = -(rx * nox + ry * noy)
    if d_k <= 0.0 or d_o <= 0.0 or d_o >= cutoff:  # outside the wedge, or o's image
        return -1.0, 0.0, 0.0
    wedge = _angle(kx, ky, ox, oy)
    phi = _angle(kx, ky, rx, ry)
    lo = max(0.0, wedge - 0.5 * math.pi)
    hi = min(0.5 * math.pi, wedge)
    u = min(1.0, max(0.0, (phi - lo) / (hi - lo)))
    c_c = math.sin(math.pi * u) ** 2 * (hi - lo) / (0.5 * math.pi)
    c_k = (1.0 - c_c) * math.cos(0.5 * math.pi * u) ** 2
    r = math.sqrt(rx * rx + ry * ry)
    return (
        c_k * max(0.0, 1.0 - d_k / cutoff) ** 2,
        (1.0 - c_c - c_k) * max(0.0, 1.0 - d_o / cutoff) ** 2,
        c_c * max(0.0, 1.0 - r / cutoff) ** 2,
    )


@njit(inline="always", cache=True)
def corner_point_share(walls, v, px, py, cutoff):
    """The share of the point image 2 q - x through convex corner v (at q) of the particle x
    (`point_share`), 0 unless x lies in the corner's own wedge, past both segments' ends."""
    k, o = walls.joins[v, 0], walls.joins[v, 1]
    qx, qy = walls.vertex[v, 0], walls.vertex[v, 1]
    kx = walls.vertex[walls.segment[k, 0], 0] - qx  # along k, away from the corner
    ky = walls.vertex[walls.segment[k, 0], 1] - qy
    ox = walls.vertex[walls.segment[o, 1], 0] - qx  # along o, away from the corner
    oy = walls.vertex[walls.segment[o, 1], 1] - qy
    rx, ry = px - qx, py - qy
    if rx * kx + ry * ky >= 0.0 or rx * ox + ry * oy >= 0.0:
        return 0.0
    n_k, n_o = walls.normal[k], walls.normal[o]
    gx, gy = qx - rx, qy - ry
    return point_share(qx, qy, kx, ky, ox, oy, n_k[0], n_k[1], n_o[0], n_o[1], gx, gy, cutoff)


@njit(inline="always", cache=True)
def is_blended(walls, v):
    """Whether v is a concave corner of BLENDED_FROM or wider (`concave_share`)."""
    return is_corner(walls, v) and not is_convex(walls, v) and walls.angle[v] >= BLENDED_FROM


@njit(inline="always", cache=True)
def concave_share(walls, k, gx, gy, cutoff):
    """The share of segment k's ghost at g in the blend of a wide concave corner v at one of
    k's ends (`is_blended`; -1 where g lies in no such band): w_k = psi_k / (psi_k + psi_o)
    between the mirror images of k and of the other segment o, with `convex_share`'s

        psi = c(phi) (1 - d / cutoff)^2   (0 beyond the cut-off or in front of the line),

    phi the angle of g about v from k's side through the solid (of angle S = 2 pi - alpha,
    alpha the fluid's), c falling from 1 to 0 as a half cosine over the band
    [lo, S - lo], lo = max(S - alpha, pi/2 - BLEND_REACH): the band reaches BLEND_REACH past
    each segment's normal at v, within the angles where both images exist (k's for
    phi < alpha). Below lo the ghost is k's alone (-1: the nearest-point rule), above
    S - lo the other's (0).

    Why: with the nearest-point rule a particle crossing a segment's normal at a concave
    corner gains or loses an image about one spacing away at once, however flat the corner
    (the corner's point image fills only the wedge between the normals). A still tank over
    a 0.6 degree kink so reached 19 % of sqrt(gH) at the kink within 120 steps, where a
    straight bed of two collinear segments stays still: the same jump of images that
    `convex_share` removes at convex corners. As alpha -> pi the two images coincide and
    the blend is the straight wall's mirror."""
    for e in range(2):
        v = walls.segment[k, e]
        if not is_blended(walls, v):
            continue
        other = walls.joins[v, 1] if e == 1 else walls.joins[v, 0]
        qx, qy = walls.vertex[v, 0], walls.vertex[v, 1]
        far = walls.segment[k, 1 - e]  # along k, away from the corner
        kx, ky = walls.vertex[far, 0] - qx, walls.vertex[far, 1] - qy
        n_k, n_o = walls.normal[k], walls.normal[other]
        alpha = walls.angle[v]
        share = band_share(qx, qy, kx, ky, n_k[0], n_k[1], n_o[0], n_o[1], alpha, gx, gy, cutoff)
        if share >= 0.0:
            return share
    return -1.0


@njit(inline="always", cache=True)
def band_share(qx, qy, kx, ky, nkx, nky, nox, noy, alpha, gx, gy, cutoff):
    """`concave_share` at the concave corner q of fluid angle alpha between segment k (along
    k from q, normal n_k) and the other (normal n_o): -1 where g is in front of k's line or
    below the band, 0 above it."""
    rx, ry = gx - qx, gy - qy
    d_k = -(rx * nkx + ry * nky)
    if d_k <= 0.0:  # in front of k's line
        return -1.0
    phi = math.atan2(d_k * math.sqrt(kx * kx + ky * ky), rx * kx + ry * ky)
    solid = 2.0 * math.pi - alpha
    lo = max(solid - alpha, 0.5 * math.pi - BLEND_REACH)
    hi = solid - lo
    if phi < lo:
        return -1.0
    if phi >= hi:
        return 0.0
    c_k = 0.5 + 0.5 * math.cos(math.pi * (phi - lo) / (hi - lo))
    d_o = -(rx * nox + ry * noy)
    psi_k = c_k * max(0.0, 1.0 - d_k / cutoff) ** 2
    psi_o = (1.0 - c_k) * max(0.0, 1.0 - d_o / cutoff) ** 2 if d_o > 0.0 else 0.0
    if psi_k == 0.0:
        return 0.0
    return psi_k / (psi_k + psi_o)


@njit(inline="always", cache=True)
def in_front(tie, ax, ay, ex, ey, nx, ny, px, py, cutoff, open_start, open_end):
    """(d, beyond): the distance d of (px, py) to the line of the segment from (ax, ay) along
    e (unit normal n) where the point is in front of it within the cut-off, its foot inside
    the segment (not within `tie` of an end) or past an end that is open (`open_start`,
    `open_end`: a blended concave corner's, whose band the segment's image enters), and
    whether the foot is past an end; d = -1 elsewhere."""
    t, end = along(tie, ex, ey, px - ax, py - ay)
    d = (px - ax) * nx + (py - ay) * ny
    before, after = t <= end, t >= 1.0 - end
    if d <= 0.0 or d >= cutoff or (before and not open_start) or (after and not open_end):
        return -1.0, False
    return d, before or after


@njit(inline="always", cache=True)
def _candidates(walls, cutoff, px, py, out, eos, gravity, pu, pv, prho, write):
    """The ghosts of the particle at (px, py) that the mirror rule keeps; with `write`, their
    states, mass shares and mirrors go into the rows of `out` (k, 10: x, y, u, v, rho, share,
    R row-major) from row 0. Returns how many."""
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
            if beyond or nearest_feature(walls, gx_, gy_, -1)[0] != k:
                continue
            share = 1.0
        elif share == 0.0:
            continue
        if write:
            qx, qy = px - d * nx, py - d * ny
            out[kept, X], out[kept, Y], out[kept, U], out[kept, V], out[kept, RHO] = _ghost_of(
                walls, eos, gravity, False, k, qx, qy, nx, ny, px, py, pu, pv, prho
            )
            out[kept, SHARE] = share
            r = reflection_across(nx, ny)  # across the tangent
            out[kept, R00], out[kept, R00 + 1], out[kept, R00 + 2], out[kept, R00 + 3] = r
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
            feature, s, _, _, _ = nearest_feature(walls, 2.0 * qx - px, 2.0 * qy - py, -1)
            if feature != n_s + v:
                continue
        if write:
            nx, ny = (px - qx) / r, (py - qy) / r
            out[kept, X], out[kept, Y], out[kept, U], out[kept, V], out[kept, RHO] = _ghost_of(
                walls, eos, gravity, True, s, qx, qy, nx, ny, px, py, pu, pv, prho
            )
            out[kept, SHARE] = share
            out[kept, R00] = -1.0  # through the corner: -I
            out[kept, R00 + 1] = 0.0
            out[kept, R00 + 2] = 0.0
            out[kept, R00 + 3] = -1.0
        kept += 1
    return kept


@njit(parallel=True, cache=True)
def polyline_ghosts(y, m, walls, cutoff, eos, gravity):
    """Ghosts of the fluid state `y` (N, 5) with masses `m` across the polyline `walls`, by
    the mirror rule of this module (a ghost in a convex corner's blend has its share of its
    source's mass). `eos` gives the sound speed of the hydrostatic increment, `gravity` is
    the gravity vector (m/s^2)."""
    n = y.shape[0]
    counts = np.zeros(n + 1, dtype=np.int64)
    none = np.empty((0, N_CANDIDATE))
    for i in prange(n):
        counts[i + 1] = _candidates(
            walls, cutoff, y[i, X], y[i, Y], none, eos, gravity, 0.0, 0.0, 1.0, False
        )
    offsets = np.cumsum(counts)
    total = offsets[n]
    state = np.empty((total, N_CANDIDATE))
    source = np.empty(total, dtype=np.int64)
    for i in prange(n):
        k0, k1 = offsets[i], offsets[i + 1]
        if k0 == k1:
            continue
        _candidates(
            walls,
            cutoff,
            y[i, X],
            y[i, Y],
            state[k0:k1],
            eos,
            gravity,
            y[i, U],
            y[i, V],
            y[i, RHO],
            True,
        )
        source[k0:k1] = i
    gm = state[:, SHARE] * m[source]
    return Ghosts(
        state[:, X : Y + 1].copy(),
        state[:, U : V + 1].copy(),
        state[:, RHO].copy(),
        gm,
        source,
        state[:, R00 : R00 + 4].copy(),
    )


def wall_ghosts(y, m, planes: Walls, walls: Polylines | None, cutoff, eos, gravity) -> Ghosts:
    """The ghosts of the fluid state `y` for the plane walls and the polylines (None: the
    planes alone, `make_ghosts`, and no polyline code runs)."""
    if walls is None:
        return make_ghosts(y, m, planes, cutoff, eos, gravity)
    return ghosts_with_polylines(y, m, planes, walls, cutoff, eos, gravity)


def ghosts_with_polylines(y, m, planes: Walls, walls: Polylines, cutoff, eos, gravity) -> Ghosts:
    """The ghosts of the fluid state `y` for polyline `walls` and plane walls `planes`
    together: the polylines' ghosts, then the planes' ghosts of the fluid and of the
    polylines' ghosts (where a polyline meets a plane, the corner beyond both)."""
    first = polyline_ghosts(y, m, walls, cutoff, eos, gravity)
    if not len(planes.point):
        return first
    n = len(y)
    mirrored = np.empty((n + len(first.m), N_STATE))
    mirrored[:n] = y[:, :N_STATE]
    mirrored[n:, X : Y + 1] = first.x
    mirrored[n:, U : V + 1] = first.u
    mirrored[n:, RHO] = first.rho
    second = make_ghosts(mirrored, np.concatenate([m, first.m]), planes, cutoff, eos, gravity)
    of_ghost = second.source >= n
    source = second.source.copy()
    source[of_ghost] = first.source[second.source[of_ghost] - n]
    # a plane's ghost of a polyline's ghost: the two mirrors composed, R_plane R_polyline
    reflection = second.reflection.copy()
    outer = second.reflection[of_ghost].reshape(-1, 2, 2)
    inner = first.reflection[second.source[of_ghost] - n].reshape(-1, 2, 2)
    reflection[of_ghost] = (outer @ inner).reshape(-1, 4)
    return Ghosts(
        np.concatenate([first.x, second.x]),
        np.concatenate([first.u, second.u]),
        np.concatenate([first.rho, second.rho]),
        np.concatenate([first.m, second.m]),
        np.concatenate([first.source, source]),
        np.concatenate([first.reflection, reflection]),
    )


@njit(inline="always", cache=True)
def reflected_back(px, py, pu, pv, qx, qy, d, wu, wv):
    """The particle at (px, py), a distance d behind the wall point q (the wall moving there
    with (wu, wv)), mirrored back through q, its normal velocity relative to the wall
    reversed if it points out of the fluid: its x, y, u, v."""
    nx, ny = (qx - px) / d, (qy - py) / d  # into the fluid
    un = (pu - wu) * nx + (pv - wv) * ny
    if un < 0.0:
        pu -= 2.0 * un * nx
        pv -= 2.0 * un * ny
    return 2.0 * qx - px, 2.0 * qy - py, pu, pv


@njit(cache=True)
def reflect_at_polylines(y, walls, max_depth):
    """The reflection safeguard of `ghosts.reflect_at_walls` on polylines: a particle found
    behind a segment or a corner (its nearest wall point) by less than `max_depth` is
    mirrored back as a ghost would be, its normal velocity relative to the wall reversed if
    it points out of the fluid. Past a polyline's ends nothing is behind.

    Returns (number reflected, index of a particle deeper than max_depth or -1, its wall)."""
    n_s = walls.segment.shape[0]
    reflected = 0
    for i in range(y.shape[0]):
        px, py = y[i, X], y[i, Y]
        feature, s, qx, qy, d = nearest_feature(walls, px, py, -1)
        if feature < 0 or (feature >= n_s and not is_corner(walls, feature - n_s)):
            continue
        if (px - qx) * walls.normal[s, 0] + (py - qy) * walls.normal[s, 1] >= 0.0:
            continue
        if d > max_depth:
            return reflected, i, walls.wall[s]
        if d == 0.0:
            continue
        wu, wv, _, _ = wall_motion_at(walls, s, qx, qy)
        y[i, X], y[i, Y], y[i, U], y[i, V] = reflected_back(
            px, py, y[i, U], y[i, V], qx, qy, d, wu, wv
        )
        reflected += 1
    return reflected, -1, -1


@njit(parallel=True, cache=True)
def polyline_distances(walls, xy, ids):
    """Signed distance (m) of each point of `xy` (N, 2) to each wall of `ids` (an index of
    `Polylines.wall` each): (N, len(ids)), negative behind the wall, positive in front of it
    or past its ends (where the nearest point is an end vertex)."""
    n_s = walls.segment.shape[0]
    out = np.empty((xy.shape[0], len(ids)))
    for i in prange(xy.shape[0]):
        px, py = xy[i, 0], xy[i, 1]
        for c in range(len(ids)):
            feature, s, qx, qy, d = nearest_feature(walls, px, py, ids[c])
            behind = (px - qx) * walls.normal[s, 0] + (py - qy) * walls.normal[s, 1] < 0.0
            if feature >= n_s and not is_corner(walls, feature - n_s):
                behind = False
            out[i, c] = -d if behind else d
    return out


def distances_to_walls(xy: np.ndarray, planes: Walls, lines: Polylines | None) -> np.ndarray:
    """Signed distance (m) of each point of `xy` (N, >= 2: x, y first) to the plane walls,
    then to each polyline wall (`polyline_distances`), negative behind: (N, walls)."""
    d = wall_distances(xy, planes)
    if lines is None:
        return d
    points = np.ascontiguousarray(xy[:, :2], dtype=float)
    return np.hstack([d, polyline_distances(lines, points, np.unique(lines.wall))])
