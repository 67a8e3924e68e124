"""The solver's `vtk` function object: ParaView files written during the run, read back through
VTK's own reader and through pyvista, hold the values of the written time directories; a
restart continues the collection; with the solver's particles every field is written, as
josephineToVTK writes it."""

from pathlib import Path

import numpy as np
from casebuilder import copy_tutorial, run_program, set_entry

from josephine.case.settings import read_case
from josephine.io.fields import read_field
from josephine.io.particlefields import read_particles
from josephine.io.timedirs import list_times
from josephine.physics.interpolation import Sampler
from josephine.simulation.functionobjects import VTKOutput, make_function_objects
from josephine.simulation.scene import Scene

VTK_ENTRY = """functions
{
    paraview
    {
        type            vtk;
        writeControl    adjustableRunTime;
        writeInterval   0.01;
    }
"""


def vtk_case(dest: Path, end_time: float) -> Path:
    case = copy_tutorial("damBreak", dest)
    set_entry(case / "system/particleDict", "resolution", "10")
    set_entry(case / "system/controlDict", "endTime", f"{end_time:g}")
    set_entry(case / "system/controlDict", "writeInterval", "0.02")
    control = case / "system/controlDict"
    text = control.read_text()
    assert text.count("functions\n{\n") == 1
    control.write_text(text.replace("functions\n{\n", VTK_ENTRY))
    return case


def read_vtp(path: Path) -> dict[str, np.ndarray]:
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

    reader = vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    poly = reader.GetOutput()
    data = poly.GetPointData()
    out = {
        data.GetArrayName(i): vtk_to_numpy(data.GetArray(i))
        for i in range(data.GetNumberOfArrays())
    }
    out["x"] = vtk_to_numpy(poly.GetPoints().GetData())
    out["TimeValue"] = vtk_to_numpy(poly.GetFieldData().GetArray("TimeValue"))
    return out


def assert_same_as_time_directory(arrays: dict, time_dir: Path) -> None:
    expected = read_particles(time_dir)
    assert len(arrays["x"]) == len(expected)
    np.testing.assert_array_equal(arrays["x"][:, :2], expected.y[:, :2])
    np.testing.assert_array_equal(arrays["x"][:, 2], 0.0)
    np.testing.assert_array_equal(arrays["U"][:, :2], expected.y[:, 2:4])
    np.testing.assert_array_equal(arrays["rho"], expected.y[:, 4])
    np.testing.assert_array_equal(arrays["p"], read_field(time_dir / "p"))
    # from the neighbourhood the mass is V rho: equal to round-off
    np.testing.assert_allclose(arrays["m"], expected.m, rtol=1e-15)
    for name in ("id", "kind"):  # written where the solver hands over its particles
        if name in arrays:
            np.testing.assert_array_equal(arrays[name], getattr(expected, name))


def test_vtk_files_during_the_run_and_after_a_restart(tmp_path):
    case = vtk_case(tmp_path / "damBreak", end_time=0.04)
    run_program("josephineParticles", case)
    run_program("josephineSolver", case, env={"NUMBA_NUM_THREADS": "1"})

    import pyvista

    pvd = case / "VTK" / "damBreak.pvd"
    assert (case / "VTK" / "damBreak.vtp.series").is_file()
    assert np.allclose(pyvista.get_reader(str(pvd)).time_values, [0, 0.01, 0.02, 0.03, 0.04])
    for t, time_dir in list_times(case):
        arrays = read_vtp(case / "VTK" / f"damBreak_{time_dir.name}.vtp")
        assert arrays["TimeValue"][0] == t
        assert_same_as_time_directory(arrays, time_dir)

    set_entry(case / "system/controlDict", "endTime", "0.06")
    run_program("josephineSolver", case, env={"NUMBA_NUM_THREADS": "1"})
    reader = pyvista.get_reader(str(pvd))
    times = [0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06]
    assert np.allclose(reader.time_values, times)  # the earlier times are still listed
    reader.set_active_time_point(len(times) - 1)
    mesh = reader.read()[0]
    expected = read_particles(case / "0.06")
    np.testing.assert_array_equal(mesh.point_data["rho"], expected.y[:, 4])
    np.testing.assert_array_equal(np.asarray(mesh.points)[:, :2], expected.y[:, :2])
    assert_same_as_time_directory(read_vtp(case / "VTK" / "damBreak_0.06.vtp"), case / "0.06")


def test_with_the_solver_particles_the_files_are_josephineToVTKs(tmp_path):
    case = vtk_case(tmp_path / "damBreak", end_time=0.04)
    run_program("josephineParticles", case)
    run_program("josephineToVTK", case)
    by_converter = read_vtp(case / "VTK" / "damBreak_0.vtp")

    settings = read_case(case)
    (fo,) = [
        f
        for f in make_function_objects(settings.control.functions, settings.particles)
        if isinstance(f, VTKOutput)
    ]
    fo.open(case, "0")
    scene = Scene.from_settings(settings)
    particles = read_particles(case / "0")
    particles.reorder(np.random.default_rng(1).permutation(len(particles)))  # any order
    sampler = Sampler(scene.neighbourhood(particles.y, particles.m, 0.0), scene.kernel)
    fo.execute(0.0, sampler, scene, particles=particles)
    by_function_object = read_vtp(case / "VTK" / "damBreak_0.vtp")
    order = np.argsort(by_function_object["id"])
    reference = np.argsort(by_converter["id"])
    assert set(by_function_object) == set(by_converter)
    for name, values in by_converter.items():
        if name == "TimeValue":
            np.testing.assert_array_equal(by_function_object[name], values)
        else:
            np.testing.assert_array_equal(by_function_object[name][order], values[reference])
