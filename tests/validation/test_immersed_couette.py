"""No-slip by the immersed boundary against an exact solution: circular Couette flow.

Two concentric immersed circles in a closed box full of water: the inner one (radius R1)
turns at omega, the outer one (R2) is at rest. Steady Stokes flow between them is
u_theta = A r + B / r with A = -omega R1^2 / (R2^2 - R1^2), B = omega R1^2 R2^2 / (R2^2 - R1^2),
the fluid inside R1 turns rigidly, and the fluid exerts on the inner cylinder the moment
M = -4 pi mu omega R1^2 R2^2 / (R2^2 - R1^2) per metre of depth (and -M on the outer one).
Re = omega R1 (R2 - R1) / nu = 1. The moment comes from the immersed-boundary forcing
(the forces function object), the wall shear that the markers transmit.
"""

import math

import numpy as np
import pytest
from casebuilder import run_program, write_case

from josephine.io.functionobjectfiles import read_column_file
from josephine.io.particlefields import read_particles
from josephine.io.timedirs import list_times

L, R1, R2, OMEGA, NU, RHO0 = 0.5, 0.1, 0.2, 1.0, 0.01, 1000.0
CENTRE = (0.25, 0.25)
MOMENT = -4.0 * math.pi * RHO0 * NU * OMEGA * R1**2 * R2**2 / (R2**2 - R1**2)


def couette_case(root, resolution: int, end: float):
    forces = {
        name: {
            "type": "forces",
            "bodies": [name],
            "CofR": [*CENTRE, 0],
            "writeControl": "timeStep",
            "writeInterval": 5,
        }
        for name in ("inner", "outer")
    }
    walls = {
        "left": {"point": [0, 0, 0], "normal": [1, 0, 0]},
        "right": {"point": [L, 0, 0], "normal": [-1, 0, 0]},
        "bottom": {"point": [0, 0, 0], "normal": [0, 1, 0]},
        "top": {"point": [0, L, 0], "normal": [0, -1, 0]},
    }
    return write_case(
        root,
        control={
            "endTime": end,
            "deltaT": 1e-4,
            "maxCo": 1.0,
            "writeInterval": end,
            "functions": forces,
        },
        particles={
            "dx": L / resolution,
            "walls": walls,
            # a closed box: the pressure of a 0.1 m head above the lid keeps it positive
            "fluid": {
                "water": {
                    "type": "box",
                    "min": [0, 0, 0],
                    "max": [L, L, 0],
                    "surfaceLevel": L + 0.1,
                }
            },
            "bodies": {
                "inner": {
                    "type": "circle",
                    "centre": [*CENTRE, 0],
                    "radius": R1,
                    "angularVelocity": OMEGA,
                },
                "outer": {"type": "circle", "centre": [*CENTRE, 0], "radius": R2},
            },
        },
        schemes={"densityFlux": "rusanovHydrostatic", "viscosity": "morris"},
        physical={"rho0": RHO0, "c0": 5.0, "nu": NU},
        gravity=(0.0, -1.0, 0.0),
    )


def run_couette(tmp_path, resolution: int, end: float = 1.0):
    """Run the case; the moments on both bodies averaged over the last 30 % of the run (the
    transient decays as exp(-nu pi^2 t / (R2 - R1)^2), time constant 0.1 s), and the final
    azimuthal velocity binned in rings of width dx against the exact profile."""
    case = couette_case(tmp_path / f"couette{resolution}", resolution, end)
    run_program("josephineParticles", case)
    run_program("josephineSolver", case)
    moments = {}
    for name in ("inner", "outer"):
        t, m = read_column_file(case / "postProcessing" / name / "0" / "moment.dat")
        moments[name] = m[t >= 0.7 * end, 2].mean()
    p = read_particles(list_times(case)[-1][1])
    rx, ry = p.y[:, 0] - CENTRE[0], p.y[:, 1] - CENTRE[1]
    r = np.hypot(rx, ry)
    u_theta = (rx * p.y[:, 3] - ry * p.y[:, 2]) / r
    a = -OMEGA * R1**2 / (R2**2 - R1**2)
    b = OMEGA * R1**2 * R2**2 / (R2**2 - R1**2)
    exact = np.where(r < R1, OMEGA * r, np.where(r < R2, a * r + b / r, 0.0))
    # rings clear of the diffuse interfaces (2 dx either side of each circle)
    dx = L / resolution
    annulus = (r > R1 + 2 * dx) & (r < R2 - 2 * dx)
    error = np.abs(u_theta[annulus] - exact[annulus]).mean() / (OMEGA * R1)
    return moments, error


def check_couette(moments, profile_error, moment_tolerance, profile_tolerance):
    assert moments["inner"] == pytest.approx(MOMENT, rel=moment_tolerance)
    # steady state: what the inner cylinder gives the fluid, the outer one takes back (the
    # moments differ by 1.6 % at 1 s, the last of the transient, and the particle noise)
    assert moments["outer"] == pytest.approx(-moments["inner"], rel=0.05)
    assert profile_error < profile_tolerance


def test_couette_moment_and_profile(tmp_path):
    """At 50 particles over the box (gap R2 - R1 = 10 dx), 1 s (10 time constants)."""
    moments, profile_error = run_couette(tmp_path, 50)
    print(
        f"\nCouette 50: moment inner {moments['inner']:.4f} outer {moments['outer']:.4f} "
        f"exact {MOMENT:.4f} N m/m; profile error {profile_error:.4f} of omega R1"
    )
    # Measured: the moment is 9 % above the exact one (12 % over a 3 s run), the profile's
    # mean error 0.020 omega R1. Two causes, measured: the diffuse interface (the linear fit
    # across the velocity kink at each circle is biased by about 4/3 omega <|d|>, so the
    # inner fluid turns 5 % fast at this resolution, 2.7 % at 100; the fitted B of the
    # annulus profile is 6 % high with transferRadius 2, 11 % with 3), and about 6 % more in
    # the moment than the profile implies, from the SPH (Morris) shear stress in the sheared,
    # disordered annulus. 15 % and 0.04 leave room for the moment's +-3 % particle noise.
    check_couette(moments, profile_error, 0.15, 0.04)


@pytest.mark.slow
def test_couette_at_twice_the_resolution(tmp_path):
    """At 100 particles over the box (gap 20 dx): measured moment +8.2 % (the kink bias
    halves; the shear-stress part does not), profile error 0.018; 6 minutes on one core."""
    moments, profile_error = run_couette(tmp_path, 100)
    print(f"\nCouette 100: moment inner {moments['inner']:.4f} outer {moments['outer']:.4f}")
    check_couette(moments, profile_error, 0.10, 0.03)
