"""A fixed time step at the acoustic CFL limit runs; above it the solver refuses at once with
an error naming deltaT and the limit. (Beyond the scheme's real stability limit with the
limit itself raised, maxCo 2, the blow-up is detected: test_blowup.py.)"""

import os
import subprocess
import sys

from stability_runs import (
    ONE_THREAD,
    Stopwatch,
    Watch,
    fresh,
    long_wave_speed,
    run_watched,
    tank_case,
)

from josephine.case.settings import read_case
from josephine.io.fields import read_field
from josephine.io.timedirs import list_times

WIDTH, DEPTH, DX = 0.3, 0.15, 0.01
MAX_CO = 0.4


def acoustic_limit(case, c0):
    """maxCo eps / (c_max + u_max) of josephine.integrators.timestep for the particles of
    0/ (at rest: u_max = 0; c_max from the densest, hydrostatic particle at the bottom)."""
    eps = read_case(case).schemes.eps_over_dx * DX
    rho_max = read_field(case / "0" / "rho").max()
    return MAX_CO * eps / (c0 * (rho_max / 1000.0) ** 3)


def still_tank(root, c0, delta_t, steps):
    control = {
        "deltaT": delta_t,
        "adjustTimeStep": False,
        "maxCo": MAX_CO,
        "writeControl": "timeStep",
        "writeInterval": 100,
    }
    return tank_case(
        root,
        width=WIDTH,
        depth=DEPTH,
        dx=DX,
        end_time=steps * delta_t,
        c0=c0,
        control=control,
    )


def test_fixed_step_at_the_limit_runs(tmp_path):
    c0 = 10.0 * long_wave_speed(DEPTH)
    case = fresh(still_tank(tmp_path / "atLimit", c0, 1e-4, 1))
    limit = acoustic_limit(case, c0)
    # 1 % below: the limit moves with the densest particle (c_max = c0 (rho_max/rho0)^3),
    # which the still water keeps within 0.1 %
    delta_t = 0.99 * limit
    case = still_tank(tmp_path / "atLimit", c0, delta_t, 500)
    with Stopwatch("fixed deltaT at 0.99 x the CFL limit") as sw:
        fresh(case)
        watch = Watch()
        solver, summary = run_watched(case, watch)
        assert summary.steps in (500, 501)  # the last one may be a sliver to endTime
        assert (watch.array("dt")[:-1] == delta_t).all()
        assert max(watch.speed) < 0.01 * long_wave_speed(DEPTH)  # still, as in test_still_tank
        sw.outcome = f"ran {summary.steps} steps of {delta_t:.4g} s (limit {limit:.4g} s)"


def test_fixed_step_above_the_limit_is_refused(tmp_path):
    c0 = 10.0 * long_wave_speed(DEPTH)
    case = fresh(still_tank(tmp_path / "aboveLimit", c0, 1e-4, 1))
    limit = acoustic_limit(case, c0)
    case = still_tank(tmp_path / "aboveLimit", c0, 1.1 * limit, 500)
    with Stopwatch("fixed deltaT at 1.1 x the CFL limit") as sw:
        fresh(case)
        code = (
            "import sys; sys.argv[0] = 'josephineSolver'; "
            "import josephine.utilities.josephineSolver as m; m.entry()"
        )
        result = subprocess.run(
            [sys.executable, "-c", code, "-case", str(case)],
            capture_output=True,
            text=True,
            env={**os.environ, **ONE_THREAD},
            timeout=120,
        )
        assert result.returncode == 1 and "Traceback" not in result.stderr, result.stderr
        message = " ".join(result.stderr.split())
        assert message.startswith("josephineSolver: error:")
        assert "system/controlDict" in message and "deltaT" in message
        assert "exceeds the acoustic stability limit" in message
        assert f"{limit:.3g} s" in message  # the limit, to act on
        assert "lower deltaT or set 'adjustTimeStep yes'" in message
        # refused before the first step: nothing but 0/ written
        assert [p.name for _, p in list_times(case)] == ["0"]
        sw.outcome = "refused at t = 0: " + message.split("controlDict: ", 1)[1]
