"""Tests of josephine.particles.packing: the start lattice packed against oblique walls."""

from __future__ import annotations

import numpy as np
import pytest
from casebuilder import run_program, tank_walls, write_case

from josephine.boundaries.polylines import distances_to_walls, ghosts_with_polylines
from josephine.case.settings import PhysicalSettings, read_particles
from josephine.errors import JosephineError
from josephine.kernels.gaussian import gaussian_kernel
from josephine.neighbours.celllist import build_neighbourhood
from josephine.particles.generate import lattice_in_region
from josephine.particles.packing import (
    kernel_sums,
    off_the_walls,
    pack_particles,
    walls_with_lid,
)
from josephine.particles.state import N_STATE, RHO
from josephine.physics.eos import tait_eos

DX, DEPTH = 0.01, 0.1
PHYSICAL = PhysicalSettings(rho0=1000.0, mu=0.0, c0=20.0, gravity=(0.0, -9.81))
KERNEL = gaussian_kernel(1.33 * DX, 2)


def ramp_case(root, packing=None):
    """Still water 0.1 m deep over a bed rising 0.03 m along a 1:20 ramp between two flat
    beds (a polyline), planes at both ends: 800 particles."""
    bed = [(0.0, 0.0), (0.2, 0.0), (0.8, 0.03), (0.9, 0.03)]
    walls = {k: v for k, v in tank_walls(0.9).items() if k != "bottom"}
    walls["bed"] = {"type": "polyline", "points": [[x, y, 0] for x, y in bed]}
    outline = [*bed, (0.9, DEPTH), (0.0, DEPTH)]
    fluid = {"water": {"type": "polygon", "points": [[x, y, 0] for x, y in outline]}}
    extra = {} if packing is None else {"packing": packing}
    return write_case(
        root, control={}, particles={"dx": DX, "walls": walls, "fluid": fluid, **extra}
    )


def lattice(case):
    s = read_particles(case)
    return s, np.concatenate([lattice_in_region(r, DX) for r in s.regions])


def pack(s, xy):
    return pack_particles(
        xy,
        s.regions,
        s.walls,
        DX,
        KERNEL,
        PHYSICAL,
        s.packing,
        log=lambda _: None,
        progress_stream=open("/dev/null", "w"),
    )


def test_kernel_sums_against_a_direct_sum(tmp_path):
    """kernel_sums over the cell list against every pair of fluid and ghosts summed directly
    (numpy): the sums and their gradients to round-off."""
    s, xy = lattice(ramp_case(tmp_path, {}))
    rng = np.random.default_rng(1)
    xy = xy + rng.uniform(-0.1, 0.1, xy.shape) * DX
    planes, lines = walls_with_lid(s.walls, DEPTH)
    eos = tait_eos(PHYSICAL.rho0, PHYSICAL.c0)
    y = np.zeros((len(xy), N_STATE))
    y[:, :2] = xy
    y[:, RHO] = eos.rho0 * (1.0 + rng.uniform(0.0, 0.01, len(xy)))
    m = np.full(len(xy), eos.rho0 * DX * DX)
    ghosts = ghosts_with_polylines(y, m, planes, lines, KERNEL.cutoff, eos, np.zeros(2))
    nb, ok = build_neighbourhood(y, m, ghosts, eos, KERNEL.cutoff)
    assert ok
    sums, gradient = kernel_sums(nb, KERNEL, len(y))
    points = np.vstack([xy, ghosts.x])
    volume = np.concatenate([m / y[:, RHO], ghosts.m / ghosts.rho])
    r = xy[:, None, :] - points[None, :, :]
    r2 = (r**2).sum(axis=2)
    # eq. (2): the Gaussian less its value at the cut-off, normalised; zero beyond 3 eps
    w = np.where(r2 < KERNEL.cutoff2, np.exp(-r2 / KERNEL.eps**2) - KERNEL.tail, 0.0)
    w *= KERNEL.inv_norm
    dw_over_r = np.where(r2 < KERNEL.cutoff2, -2.0 / KERNEL.eps**2 * np.exp(-r2 / KERNEL.eps**2), 0)
    dw_over_r *= KERNEL.inv_norm
    expected_sums = (w * volume).sum(axis=1)
    expected_gradient = ((dw_over_r * volume)[:, :, None] * r).sum(axis=1)
    assert np.abs(sums - expected_sums).max() < 1e-12
    # the gradient's scale: about 1 / eps at a free surface; round-off of ~50 terms
    assert np.abs(gradient - expected_gradient).max() < 1e-10 / KERNEL.eps


def test_a_flat_tank_is_packed_already(tmp_path):
    """Between planes and under the lid the lattice's kernel sums are uniform: nothing moves."""
    box = {"type": "box", "min": [0, 0, 0], "max": [0.3, DEPTH, 0]}
    case = write_case(
        tmp_path,
        control={},
        particles={"dx": DX, "walls": tank_walls(0.3), "fluid": {"water": box}, "packing": {}},
    )
    s, xy = lattice(case)
    packed, report = pack(s, xy)
    assert report.iterations == 1  # stopped at once: no move above 1e-4 dx
    assert np.abs(packed - xy).max() < 1e-4 * DX
    # no other free surface than the lid's: nothing held, the corners between the lid and
    # the side walls balanced as the rest (their right angles are the planar corner rule)
    assert report.held == 0


def test_packing_along_a_ramp(tmp_path):
    """Along the 1:20 ramp the lattice's stairs spread the kernel sums over 0.8-1.3 (RMS
    deviation 0.056 over the moving particles), and still over 0.80-1.22 (RMS 0.047) once
    the start is moved off the walls (`off_the_walls`: no site nearer than dx / 2); packed
    for 1000 iterations, all are within 2 % of one (measured 0.983-1.007 at the ramp's toe,
    RMS 0.002), the particles in front of every wall, none nearer one than dx/4 unless it
    started nearer, and none more than a spacing from its site. The default 200 iterations
    leave the rows by the toe still rearranging (0.995-1.085 there: the start moved off the
    ramp presses on the flat bed's first rows)."""
    s, xy = lattice(ramp_case(tmp_path, {"iterations": 1000}))
    packed, report = pack(s, xy)
    assert report.sums_before[0] < 0.85 and report.sums_before[1] > 1.2
    assert report.sums_before[2] > 0.04
    assert 0.98 < report.sums_after[0] and report.sums_after[1] < 1.02
    assert report.sums_after[2] < 0.005
    planes, lines = walls_with_lid(s.walls, DEPTH)
    before = distances_to_walls(xy, planes, lines).min(axis=1)
    after = distances_to_walls(packed, planes, lines).min(axis=1)
    assert (after > 0.0).all()
    assert (after >= np.minimum(before, 0.25 * DX) - 1e-12).all()
    assert report.largest_shift < DX


def slope_case(root, outline):
    """Water `outline` over a 1:10 bed from (0.1, 0) to (0.9, 0.08), a plane at x = 0."""
    bed = [(0.0, 0.0), (0.1, 0.0), (0.9, 0.08), (1.0, 0.09)]
    walls = {
        "left": tank_walls(1)["left"],
        "bed": {"type": "polyline", "points": [[x, y, 0] for x, y in bed]},
    }
    water = {"type": "polygon", "points": [[x, y, 0] for x, y in outline]}
    return write_case(
        root,
        control={},
        particles={"dx": DX, "walls": walls, "fluid": {"water": water}, "packing": {}},
    )


def test_a_free_side_stays_on_the_lattice(tmp_path):
    """A column over the slope with a free vertical side at x = 0.3 m (no lid stands for it):
    the sites within the kernel's reach of the free side keep their lattice positions."""
    s, xy = lattice(slope_case(tmp_path, [(0, 0), (0.1, 0), (0.3, 0.02), (0.3, 0.08), (0, 0.08)]))
    packed, report = pack(s, xy)
    moved = np.hypot(*(packed - xy).T) > 0.0
    assert moved.any()
    # the first open lattice column is at x = 0.305 m
    assert not moved[xy[:, 0] > 0.305 - KERNEL.cutoff].any()


def test_the_start_moves_off_the_walls(tmp_path):
    """Water to the shoreline over the 1:10 bed: the lattice's stairs leave sites as near as
    0.05 dx to the bed; `off_the_walls` moves the 35 nearer than dx / 2 in water deeper than
    dx out to dx / 2 from it (to CONVERGED, 1e-4 dx), and the 5 in water thinner than dx
    (the shoreline's last columns) halfway between the bed and the lid (to 1e-12 dx: two
    facing walls are balanced in one step); the others stay where they are."""
    s, xy = lattice(slope_case(tmp_path, [(0, 0), (0.1, 0), (0.9, 0.08), (0, 0.08)]))
    planes, lines = walls_with_lid(s.walls, 0.08)
    before = distances_to_walls(xy, planes, lines)
    start = off_the_walls(xy, planes, lines, DX)
    after = np.sort(distances_to_walls(start, planes, lines), axis=1)
    assert before.min() < 0.06 * DX
    thin = after[:, 0] + after[:, 1] < DX
    assert thin.sum() == 5
    assert np.abs(after[thin, 0] - after[thin, 1]).max() < 1e-12 * DX
    assert after[~thin, 0].min() > (0.5 - 1e-4) * DX
    moved = np.hypot(*(start - xy).T) > 0.0
    assert moved.sum() == 40
    assert (before[~moved].min(axis=1) >= 0.5 * DX - 1e-12).all()


def test_a_shoreline_is_packed(tmp_path):
    """The shoreline's wedge between the lid and the bed is packed as the rest once its start
    is off the walls: no site held, none nearer a wall than dx / 4, and the kernel sums' RMS
    deviation from one down from 0.065 to 0.015 (measured; the last columns, in water
    thinner than dx, keep sums up to 1.20: their particles cannot spread nearer the
    shoreline without coming within dx / 4 of the bed or the lid)."""
    s, xy = lattice(slope_case(tmp_path, [(0, 0), (0.1, 0), (0.9, 0.08), (0, 0.08)]))
    packed, report = pack(s, xy)
    assert report.held == 0
    planes, lines = walls_with_lid(s.walls, 0.08)
    assert distances_to_walls(packed, planes, lines).min() >= 0.25 * DX
    assert report.sums_before[2] > 0.06
    assert report.sums_after[2] < 0.02  # measured 0.015
    assert report.sums_after[1] < 1.25  # measured 1.20


def test_packing_is_read_from_particle_dict(tmp_path):
    """`packing { iterations n; }`: a negative count or an unknown keyword names the file."""
    s = read_particles(ramp_case(tmp_path / "ok", {"iterations": 50}))
    assert s.packing.iterations == 50
    assert read_particles(ramp_case(tmp_path / "none")).packing is None
    with pytest.raises(JosephineError, match="iterations"):
        read_particles(ramp_case(tmp_path / "bad", {"iterations": -1}))
    with pytest.raises(JosephineError, match="iteration"):
        read_particles(ramp_case(tmp_path / "typo", {"iteration": 50}))


def test_josephine_particles_packs_and_writes_the_hydrostatic_state(tmp_path):
    """josephineParticles with `packing {}`: the written particles are the packed ones, with
    the hydrostatic density at their packed heights."""
    case = ramp_case(tmp_path, {})
    out = run_program("josephineParticles", case)
    assert "Packing:" in out.stdout
    from josephine.io.particlefields import read_particles as read_written

    p = read_written(case / "0")
    s, xy = lattice(case)
    expected, _ = pack(s, xy)
    assert np.abs(p.y[:, :2] - expected).max() < 1e-12
    eos = tait_eos(PHYSICAL.rho0, PHYSICAL.c0)
    pressure = eos.b * ((p.y[:, RHO] / eos.rho0) ** 7 - 1.0)
    assert pressure == pytest.approx(1000.0 * 9.81 * (DEPTH - p.y[:, 1]), rel=1e-9, abs=1e-6)
