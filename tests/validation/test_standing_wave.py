"""A standing wave in a closed basin, the test that isolates the wave dissipation of a scheme
(issue 14): its period and its amplitude against linear theory, inviscid and viscous
(../shared/refdata/FORMULAS.md, sections 1 and 5).

Basin of length L = 2 h (k h = pi / 2), first mode k = pi / L, omega^2 = g k tanh(k h); the
same in the deep water of the wave channel's 2 Hz wave (`CHANNEL_BASIN`, k h = 4.83: the
isolating test for the dispersion of the channel's shortest wave). The run starts at
the instant of zero elevation with the potential flow of the mode,

    u = -a omega cosh(k y) / sinh(k h) sin(k x),   v = a omega sinh(k y) / sinh(k h) cos(k x)

(y from the bed), so that the still lattice and its hydrostatic pressure are the exact start.
The mode's amplitude is the projection of the particle velocities on that field at each
written time; the period comes from the zero crossings of the elevation at the walls. The
viscous decay of a standing wave with slip walls is exp(-2 nu k^2 t) (Lamb 1932, section 348).
"""

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from casebuilder import run_program, tank_walls, write_case

from josephine.io.functionobjectfiles import read_column_file
from josephine.io.particlefields import read_particles, write_particles
from josephine.io.timedirs import list_times
from josephine.physics.eos import pressure_of, tait_eos

G, RHO0 = 9.81, 1000.0
WAVE_SCHEMES = {"densityFlux": "rusanovHydrostatic", "densityFluxCoefficient": 0.1}


@dataclass(frozen=True)
class Basin:
    """A closed basin of `depth` h and `length` L in its first mode, and c0 = 10 sqrt(g h)
    as in the wave channels."""

    depth: float
    length: float

    @property
    def k(self) -> float:
        return math.pi / self.length

    @property
    def omega(self) -> float:
        return math.sqrt(G * self.k * math.tanh(self.k * self.depth))

    @property
    def period(self) -> float:
        return 2 * math.pi / self.omega

    @property
    def c0(self) -> float:
        return 10 * math.sqrt(G * self.depth)

    def mode_velocity(self, x, y):
        """The mode's velocity field at a omega / sinh(k h) = 1."""
        k = self.k
        return -np.cosh(k * y) * np.sin(k * x), np.sinh(k * y) * np.cos(k * x)


BASIN = Basin(depth=1.0, length=2.0)
# Half the 2 Hz wavelength of tutorials/waveChannel (0.390 m in h = 0.3 m), rounded to 13 dx
# at 20 particles over the depth.
CHANNEL_BASIN = Basin(depth=0.3, length=0.195)


def standing_wave(
    root: Path,
    resolution: int,
    amplitude: float,
    periods: int,
    nu,
    schemes,
    eps_over_dx=1.33,
    max_co=1.0,
    basin=BASIN,
):
    """Run the basin; returns (t, mode amplitude / a at the written times, the particle noise
    there, and the times and halved difference of eta at the left and right walls). The
    noise is the mass-weighted RMS of the velocity less its projection on the mode, over the
    RMS of the mode's velocity at a = 0.05 h (so that a still basin, amplitude 0, is measured
    in the same unit; its mode amplitude too is then in that unit). `resolution` is the
    particles over the basin's depth, `amplitude` a / h."""
    case = write_case(
        root,
        control={
            "endTime": periods * basin.period,
            "deltaT": 1e-4,
            "maxCo": max_co,
            "writeControl": "adjustableRunTime",
            "writeInterval": basin.period / 2,
            "functions": {
                "walls": {
                    "type": "waveGauges",
                    "x": [0.0, basin.length],
                    "writeControl": "adjustableRunTime",
                    "writeInterval": basin.period / 40,
                }
            },
        },
        particles={
            "dx": basin.depth / resolution,
            "walls": tank_walls(basin.length),
            "fluid": {
                "water": {"type": "box", "min": [0, 0, 0], "max": [basin.length, basin.depth, 0]}
            },
        },
        schemes={"epsOverDx": eps_over_dx, **schemes},
        physical={"rho0": RHO0, "c0": basin.c0, "nu": nu},
    )
    run_program("josephineParticles", case)
    ((_, start),) = list_times(case)
    p = read_particles(start)
    scale = amplitude * basin.depth * basin.omega / math.sinh(basin.k * basin.depth)
    unit = 0.05 * basin.depth * basin.omega / math.sinh(basin.k * basin.depth)
    fu, fv = basin.mode_velocity(p.y[:, 0], p.y[:, 1])
    p.y[:, 2], p.y[:, 3] = scale * fu, scale * fv
    eos = tait_eos(RHO0, basin.c0)
    write_particles(start, p, pressure_of(eos, p.y), binary=True, time=0.0, index=0, delta_t=0)
    run_program("josephineSolver", case)
    times, modal, noise = [], [], []
    for t, folder in list_times(case):
        q = read_particles(folder)
        fu, fv = basin.mode_velocity(q.y[:, 0], q.y[:, 1])
        w = q.m * (fu * fu + fv * fv)
        projection = (q.m * (q.y[:, 2] * fu + q.y[:, 3] * fv)).sum() / w.sum()
        du, dv = q.y[:, 2] - projection * fu, q.y[:, 3] - projection * fv
        noise.append(math.sqrt((q.m * (du * du + dv * dv)).sum() / w.sum()) / unit)
        modal.append(abs(projection) / (scale if amplitude else unit))
        times.append(t)
    t, eta = read_column_file(case / "postProcessing" / "walls" / "0" / "eta")
    half = 0.5 * (eta[:, 0] - eta[:, 1])
    return np.array(times), np.array(modal), np.array(noise), t, half


def period_of(t, eta):
    s = eta - eta.mean()
    up = np.flatnonzero((s[:-1] < 0) & (s[1:] >= 0))
    crossings = t[up] - s[up] * (t[up + 1] - t[up]) / (s[up + 1] - s[up])
    return float(np.diff(crossings).mean())


def decay_rate(times, modal, period):
    """The rate of exp(-rate t) fitted to the mode's amplitude at the whole periods."""
    whole = np.isclose((times / period) % 1.0, 0.0, atol=1e-3) | np.isclose(
        (times / period) % 1.0, 1.0, atol=1e-3
    )
    return -np.polyfit(times[whole], np.log(modal[whole]), 1)[0]


CORRECTED_SCHEMES = {**WAVE_SCHEMES, "densityFluxCoefficient": 0.03, "gradientCorrection": "kernel"}
# The corrected pressure gradient with delta-SPH's diffusion in the Rusanov flux's place, at a
# fifth of Antuono et al.'s delta: about as strong at the particle scale as the flux at 0.03
# (2 delta eps / r_ij against its coefficient), and it does not diffuse the wave's linear
# density field (README, "The method").
DELTA_SPH_CORRECTED_SCHEMES = {
    "densityFlux": "deltaSPH",
    "densityDiffusionDelta": 0.02,
    "gradientCorrection": "kernel",
}


@pytest.mark.parametrize(
    "schemes, least",
    [
        # The paper's scheme as the wave channel runs it: measured 0.905 at 20 particles over
        # the depth and 0.938 at 40 (6.2 % lost, against the target of at most 1 %);
        # the bound guards what it does at 20, with the period-to-period scatter of 0.01.
        pytest.param(WAVE_SCHEMES, 0.89, id="paper"),
        # The pressure term's gradient corrected, a third of the flux: measured 0.969 at 20
        # and 0.989 at 40 (README); the bound, as above, the measured value less the
        # period-to-period scatter.
        pytest.param(CORRECTED_SCHEMES, 0.955, id="gradientCorrection"),
        # The same with delta-SPH's diffusion at delta 0.02: measured 0.969 at 20 and 0.991
        # at 40 (test_standing_wave_meets_the_target_at_40_particles_over_the_depth); the
        # bound as above.
        pytest.param(DELTA_SPH_CORRECTED_SCHEMES, 0.955, id="gradientCorrection-deltaSPH"),
    ],
)
def test_inviscid_standing_wave_keeps_its_period_and_amplitude(tmp_path, schemes, least):
    """20 particles over the depth, a = 0.05 h, 10 periods."""
    times, modal, noise, t, eta = standing_wave(tmp_path / "basin", 20, 0.05, 10, 0.0, schemes)
    period = period_of(t, eta)
    print(
        f"period / linear {period / BASIN.period:.5f}; mode amplitude at whole periods", modal[::2]
    )
    print("particle noise at whole periods", noise[::2])
    # the target for the period: within 0.5 % of linear theory (a = 0.05 h: the
    # amplitude's own correction is of order (k a)^2 = 0.6 %, below it at first order)
    assert abs(period / BASIN.period - 1) < 0.005
    assert modal[-1] > least


@pytest.mark.slow
def test_standing_wave_meets_the_target_at_40_particles_over_the_depth(tmp_path):
    """40 particles over the depth, the corrected pressure gradient with delta-SPH's diffusion
    at delta 0.02 (12 min on one thread of this loaded machine). The issue's target is at
    most 1 % of the amplitude lost over 10 periods: measured 0.91 % (0.9909), the period
    0.11 % over linear theory (target 0.5 %); with the Rusanov flux at 0.03 in the diffusion's
    place 1.07 % (0.9893; at 0.01 and 0.05 0.981 and 0.988). The bound is the target itself,
    0.09 % below the measured value."""
    times, modal, _, t, eta = standing_wave(
        tmp_path / "basin", 40, 0.05, 10, 0.0, DELTA_SPH_CORRECTED_SCHEMES
    )
    period = period_of(t, eta)
    print(
        f"period / linear {period / BASIN.period:.5f}; mode amplitude at whole periods", modal[::2]
    )
    assert abs(period / BASIN.period - 1) < 0.005
    assert modal[-1] > 0.99


@pytest.mark.parametrize("model, expected", [("monaghanCleary", 1.0)])
def test_viscous_standing_wave_decays_at_the_theoretical_rate(tmp_path, model, expected):
    """nu = 0.02 m^2/s (2 nu k^2 = 0.099/s, 20 times the scheme's own decay), 5 periods."""
    nu = 0.02
    schemes = {**WAVE_SCHEMES, "viscosity": model}
    times, modal, _, _, _ = standing_wave(tmp_path / "basin", 20, 0.05, 5, nu, schemes)
    rate = decay_rate(times, modal, BASIN.period)
    theory = 2 * nu * BASIN.k**2
    print(f"{model}: decay rate {rate:.4f}/s, theory {theory:.4f}/s, ratio {rate / theory:.3f}")
    # the target: within 10 % of theory
    assert abs(rate / theory - expected) < 0.10
