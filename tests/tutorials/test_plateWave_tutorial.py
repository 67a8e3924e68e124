"""The plateWave tutorial for a short time from a copy: the plate's forces are written during
the run, recomputed identically from the written times by josephineForces, and the no-slip
forcing holds the fluid at rest at the plate."""

import numpy as np
from casebuilder import copy_tutorial, run_program, set_entry
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

from josephine.boundaries.immersed import marker_velocities, transfer_weights
from josephine.case.settings import read_case
from josephine.io.functionobjectfiles import read_column_file
from josephine.io.particlefields import read_body_forcing, read_particles
from josephine.io.timedirs import list_times
from josephine.simulation.scene import Scene


def test_forces_during_the_run_and_afterwards(tmp_path):
    case = tmp_path / "plateWave"
    copy_tutorial("plateWave", case)
    set_entry(case / "system/particleDict", "resolution", "10")
    set_entry(case / "system/controlDict", "endTime", "0.6")
    set_entry(case / "system/controlDict", "writeInterval", "0.3")
    run_program("josephineParticles", case)
    run_program("josephineSolver", case)
    t, force = read_column_file(case / "postProcessing/plateForces/0/force.dat")
    _, moment = read_column_file(case / "postProcessing/plateForces/0/moment.dat")
    assert np.all(force[0] == 0.0) and len(t) == 61  # every 0.01 s, from 0 to 0.6
    # still water over a plate at rest: the forcing holds the hydrostatic pressure's
    # imbalance of the kernel across the plate, small against the plate's weight of water
    # above it (rho g B (H - hi) = 123 N/m)
    assert np.abs(force[1:, :2]).max() < 0.1 * 1000 * 9.81 * 0.125 * 0.1
    assert np.all(force[:, 2] == 0.0) and np.all(moment[:, :2] == 0.0)

    run_program("josephineForces", case, "-time", "0.3:0.6")
    # beside the run's record, never over it (tests/tutorials/test_post_processing.py)
    t_post, force_post = read_column_file(case / "postProcessing/plateForces/0.3/force_0.3.dat")
    _, moment_post = read_column_file(case / "postProcessing/plateForces/0.3/moment_0.3.dat")
    assert len(t_post) == 2
    for time, row, mrow in zip(t_post, force_post, moment_post, strict=True):
        k = np.argmin(np.abs(t - time))
        assert abs(t[k] - time) < 1e-12
        np.testing.assert_array_equal(row, force[k])
        np.testing.assert_array_equal(mrow, moment[k])

    # at the written time the fluid moves with the plate (at rest) at every marker
    settings = read_case(case)
    body = Scene.from_settings(settings).bodies[0]
    t_last, folder = list_times(case)[-1]
    p = read_particles(folder)
    x_m, written_force = read_body_forcing(folder)["plate"]
    np.testing.assert_array_equal(x_m, body.at(t_last)[0])
    candidates = np.arange(len(p))
    u = marker_velocities(*transfer_weights(x_m, p.y, candidates, body.weights), p.y, candidates)
    assert np.abs(u).max() < 1e-12

    # ParaView: the markers with their forces and the walls, as data sets of their own
    run_program("josephineToVTK", case, "-latestTime")

    def read(path):
        reader = vtkXMLPolyDataReader()
        reader.SetFileName(str(path))
        reader.Update()
        return reader.GetOutput()

    assert (case / "VTK/plateWave_plate.pvd").is_file()
    markers = read(case / f"VTK/plateWave_plate_{folder.name}.vtp")
    np.testing.assert_array_equal(vtk_to_numpy(markers.GetPoints().GetData())[:, :2], x_m)
    np.testing.assert_array_equal(
        vtk_to_numpy(markers.GetPointData().GetArray("F"))[:, :2], written_force
    )
    walls = read(case / f"VTK/plateWave_walls_{folder.name}.vtp")
    assert walls.GetNumberOfLines() == 3  # piston, end, bottom
    ends = vtk_to_numpy(walls.GetPoints().GetData())[:, :2].reshape(3, 2, 2)
    piston_x = ends[0, :, 0]  # a vertical segment, displaced by x_b(t), |x_b| < a
    assert np.allclose(piston_x, piston_x[0]) and abs(piston_x[0]) < 0.01
