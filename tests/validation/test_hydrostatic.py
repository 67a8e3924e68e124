"""A tank at rest holds its hydrostatic pressure (../shared/refdata/FORMULAS.md section 5):
p = rho0 g (H - y), run through the whole toolchain (dictionaries, particles, solver, probes)."""

import numpy as np
from casebuilder import run_program, tank_walls, write_case

from josephine.io.fields import read_field
from josephine.io.functionobjectfiles import read_column_file

H, WIDTH, DX, G, RHO0 = 0.3, 0.3, 0.3 / 20, 9.81, 1000.0
C0 = 10 * np.sqrt(G * H)
HEIGHTS = np.array([0.0, 0.05, 0.1, 0.15, 0.2])  # probe heights, all >= 2 dx below the surface
END_TIME = 3.0


def test_hydrostatic_tank(tmp_path):
    probes = [[WIDTH / 2, y, 0.0] for y in HEIGHTS] + [[WIDTH, 0.1, 0.0]]
    case = write_case(
        tmp_path / "tank",
        control={
            "endTime": END_TIME,
            "deltaT": 1e-4,
            "writeControl": "adjustableRunTime",
            "writeInterval": 1.0,
            "functions": {
                "pressure": {
                    "type": "probes",
                    "fields": ["p", "U"],
                    "probeLocations": probes,
                    "writeControl": "adjustableRunTime",
                    "writeInterval": 0.01,
                }
            },
        },
        particles={
            "dx": DX,
            "walls": tank_walls(WIDTH),
            "fluid": {"water": {"type": "box", "min": [0, 0, 0], "max": [WIDTH, H, 0]}},
        },
        physical={"rho0": RHO0, "c0": float(C0)},
    )
    run_program("josephineParticles", case)
    log = run_program("josephineSolver", case).stdout
    # no particle crossed a wall (the solver counts those it had to put back)
    assert "wall reflections (particles put back across a wall): 0" in log
    t, p = read_column_file(case / "postProcessing/pressure/0/p")
    assert t[-1] == np.float64(END_TIME)
    expected = RHO0 * G * (H - np.append(HEIGHTS, 0.1))
    late = t >= 1.0  # after the start-up acoustic transient has been damped
    error = np.abs(p[late] / expected - 1.0).max()
    # Within 2 % of rho0 g (H - y) at every sample over 1 s to 3 s, away from the surface
    # (the target; the weakly compressible density departs from rho0 by
    # rho0 g H / B ~ 1 % for c0 = 10 sqrt(g H), FORMULAS.md).
    assert error < 0.02, f"largest relative pressure error {error:.4f}"
    _, u = read_column_file(case / "postProcessing/pressure/0/U")
    speed = np.hypot(u[late][:, 0::3], u[late][:, 1::3]).max()
    # Spurious currents below 1 % of the hydrostatic wave speed sqrt(g H) = 1.7 m/s.
    assert speed < 0.01 * np.sqrt(G * H), f"spurious speed {speed:.2e} m/s"
    x = read_field(case / "3/x")
    assert (x[:, 0] > 0).all() and (x[:, 0] < WIDTH).all() and (x[:, 1] > 0).all()
