"""josephineToVTK's files read back through VTK's own readers and through pyvista give the
values of the time directories, for times whose particle counts differ."""

import shutil
from pathlib import Path

import numpy as np
from casebuilder import run_program

from josephine.io.particlefields import read_particles, write_particles
from josephine.particles.state import Particles

TUTORIAL = Path(__file__).resolve().parents[2] / "tutorials" / "damBreak"


def particles(n, seed):
    rng = np.random.default_rng(seed)
    y = rng.uniform(0, 1, (n, 5))
    y[:, 4] = 1000 + y[:, 4]
    return Particles(
        y=y,
        m=rng.uniform(0.1, 0.2, n),
        kind=np.zeros(n, np.int64),
        id=np.arange(n, dtype=np.int64) + 7,
    )


def test_vtk_round_trip_with_changing_particle_count(tmp_path):
    case = tmp_path / "case"
    shutil.copytree(TUTORIAL / "system", case / "system")
    shutil.copytree(TUTORIAL / "constant", case / "constant")
    for k, (t, n) in enumerate([(0.0, 50), (0.5, 37), (1.0, 61)]):
        name = "0" if t == 0 else f"{t:g}"
        write_particles(
            case / name,
            particles(n, k),
            np.full(n, float(k)),
            binary=True,
            time=t,
            index=k,
            delta_t=1e-3,
        )
    run_program("josephineToVTK", case)

    import pyvista
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

    pvd = case / "VTK" / "case.pvd"
    assert pvd.is_file() and (case / "VTK" / "case.vtp.series").is_file()
    reader = pyvista.get_reader(str(pvd))
    assert np.allclose(reader.time_values, [0.0, 0.5, 1.0])
    for k, name in enumerate(["0", "0.5", "1"]):
        expected = read_particles(case / name)
        vtk_reader = vtkXMLPolyDataReader()
        vtk_reader.SetFileName(str(case / "VTK" / f"case_{name}.vtp"))
        vtk_reader.Update()
        poly = vtk_reader.GetOutput()
        assert poly.GetNumberOfPoints() == len(expected)
        xyz = vtk_to_numpy(poly.GetPoints().GetData())
        np.testing.assert_array_equal(xyz[:, :2], expected.y[:, :2])
        u = vtk_to_numpy(poly.GetPointData().GetArray("U"))
        np.testing.assert_array_equal(u[:, :2], expected.y[:, 2:4])
        np.testing.assert_array_equal(vtk_to_numpy(poly.GetPointData().GetArray("id")), expected.id)
        reader.set_active_time_point(k)
        mesh = reader.read()[0]  # the collection reader gives one block per part
        np.testing.assert_array_equal(mesh.point_data["rho"], expected.y[:, 4])
        np.testing.assert_array_equal(mesh.point_data["m"], expected.m)


def test_fields_option_limits_the_point_data(tmp_path):
    import subprocess
    import sys

    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

    case = tmp_path / "case"
    shutil.copytree(TUTORIAL / "system", case / "system")
    shutil.copytree(TUTORIAL / "constant", case / "constant")
    write_particles(
        case / "0", particles(20, 0), np.zeros(20), binary=True, time=0.0, index=0, delta_t=1e-3
    )
    run_program("josephineToVTK", case, "-fields", "(U p)")
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(str(case / "VTK" / "case_0.vtp"))
    reader.Update()
    data = reader.GetOutput().GetPointData()
    assert [data.GetArrayName(i) for i in range(data.GetNumberOfArrays())] == ["U", "p"]
    assert reader.GetOutput().GetNumberOfPoints() == 20

    code = (
        "import sys; sys.argv[0] = 'josephineToVTK'; "
        "import josephine.utilities.josephineToVTK as m; m.entry()"
    )
    result = subprocess.run(
        [sys.executable, "-c", code, "-case", str(case), "-fields", "(U pressure)"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 1
    assert "unknown field 'pressure'" in result.stderr and "Traceback" not in result.stderr
