"""josephinePlot draws every history of postProcessing/ (probes, wave gauges, forces), the
dam-break pressure against Buchner's data and the gauges against linear theory, and renders
a time's particles off screen; each picture is produced and is not blank. The histories are
synthetic, written by the function objects' own file writers."""

import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from casebuilder import REFDATA, TUTORIALS, run_program

from josephine.case.settings import read_case
from josephine.io.functionobjectfiles import ColumnFile
from josephine.io.particlefields import write_particles
from josephine.particles.state import Particles
from josephine.simulation.functionobjects import Probes, WaveGauges, make_function_objects

BUCHNER = REFDATA / "db2d_pressure_Buchner2002_P1_digitized_trixi.csv"


def tutorial_case(name, dest):
    shutil.copytree(TUTORIALS / name / "system", dest / "system")
    shutil.copytree(TUTORIALS / name / "constant", dest / "constant")
    return dest


def function_object(case, cls):
    settings = read_case(case)
    fos = make_function_objects(settings.control.functions, settings.particles)
    (fo,) = [f for f in fos if isinstance(f, cls)]
    return fo


def assert_not_blank(path):
    import matplotlib.image

    assert path.is_file(), path
    image = matplotlib.image.imread(str(path))
    assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100
    assert image[..., :3].var() > 1e-3, f"{path} is blank"
    colours = np.unique((image[..., :3] * 255).round().reshape(-1, 3), axis=0)
    assert len(colours) > 20, f"{path} has {len(colours)} colours"


def test_dam_break_histories_and_reference(tmp_path):
    case = tutorial_case("damBreak", tmp_path / "damBreak")
    probes = function_object(case, Probes)
    probes.open(case, "0")
    t = np.arange(0.0, 1.75 + 1e-9, 1e-3)
    ts = t * math.sqrt(9.81 / 0.6)
    for time, tstar in zip(t, ts, strict=True):
        ramp = 0.55 * 1000 * 9.81 * 0.6 * (tstar > 2.5) * (1 - math.exp(-(tstar - 2.5) * 4))
        probes.files["p"].append(time, [ramp * (1 - 0.2 * k) for k in range(len(probes.points))])
    probes.close()
    # a forces function object's output, as it writes force.dat
    header = ["Force (N) of the fluid on (plate), per metre of depth"]
    with ColumnFile(
        case, "plateForces", "0", "force.dat", header, ["total_x", "total_y", "total_z"]
    ) as f:
        for time in t[::10]:
            f.append(time, [np.sin(8 * time), np.cos(5 * time), 0.0])
    args = ["-reference", str(BUCHNER)] if BUCHNER.is_file() else []
    out = run_program("josephinePlot", case, *args).stdout
    folder = case / "postProcessing"
    assert_not_blank(folder / "wallPressure" / "p.png")
    assert_not_blank(folder / "plateForces" / "force.dat.png")
    assert "postProcessing/wallPressure/p.png" in out
    if BUCHNER.is_file():
        assert_not_blank(folder / "wallPressure" / "p_reference.png")

    only = run_program("josephinePlot", case, "-function", "plateForces").stdout
    assert "plateForces/force.dat.png" in only and "wallPressure" not in only


def test_wave_gauges_against_linear_theory(tmp_path):
    case = tutorial_case("waveChannel", tmp_path / "waveChannel")
    gauges = function_object(case, WaveGauges)
    gauges.open(case, "0")
    omega, k, a = 2 * math.pi * 1.5, 2 * math.pi / 0.688, 0.0145
    for time in np.arange(0.0, 6.0 + 1e-9, 0.01):
        ramp = min(1.0, time / 2.0)
        gauges.files["eta"].append(time, list(ramp * a * np.cos(k * gauges.x - omega * time)))
    gauges.close()
    run_program("josephinePlot", case)
    assert_not_blank(case / "postProcessing" / "gauges" / "eta.png")
    assert_not_blank(case / "postProcessing" / "gauges" / "eta_theory.png")


def test_bad_reference_and_missing_output_are_clear_errors(tmp_path):
    case = tutorial_case("damBreak", tmp_path / "damBreak")
    code = (
        "import sys; sys.argv[0] = 'josephinePlot'; "
        "import josephine.utilities.josephinePlot as m; m.entry()"
    )
    result = subprocess.run(
        [sys.executable, "-c", code, "-case", str(case)], capture_output=True, text=True
    )
    assert result.returncode == 1 and "no function-object output" in result.stderr
    not_pressure = tmp_path / "front.csv"
    not_pressure.write_text("# columns: T, x_over_a\n0,1\n1,2\n")
    probes = function_object(case, Probes)
    probes.open(case, "0")
    probes.files["p"].append(0.0, [0.0] * len(probes.points))
    probes.close()
    result = subprocess.run(
        [sys.executable, "-c", code, "-case", str(case), "-reference", str(not_pressure)],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 1 and "p_over_rho_g_H" in result.stderr
    assert "Traceback" not in result.stderr


def rendering_unavailable() -> str | None:
    from josephine.analysis.render import offscreen_problem

    saved = dict(os.environ)
    try:
        return offscreen_problem()
    finally:
        os.environ.clear()
        os.environ.update(saved)


def test_render_of_the_latest_time(tmp_path):
    problem = rendering_unavailable()
    if problem is not None:
        pytest.skip(problem)
    case = tutorial_case("damBreak", tmp_path / "damBreak")
    rng = np.random.default_rng(3)
    for t, name in ((0.0, "0"), (0.5, "0.5")):
        n = 400
        y = np.column_stack(
            [rng.uniform(0, 1.2, n), rng.uniform(0, 0.6, n), rng.normal(0, 1, (n, 2)),
             1000 + rng.uniform(0, 5, n)]
        )  # fmt: skip
        particles = Particles(y, np.full(n, 0.2), np.zeros(n, np.int64), np.arange(n))
        write_particles(
            case / name, particles, np.zeros(n), binary=True, time=t, index=0, delta_t=1e-3
        )
    out = run_program("josephinePlot", case, "-render", "p").stdout
    assert "plots/p_0.5.png" in out
    assert_not_blank(case / "plots" / "p_0.5.png")
    assert not (case / "plots" / "p_0.png").exists()  # the latest time only, by default
    run_program("josephinePlot", case, "-render", "U", "-time", "0")
    assert_not_blank(case / "plots" / "U_0.png")


def test_unavailable_rendering_names_the_missing_libraries(monkeypatch):
    from josephine.analysis import render

    monkeypatch.delenv("VTK_DEFAULT_OPENGL_WINDOW", raising=False)
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.setattr(render, "_loads", lambda library: False)
    problem = render.offscreen_problem()
    assert "libEGL.so.1 is not installed" in problem and "libOSMesa.so.8" in problem
    assert "apt-get install" in problem and "\n" not in problem
