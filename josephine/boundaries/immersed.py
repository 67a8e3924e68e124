"""Immersed boundaries: no-slip on bodies that are not channel walls (the paper, section 4.3),
by direct forcing at marker points with least-squares transfers.

A body is a set of markers x_m along its surface (a thin plate: one row of markers, with fluid
on both sides), moving rigidly. After each time step, the forcing f_i of eq. (4) that brings
the fluid velocity at every marker to the body's velocity by the end of the step is computed
and applied:

1. particle -> marker: the velocity at each marker is a second-order (linear-basis) moving
   least-squares fit of the particles within the transfer radius R,

       U_m = sum_i phi_mi u_i,   phi_mi = w_mi p(0)^T M_m^-1 p(x_i - x_m),
       M_m = sum_i w_mi p(x_i - x_m) p(x_i - x_m)^T,   p(d) = (1, d_x / R, d_y / R),

   w_mi the Gaussian of eq. (2) with eps = R / 3 cut at R. The fit reproduces linear fields
   exactly (sum_i phi_mi = 1, sum_i phi_mi (x_i - x_m) = 0): second order in space, which
   the paper finds essential for stability.
2. marker -> particle: each marker gives the particles a momentum impulse J_m with the same
   weights, du_i = sum_m phi_mi J_m / m_i, so that sum_i m_i du_i = sum_m J_m exactly
   (momentum is conserved between fluid and body).
3. the impulses are those that make the corrected velocity at every marker equal the body's
   velocity U_b exactly (markers' stencils overlap, so they are solved together):

       sum_n A_mn J_n = U_b(x_m) - U_m,   A_mn = sum_i phi_mi phi_ni / m_i.

f_i = du_i / dt. The force of the fluid on the body is -sum_m J_m / dt, and its moment about
a point c is -sum_m (x_m - c) x J_m / dt (thin bodies; for a closed body moving with
acceleration, the inertia of the fluid inside it is not subtracted).

Markers with no particle within R (out of the water) take no part; markers with fewer than
three, or whose fit is singular (a single row of particles), fall back to Shepard weights.
The candidates are the particles in the markers' bounding box, searched directly: the cost is
(markers) x (candidates), small for plates and cylinders of a few hundred markers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from josephine.case.settings import BodySettings
from josephine.kernels.gaussian import (
    CUTOFF_OVER_EPS,
    GaussianKernel,
    gaussian_kernel,
    kernel_value,
)
from josephine.particles.state import DIM, U, V, X, Y

# A least-squares fit whose moment matrix has det(M) below this fraction of (sum w)^3 is
# singular in practice (particles on one line); the marker then uses Shepard weights.
SINGULAR_FIT = 1e-4


@dataclass
class ImmersedBody:
    """A rigid body's markers at t = 0 and its motion; `force` holds the force of the fluid on
    the body at each marker (N per metre of depth) over the last time step."""

    name: str
    markers: np.ndarray  # (M, 2) at t = 0
    origin: np.ndarray  # (2,) rotation centre and moment reference at t = 0
    velocity: np.ndarray  # (2,)
    angular_velocity: float
    weights: GaussianKernel  # transfer weights: cut-off R = transferRadius dx
    closed: bool = False  # the markers go round the body (polygon, circle), not along a plate
    force: np.ndarray = field(init=False)

    def __post_init__(self):
        self.force = np.zeros_like(self.markers)

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Markers' positions and velocities at time t, and the origin's position."""
        theta = self.angular_velocity * t
        c, s = math.cos(theta), math.sin(theta)
        r0 = self.markers - self.origin
        r = np.column_stack([c * r0[:, 0] - s * r0[:, 1], s * r0[:, 0] + c * r0[:, 1]])
        origin = self.origin + self.velocity * t
        u = self.velocity + self.angular_velocity * np.column_stack([-r[:, 1], r[:, 0]])
        return origin + r, u, origin


def marker_points(b: BodySettings) -> np.ndarray:
    """Markers along a body's surface, evenly spaced at no more than markerSpacing."""
    if b.shape == "circle":
        (cx, cy), radius = b.points[0], b.radius
        n = max(8, math.ceil(2.0 * math.pi * radius / b.marker_spacing))
        theta = 2.0 * math.pi * np.arange(n) / n
        return np.column_stack([cx + radius * np.cos(theta), cy + radius * np.sin(theta)])
    vertices = np.array(b.points, dtype=float)
    edges = (
        [(vertices[0], vertices[1])]
        if b.shape == "line"
        else [(vertices[k], vertices[(k + 1) % len(vertices)]) for k in range(len(vertices))]
    )
    out = []
    for a, e in edges:
        n = max(1, math.ceil(np.hypot(*(e - a)) / b.marker_spacing))
        s = np.arange(n) / n
        out.append(a + s[:, None] * (e - a))
    if b.shape == "line":
        out.append(vertices[1:2])
    return np.concatenate(out)


def body_origin(b: BodySettings) -> np.ndarray:
    """A body's rotation centre and moment reference at t = 0: `origin`, or the centroid of
    its markers."""
    return np.array(b.origin, dtype=float) if b.origin is not None else marker_points(b).mean(0)


def make_body(b: BodySettings, dx: float) -> ImmersedBody:
    radius = b.transfer_radius * dx
    return ImmersedBody(
        name=b.name,
        markers=marker_points(b),
        origin=body_origin(b),
        velocity=np.array(b.velocity, dtype=float),
        angular_velocity=b.angular_velocity,
        weights=gaussian_kernel(radius / CUTOFF_OVER_EPS, DIM),
        closed=b.shape != "line",
    )


# --------------------------------------------------------------------------------------------
@njit(cache=True)
def _fit_weights(xm, ym, y, candidates, kernel, local, phi):
    """Least-squares weights of one marker (see the module docstring); returns their count.
    local/phi receive candidate-local indices and weights."""
    inv_r = 1.0 / kernel.cutoff
    n = 0
    s00 = s01 = s02 = s11 = s12 = s22 = 0.0
    for k in range(candidates.shape[0]):
        i = candidates[k]
        dx = y[i, X] - xm
        dy = y[i, Y] - ym
        r2 = dx * dx + dy * dy
        if r2 >= kernel.cutoff2:
            continue
        w = kernel_value(kernel, r2)
        a = dx * inv_r
        b = dy * inv_r
        s00 += w
        s01 += w * a
        s02 += w * b
        s11 += w * a * a
        s12 += w * a * b
        s22 += w * b * b
        local[n] = k
        phi[n] = w
        n += 1
    if n == 0:
        return 0
    # first row of M^-1 (cofactors of the symmetric 3 x 3 moment matrix)
    c0 = s11 * s22 - s12 * s12
    c1 = s02 * s12 - s01 * s22
    c2 = s01 * s12 - s02 * s11
    det = s00 * c0 + s01 * c1 + s02 * c2
    if n < 3 or det < SINGULAR_FIT * s00 * s00 * s00:
        for q in range(n):
            phi[q] /= s00
        return n
    for q in range(n):
        i = candidates[local[q]]
        a = (y[i, X] - xm) * inv_r
        b = (y[i, Y] - ym) * inv_r
        phi[q] *= (c0 + c1 * a + c2 * b) / det
    return n


@njit(parallel=True, cache=True)
def transfer_weights(markers, y, candidates, kernel):
    """Per marker: the count, candidate-local indices and least-squares weights phi_mi."""
    n_markers = markers.shape[0]
    count = np.zeros(n_markers, np.int64)
    for m in prange(n_markers):
        for k in range(candidates.shape[0]):
            dx = y[candidates[k], X] - markers[m, 0]
            dy = y[candidates[k], Y] - markers[m, 1]
            if dx * dx + dy * dy < kernel.cutoff2:
                count[m] += 1
    width = max(1, count.max()) if n_markers else 1
    local = np.empty((n_markers, width), np.int64)
    phi = np.empty((n_markers, width))
    for m in prange(n_markers):
        count[m] = _fit_weights(
            markers[m, 0], markers[m, 1], y, candidates, kernel, local[m], phi[m]
        )
    return count, local, phi


@njit(cache=True)
def coupling_matrix(markers, count, local, phi, inv_mass, reach2):
    """A_mn = sum_i phi_mi phi_ni / m_i over markers closer than sqrt(reach2)."""
    n_markers = markers.shape[0]
    a = np.zeros((n_markers, n_markers))
    scratch = np.zeros(inv_mass.shape[0])
    for m in range(n_markers):
        for q in range(count[m]):
            scratch[local[m, q]] = phi[m, q] * inv_mass[local[m, q]]
        for n in range(n_markers):
            dx = markers[n, 0] - markers[m, 0]
            dy = markers[n, 1] - markers[m, 1]
            if dx * dx + dy * dy >= reach2:
                continue
            s = 0.0
            for q in range(count[n]):
                s += phi[n, q] * scratch[local[n, q]]
            a[m, n] = s
        for q in range(count[m]):
            scratch[local[m, q]] = 0.0
    return a


@njit(cache=True)
def marker_velocities(count, local, phi, y, candidates):
    """U_m = sum_i phi_mi u_i."""
    out = np.zeros((count.shape[0], 2))
    for m in range(count.shape[0]):
        for q in range(count[m]):
            i = candidates[local[m, q]]
            out[m, 0] += phi[m, q] * y[i, U]
            out[m, 1] += phi[m, q] * y[i, V]
    return out


@njit(cache=True)
def spread_impulses(count, local, phi, candidates, impulse, mass, y):
    """du_i = sum_m phi_mi J_m / m_i, added to the particles' velocities."""
    for m in range(count.shape[0]):
        for q in range(count[m]):
            i = candidates[local[m, q]]
            y[i, U] += phi[m, q] * impulse[m, 0] / mass[i]
            y[i, V] += phi[m, q] * impulse[m, 1] / mass[i]


def candidates_near(body: ImmersedBody, y: np.ndarray, t: float) -> np.ndarray:
    """The particles of the state y (their indices, ascending) that the body's transfers at
    time t may reach: those in its markers' bounding box grown by the transfer radius."""
    x_m = body.at(t)[0]
    reach = body.weights.cutoff
    lo = x_m.min(axis=0) - reach
    hi = x_m.max(axis=0) + reach
    return np.flatnonzero(
        (y[:, X] > lo[0]) & (y[:, X] < hi[0]) & (y[:, Y] > lo[1]) & (y[:, Y] < hi[1])
    )


def enforce_no_slip(body: ImmersedBody, y: np.ndarray, mass: np.ndarray, t: float, dt: float):
    """Correct the velocities `y` at the end of a step (time t, step dt) so that the fluid
    moves with the body at its markers; store the force of the fluid on the body. The sums
    run over the `candidates_near` the body in their order in y."""
    x_m, u_body, _ = body.at(t)
    reach = body.weights.cutoff
    candidates = candidates_near(body, y, t)
    count, local, phi = transfer_weights(x_m, y, candidates, body.weights)
    wet = np.flatnonzero(count > 0)
    impulse = np.zeros_like(x_m)
    if len(wet):
        inv_mass = 1.0 / mass[candidates]
        a = coupling_matrix(x_m, count, local, phi, inv_mass, 4.0 * reach * reach)
        du = u_body - marker_velocities(count, local, phi, y, candidates)
        a_wet = a[np.ix_(wet, wet)]
        try:
            impulse[wet] = np.linalg.solve(a_wet, du[wet])
        except np.linalg.LinAlgError:
            impulse[wet] = np.linalg.lstsq(a_wet, du[wet], rcond=None)[0]
        spread_impulses(count, local, phi, candidates, impulse, mass, y)
    body.force = -impulse / dt


def body_loads(x: np.ndarray, force: np.ndarray, origin) -> tuple[np.ndarray, float]:
    """Total force (Fx, Fy) and moment Mz about `origin` of forces `force` at points `x`."""
    r = x - np.asarray(origin)
    moment = float(np.sum(r[:, 0] * force[:, 1] - r[:, 1] * force[:, 0]))
    return force.sum(axis=0), moment
