"""The wave channel of the paper's section 4.2 at a coarse resolution: a regular wave from the
piston, its wavelength against linear dispersion (../shared/refdata/FORMULAS.md section 1),
its height and decay against Biesel's transfer function (section 3.1) and the absorbing zone's
reflection by least squares over the gauges (Goda & Suzuki generalised, section 4)."""

from pathlib import Path

from casebuilder import copy_tutorial, run_program, set_entry


def run_channel(tmp_path: Path, *, frequency: float, resolution: int, end_time: float):
    case = tmp_path / "waveChannel"
    copy_tutorial("waveChannel", case)
    set_entry(case / "system/particleDict", "frequency", f"{frequency:g}")
    set_entry(case / "system/particleDict", "resolution", str(resolution))
    set_entry(case / "system/controlDict", "endTime", f"{end_time:g}")
    run_program("josephineParticles", case)
    run_program("josephineSolver", case)
    out = run_program("josephineWaves", case, "-row").stdout.split()
    print(" ".join(out))
    return {
        "wavelength": float(out[1]),
        "linear": float(out[2]),
        "error_linear": float(out[4]) / 100,
        "height_over_biesel": float(out[9]),
        "decay_per_wavelength": float(out[10]) / 100,
        "reflection": float(out[12]),
    }


def test_wave_channel_coarse(tmp_path):
    r = run_channel(tmp_path, frequency=1.5, resolution=15, end_time=10.0)
    # Wavelength within 3 % of linear dispersion: the paper's own SPH was 1.1 % off at this
    # frequency (against the same relation: its L_t is linear dispersion), and Stokes
    # third-order theory puts the true wave 1.5 % longer than linear at this steepness; 3 %
    # leaves room for the coarse 15-layer column on top of both.
    assert abs(r["error_linear"]) < 0.03, r
    # The absorbing zone reflects less than 5 % (the paper's figure for its zone); measured
    # 0.006 here.
    assert r["reflection"] < 0.05, r
    # Linear theory: in an inviscid fluid the wave keeps the height Biesel's transfer function
    # gives it. Measured here: decay 2.9 % a wavelength and 0.877 of Biesel's height two
    # wavelengths out, with the tutorial's densityFluxCoefficient 0.1; the paper's flux
    # (coefficient 1) gives 15.7 % and 0.730 on the same run. The bounds sit between the two,
    # with room for the +-0.04 that the height moves between analysis windows.
    assert r["decay_per_wavelength"] < 0.06, r
    assert r["height_over_biesel"] > 0.8, r
