"""The mirror rule of polyline walls (josephine.boundaries.polylines): a straight polyline is
the plane, a right-angled corner the planar corner rule, the ghosts fill the solid once at
convex and concave corners, the ghosts' velocity and density, the reflection safeguard and
the signed distances; and the flap turning about its hinge (josephine.boundaries.flap)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from josephine.boundaries.flap import flap_motion
from josephine.boundaries.ghosts import make_ghosts
from josephine.boundaries.polylines import (
    concave_share,
    convex_share,
    corner_point_share,
    ghosts_with_polylines,
    nearest_feature,
    polyline_distances,
    polyline_ghosts,
    reflect_at_polylines,
    static_polylines,
    wall_motion_at,
)
from josephine.case.settings import FlapSettings
from josephine.kernels.gaussian import gaussian_kernel
from josephine.particles.generate import inside_polygon
from josephine.particles.state import N_STATE, RHO, U, V, X, Y
from josephine.physics.eos import sound_speed, tait_eos
from josephine.simulation.scene import static_walls

DX = 0.01
EOS = tait_eos(1000.0, 20.0)
GRAVITY = np.array([0.0, -9.81])
KERNEL = gaussian_kernel(1.33 * DX)
CUTOFF = KERNEL.cutoff


def lattice_state(outline, seed=0):
    """A lattice of spacing DX (cell centres) inside the polygon `outline`, with random
    velocities and densities near rho0: state (N, 5) and masses."""
    (x0, y0), (x1, y1) = np.min(outline, axis=0), np.max(outline, axis=0)
    xs, ys = np.meshgrid(np.arange(x0 + DX / 2, x1, DX), np.arange(y0 + DX / 2, y1, DX))
    xy = np.column_stack([xs.ravel(), ys.ravel()])
    xy = xy[inside_polygon(xy, np.asarray(outline, dtype=float))]
    rng = np.random.default_rng(seed)
    y = np.zeros((len(xy), 5))
    y[:, :2] = xy
    y[:, 2:4] = rng.normal(0.0, 0.1, (len(xy), 2))
    y[:, 4] = 1000.0 * (1.0 + 0.001 * rng.random(len(xy)))
    return y, y[:, 4] * DX * DX


def rows(ghosts) -> np.ndarray:
    """The ghosts as rows (x, y, u, v, rho, m), sorted, to compare two sets."""
    table = np.column_stack([ghosts.x, ghosts.u, ghosts.rho, ghosts.m])
    where = np.round(ghosts.x / 1e-9).astype(np.int64)  # positions alike to round-off
    return table[np.lexsort((where[:, 1], where[:, 0]))]


def shepard(y, ghosts, at) -> np.ndarray:
    """sum_j W_ij V_j over fluid and ghosts at the points `at` (without gravity, so that a
    ghost's volume is its share of its source's): 1 (to the lattice's own accuracy) where
    the neighbourhood is complete."""
    x = np.vstack([y[:, :2], ghosts.x])
    vol = np.concatenate([y[:, 4] * 0 + DX * DX, ghosts.m / ghosts.rho])
    r2 = ((at[:, None, :] - x[None]) ** 2).sum(axis=2)
    w = (np.exp(-r2 * KERNEL.inv_eps2) - KERNEL.tail) * KERNEL.inv_norm
    return (np.where(r2 < KERNEL.cutoff2, w, 0.0) * vol).sum(axis=1)


def test_straight_polyline_mirrors_as_the_plane():
    y, m = lattice_state([(0, 0), (0.6, 0), (0.6, 0.2), (0, 0.2)])
    lines = static_polylines([([(-0.1, 0.0), (0.7, 0.0)], "left")], 0)
    plane = static_walls([(0.0, 0.0)], [(0.0, 1.0)])
    mirrored = polyline_ghosts(y, m, lines, CUTOFF, EOS, GRAVITY)
    planar = make_ghosts(y, m, plane, CUTOFF, EOS, GRAVITY)
    assert len(planar.m) == 4 * 60  # four rows within the cut-off
    np.testing.assert_allclose(rows(mirrored), rows(planar), rtol=1e-13, atol=1e-15)


def test_right_angled_corner_is_the_planar_corner_rule():
    """Bed and wall as one polyline give the ghosts of two planes with the double mirror:
    the same positions, densities and (through the corner: reversed) velocities."""
    y, m = lattice_state([(0, 0), (0.3, 0), (0.3, 0.2), (0, 0.2)], seed=1)
    lines = static_polylines([([(0.0, 0.5), (0.0, 0.0), (0.5, 0.0)], "left")], 0)
    planes = static_walls([(0.0, 0.0), (0.0, 0.0)], [(1.0, 0.0), (0.0, 1.0)])
    mirrored = polyline_ghosts(y, m, lines, CUTOFF, EOS, GRAVITY)
    planar = make_ghosts(y, m, planes, CUTOFF, EOS, GRAVITY)
    # the planes also mirror twice the particles within the cut-off of both walls but not of
    # the corner, whose ghosts no particle sees (farther than the cut-off from the fluid)
    seen = np.hypot(*np.minimum(planar.x, 0.0).T) < CUTOFF
    assert (~seen).sum() == 3
    planar = type(planar)(*(field[seen] for field in planar))
    np.testing.assert_allclose(rows(mirrored), rows(planar), rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize(
    "bed",
    [
        [(0.0, 0.0), (0.3, 0.0), (0.3, 0.05), (0.6, 0.05)],  # step up
        [(0.0, 0.05), (0.3, 0.05), (0.3, 0.0), (0.6, 0.0)],  # step down
        [(0.0, 0.0), (0.2, 0.0), (0.2, 0.1), (0.4, 0.1), (0.4, 0.0), (0.6, 0.0)],  # a bar
    ],
    ids=["step-up", "step-down", "bar"],
)
def test_ghosts_fill_the_solid_once_at_right_angled_corners(bed):
    """On a lattice aligned with the bed every ghost lands on a lattice point of the solid:
    the kernel sum is exactly the bulk's at every particle near the bed, convex corners
    (shared between the two segments' images and the corner's point image) and concave
    ones alike. Mirroring each
    particle across every segment line within reach instead fills a convex corner's wedge
    twice (sums up to 1.27 here) and leaves ghosts in the fluid."""
    outline = [*bed, (0.6, 0.3), (0.0, 0.3)]
    y, m = lattice_state(outline)
    lines = static_polylines([(bed, "left")], 0)
    ghosts = polyline_ghosts(y, m, lines, CUTOFF, EOS, np.zeros(2))
    near = (np.abs(y[:, 0] - 0.3) < 0.25) & (y[:, 1] < 0.15)  # off the ends and the surface
    bulk = shepard(y, ghosts, np.array([[0.305, 0.255]]))[0]
    sums = shepard(y, ghosts, y[near, :2]) / bulk
    np.testing.assert_allclose(sums, 1.0, atol=1e-9)
    # and none in the fluid
    assert not inside_polygon(ghosts.x, np.asarray(outline)).any()


def test_fluid_past_a_convex_corner_has_its_point_image():
    """The particle diagonal to a step's convex corner q, past both segments' ends (no
    segment mirrors it), has the image 2 q - x through the corner: on the bisector of the
    solid's quadrant the point image's weight is whole (c_c = 1, `wedge_weights`), so the
    ghost has the source's whole mass, the velocity reversed and the mirror -I. A particle
    beside the vertical wall below the corner is mirrored across it and has no point
    image."""
    bed = [(0.0, 0.0), (0.3, 0.0), (0.3, 0.05), (0.6, 0.05)]
    lines = static_polylines([(bed, "left")], 0)
    y = np.zeros((2, N_STATE))
    y[:, X : Y + 1] = [(0.295, 0.055), (0.295, 0.045)]
    y[:, U : V + 1] = [(0.1, -0.2), (0.0, 0.0)]
    y[:, RHO] = 1000.0
    m = np.full(2, 0.1)
    ghosts = polyline_ghosts(y, m, lines, CUTOFF, EOS, np.zeros(2))
    mine = np.flatnonzero(ghosts.source == 0)
    assert len(mine) == 1
    np.testing.assert_allclose(ghosts.x[mine[0]], (0.305, 0.045), atol=1e-15)
    np.testing.assert_allclose(ghosts.u[mine[0]], (-0.1, 0.2), atol=1e-15)
    assert ghosts.m[mine[0]] == pytest.approx(0.1, rel=1e-12)
    np.testing.assert_array_equal(ghosts.reflection[mine[0]], (-1.0, 0.0, 0.0, -1.0))
    beside = np.flatnonzero(ghosts.source == 1)
    assert not (ghosts.reflection[beside] == (-1.0, 0.0, 0.0, -1.0)).all(axis=1).any()


def test_ghosts_fill_the_solid_once_at_oblique_corners():
    """A trapezoidal breakwater (1:2 slopes): two concave and two convex corners of 153 and
    207 degrees. The lattice is not aligned with the slopes, so the sums near them scatter
    as they do beside a plane at that angle (the same lattice cut by the slope's line):
    0.982 to 1.016 along the slopes and at the convex corners. At the concave corners the
    blend (`concave_share`) gives the particle beside the corner both its images, the
    bed's whole and the slope's with about 0.4 of its mass, 0.6 dx apart: 1.033 there
    (1.016 with the nearest-point rule, whose images jump as particles move: see
    `concave_share`). A double-counted corner wedge, or a gap at a corner, moves the sums
    of the particles beside it by 10 % or more."""
    bed = [(0.0, 0.0), (0.3, 0.0), (0.5, 0.1), (0.7, 0.1), (0.9, 0.0), (1.2, 0.0)]
    y, m = lattice_state([*bed, (1.2, 0.4), (0.0, 0.4)])
    lines = static_polylines([(bed, "left")], 0)
    ghosts = polyline_ghosts(y, m, lines, CUTOFF, EOS, np.zeros(2))
    near = (y[:, 0] > 0.1) & (y[:, 0] < 1.1) & (y[:, 1] < 0.2)
    bulk = shepard(y, ghosts, np.array([[0.605, 0.305]]))[0]
    sums = shepard(y, ghosts, y[near, :2]) / bulk
    assert 0.97 < sums.min() and sums.max() < 1.04, (sums.min(), sums.max())


def test_convex_shares_add_up_to_one():
    """In a convex corner's wedge the two segments' ghosts and the corner's point image (of
    the fluid past both segments' ends, `corner_point_share`) share their mass:
    w_k + w_o + w_c = 1, w_k = 1 against a segment's own side, 0 where its image ends; -1
    (the nearest-point rule alone) outside the wedge or beyond the cut-off of the other
    segment."""
    shares = njit(lambda w, k, x, y: convex_share(w, k, x, y, CUTOFF))
    point = njit(lambda w, v, x, y: corner_point_share(w, v, x, y, CUTOFF))
    for bed in ([(0.0, 0.0), (0.3, 0.0), (0.3, -0.2)], [(0.0, 0.0), (0.3, 0.0), (0.5, -0.1)]):
        lines = static_polylines([(bed, "left")], 0)
        rng = np.random.default_rng(2)
        inside = pointed = 0
        points = np.column_stack(
            [0.3 + rng.uniform(-0.04, 0.04, 400), rng.uniform(-0.04, 0.01, 400)]
        )
        for gx, gy in points:
            a, b = shares(lines, 0, gx, gy), shares(lines, 1, gx, gy)
            c = point(lines, 1, 0.6 - gx, -gy)  # the ghost of the source 2 q - g
            r = np.array([gx - 0.3, gy])
            d_bed, d_other = -r @ lines.normal[0], -r @ lines.normal[1]
            if d_bed <= 0.0 or d_other <= 0.0:  # in the fluid: no share
                assert a == b == -1.0 and c == 0.0
            elif d_bed < CUTOFF and d_other < CUTOFF:  # both images there
                inside += 1
                assert 0.0 <= a <= 1.0 and 0.0 <= c <= 1.0
                assert a + b + c == pytest.approx(1.0, abs=1e-12)
                pointed += c > 0.0
        assert inside > 50 and pointed > 20
        # by the bed (phi = 0.4 degrees: 1 - w_k grows as phi^2, the point image's c_c fastest)
        assert shares(lines, 0, 0.285, -0.0001) == pytest.approx(1.0, abs=1e-3)
    # just behind the 1:2 slope, 0.02 m from the corner
    assert shares(lines, 1, 0.31776, -0.00921) == pytest.approx(1.0, abs=1e-2)


@pytest.mark.parametrize(
    "bed",
    [
        [(0.0, 0.0), (0.3, 0.0), (0.6, 0.015)],  # 177 degrees: a 1:20 beach's toe
        [(0.0, 0.0), (0.3, 0.0), (0.5, 0.1)],  # 153: a 1:2 slope's
        [(0.0, 0.0), (0.3, 0.0), (0.6, 0.003)],  # 179.4: a kink
    ],
    ids=["toe-1:20", "toe-1:2", "kink"],
)
def test_concave_blend_fills_the_solid_once(bed):
    """At a wide concave corner each point g of the solid near the wall takes the image of
    each segment whose source (g mirrored across its line, within the cut-off) is in the
    fluid, with that segment's share there (`concave_share`, or 1 by the nearest-point rule
    outside the blend): the shares add up to one, to round-off, wherever a fluid particle
    can see g. So the ghosts fill the solid once, the blend and its edges included."""
    shares = njit(lambda w, k, x, y: concave_share(w, k, x, y, CUTOFF))
    nearest = njit(lambda w, x, y: nearest_feature(w, x, y, -1))
    lines = static_polylines([(bed, "left")], 0)
    rng = np.random.default_rng(3)
    points = np.column_stack([0.3 + rng.uniform(-0.05, 0.05, 3000), rng.uniform(-0.05, 0, 3000)])
    blended = checked = 0
    for g in points:
        feature, _, _, _, distance = nearest(lines, g[0], g[1])
        if distance >= 0.9 * CUTOFF or feature < 0:  # too far for any particle to see
            continue
        total = 0.0
        for k in range(2):
            d = -(g - lines.vertex[lines.segment[k, 0]]) @ lines.normal[k]
            source = g + 2.0 * d * lines.normal[k]
            in_fluid = all(
                (source - lines.vertex[lines.segment[j, 0]]) @ lines.normal[j] > 0 for j in range(2)
            )
            if not (0.0 < d < CUTOFF and in_fluid):
                continue
            share = shares(lines, k, g[0], g[1])
            blended += 0.0 < share < 1.0
            total += share if share >= 0.0 else float(feature == k)
        checked += 1
        assert total == pytest.approx(1.0, abs=1e-12), (g, total)
    assert checked > 1500 and blended > 200


def test_ghost_state_on_a_turning_wall():
    """A particle before an inclined segment turning about a point: its ghost is its mirror
    image, with the velocity relative to the wall at the mirror point reflected (normal
    reversed, tangential kept) and the hydrostatic increment with the wall's acceleration
    there, rho_g = rho + rho / c^2 (g - a_w) . (x_g - x)."""
    slope = [(0.0, 0.0), (0.4, 0.2)]
    lines = static_polylines([(slope, "left")], 0)
    spin = np.array([[0.7, -2.0]])
    lines = lines._replace(centre=np.array([[0.1, -0.05]]), spin=spin)
    p = np.array([[0.2, 0.13, 0.3, -0.2, 1003.0]])
    ghost = polyline_ghosts(p, np.array([0.1]), lines, CUTOFF, EOS, GRAVITY)
    n = np.array([-1.0, 2.0]) / math.sqrt(5.0)
    d = (p[0, :2] - [0.0, 0.0]) @ n
    q = p[0, :2] - d * n
    np.testing.assert_allclose(ghost.x[0], p[0, :2] - 2 * d * n, atol=1e-15)
    wu, wv, wax, way = njit(lambda w, x, y: wall_motion_at(w, 0, x, y))(lines, *q)
    r = q - [0.1, -0.05]
    np.testing.assert_allclose([wu, wv], 0.7 * np.array([-r[1], r[0]]), atol=1e-15)
    np.testing.assert_allclose([wax, way], -2.0 * np.array([-r[1], r[0]]) - 0.49 * r)
    relative = p[0, 2:4] - [wu, wv]
    reflected = relative - 2 * (relative @ n) * n
    np.testing.assert_allclose(ghost.u[0] - [wu, wv], reflected, atol=1e-15)
    c = sound_speed(EOS, p[0, 4])
    increment = p[0, 4] / c**2 * ((GRAVITY - [wax, way]) @ (ghost.x[0] - p[0, :2]))
    assert ghost.rho[0] == pytest.approx(p[0, 4] + increment, rel=1e-14)
    assert ghost.m[0] == 0.1


def test_reflection_safeguard_on_segments_and_corners():
    bed = [(0.0, 0.0), (0.3, 0.0), (0.5, 0.1), (1.0, 0.1)]  # concave, then convex corner
    lines = static_polylines([(bed, "left")], 3)
    y = np.array(
        [
            [0.1, -0.002, 0.1, -0.5, 1000.0],  # behind the bed, going down
            [0.3003, -0.002, 0.0, 0.0, 1000.0],  # in the concave corner's wedge
            [0.6, 0.103, 0.0, -0.1, 1000.0],  # in front: left alone
            [1.2, 0.05, 0.0, 0.0, 1000.0],  # past the polyline's end: nothing is behind it
        ]
    )
    before = y.copy()
    n, deep, wall = reflect_at_polylines(y, lines, 0.005)
    assert (n, deep, wall) == (2, -1, -1)
    np.testing.assert_allclose(y[0], [0.1, 0.002, 0.1, 0.5, 1000.0])
    # through the corner: its nearest wall point is the corner itself
    np.testing.assert_allclose(y[1, :2], [0.2997, 0.002], atol=1e-15)
    np.testing.assert_array_equal(y[2:], before[2:])
    deeper = np.array([[0.1, -0.01, 0.0, 0.0, 1000.0]])
    assert reflect_at_polylines(deeper, lines, 0.005) == (0, 0, 3)  # the wall's index


def test_signed_distances_to_polylines():
    beach = [(0.0, 0.0), (1.0, 0.0), (2.0, 0.5)]
    lines = static_polylines([(beach, "left"), ([(3.0, 0.0), (3.0, 1.0)], "right")], 1)
    xy = np.array([[0.5, 0.2], [0.5, -0.1], [2.5, 0.2], [1.5, 0.1], [2.9, 0.5], [3.2, 0.5]])
    d = polyline_distances(lines, xy, np.array([1, 2]))
    slope = (np.array([1.5, 0.1]) - [1.0, 0.0]) @ (np.array([-0.5, 1.0]) / math.sqrt(1.25))
    np.testing.assert_allclose(d[:, 0], [0.2, -0.1, math.hypot(0.5, 0.3), slope, 0.9, 1.2])
    # fluid at x > 3; (0.5, -0.1) is past the wall's lower end: not behind it
    np.testing.assert_allclose(d[:, 1], [-2.5, math.hypot(2.5, 0.1), -0.5, -1.5, -0.1, 0.2])


def test_flap_turns_about_its_hinge_into_the_fluid_first():
    """The flap of FlapSettings: its displacement at the still-water level h above the hinge
    is a sin(2 pi f t) once the ramp is over (into the fluid first, stroke 2a), and the wall
    velocity the ghosts take is the time derivative of where its points go."""
    rest = static_polylines([([(0.0, 0.0), (0.0, 0.5)], "right")], 2)  # fluid at x > 0
    a, f, h = 0.02, 0.8, 0.3
    motion = flap_motion(FlapSettings(a, f, 2.0 / f, (0.0, 0.0), h), rest, 2)
    quarter = 2.0 / f + 0.25 / f  # after the ramp, sin(2 pi f t) = 1
    for t, expected in ((quarter, a), (quarter + 0.5 / f, -a)):
        walls = motion.move(rest, t)
        top = walls.vertex[1]
        assert top[1] / top[0] * 0.0 == 0.0  # finite
        assert h * top[0] / top[1] == pytest.approx(expected, rel=1e-12)  # x at y = h
        assert walls.normal[0] @ (top - [0.0, 0.0]) == pytest.approx(0.0, abs=1e-15)
    t, dt = 1.3, 1e-6
    point = np.array([0.0, 0.25])
    at = [motion.move(rest, s) for s in (t - dt, t, t + dt)]

    def where(w):  # the material point of the flap 0.25 m from the hinge
        return w.vertex[1] * 0.25 / 0.5

    velocity = (where(at[2]) - where(at[0])) / (2 * dt)
    acceleration = (where(at[2]) - 2 * where(at[1]) + where(at[0])) / dt**2
    wall = njit(lambda w, x, y: wall_motion_at(w, 0, x, y))(at[1], *where(at[1]))
    np.testing.assert_allclose(wall[:2], velocity, rtol=1e-6)
    np.testing.assert_allclose(wall[2:], acceleration, rtol=1e-3)
    assert np.hypot(*point) > 0  # a point off the hinge moves


def test_ghost_reflection_is_the_mirror_of_its_source_velocity():
    """On walls at rest a ghost's velocity is its source's mirrored (slip: the normal part
    reversed across a segment, all of it through a corner), so Ghosts.reflection, the
    mirror's linear part that the gradient correction turns tensors with, must map the one
    to the other: at every ghost of the breakwater (segments, concave and convex corners)
    and of a plane's ghost of a polyline's ghost (a polyline ending on a plane wall)."""
    bed = [(0.0, 0.0), (0.3, 0.0), (0.5, 0.1), (0.7, 0.1), (0.9, 0.0), (1.2, 0.0)]
    y, m = lattice_state([*bed, (1.2, 0.4), (0.0, 0.4)])
    lines = static_polylines([(bed, "left")], 1)
    planes = static_walls([(0.0, 0.0)], [(1.0, 0.0)])
    ghosts = ghosts_with_polylines(y, m, planes, lines, CUTOFF, EOS, np.zeros(2))
    rot = ghosts.reflection.reshape(-1, 2, 2)
    np.testing.assert_allclose(
        ghosts.u, np.einsum("gab,gb->ga", rot, y[ghosts.source, 2:4]), atol=1e-12
    )
    corner = np.isclose(rot[:, 0, 0], -1.0) & np.isclose(rot[:, 1, 1], -1.0)
    assert corner.sum() > 0 and (~corner).sum() > 0
