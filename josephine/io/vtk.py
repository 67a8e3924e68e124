"""ParaView output: one `.vtp` (VTK XML PolyData: binary, appended, zlib-compressed) per
written time, with every particle field, and a `.pvd` collection plus a `.series` file so
that ParaView opens the run as one time series (the particle count may change between
times). Written with the `vtk` package's own XML writer, atomically.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from josephine.io.atomic import atomic_path, atomic_write_text
from josephine.particles.state import POSITION, RHO, VELOCITY, Particles


def _array(name: str, values: np.ndarray):
    from vtkmodules.util.numpy_support import numpy_to_vtk

    data = numpy_to_vtk(np.ascontiguousarray(values), deep=True)
    data.SetName(name)
    return data


def write_vtp(path: Path, particles: Particles, pressure: np.ndarray, time: float) -> None:
    """The particles of one time as a .vtp file (vertices with point data)."""
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter

    y = particles.y
    n = len(y)
    xyz = np.zeros((n, 3))
    xyz[:, :2] = y[:, POSITION]
    points = vtkPoints()
    points.SetData(_array("x", xyz))
    cells = vtkCellArray()
    offsets = np.arange(n + 1, dtype=np.int64)
    connectivity = np.arange(n, dtype=np.int64)
    cells.SetData(_array("offsets", offsets), _array("connectivity", connectivity))
    poly = vtkPolyData()
    poly.SetPoints(points)
    poly.SetVerts(cells)
    velocity = np.zeros((n, 3))
    velocity[:, :2] = y[:, VELOCITY]
    data = poly.GetPointData()
    for name, values in (
        ("U", velocity),
        ("p", pressure),
        ("rho", y[:, RHO]),
        ("m", particles.m),
        ("kind", particles.kind),
        ("id", particles.id),
    ):
        data.AddArray(_array(name, values))
    data.SetActiveVectors("U")
    data.SetActiveScalars("p")
    field = _array("TimeValue", np.array([time]))
    poly.GetFieldData().AddArray(field)
    writer = vtkXMLPolyDataWriter()
    writer.SetInputData(poly)
    writer.SetDataModeToAppended()
    writer.SetCompressorTypeToZLib()
    writer.EncodeAppendedDataOff()
    with atomic_path(path) as tmp:
        writer.SetFileName(str(tmp))
        if writer.Write() != 1:
            raise OSError(f"vtk could not write {path}")


def write_collection(folder: Path, name: str, entries: list[tuple[float, str]]) -> None:
    """`<name>.pvd` and `<name>.vtp.series` listing (time, file) in time order."""
    entries = sorted(entries)
    rows = "\n".join(
        f'    <DataSet timestep="{t!r}" group="" part="0" file="{f}"/>' for t, f in entries
    )
    atomic_write_text(
        folder / f"{name}.pvd",
        '<?xml version="1.0"?>\n<VTKFile type="Collection" version="1.0">\n  <Collection>\n'
        f"{rows}\n  </Collection>\n</VTKFile>\n",
    )
    series = {"file-series-version": "1.0", "files": [{"name": f, "time": t} for t, f in entries]}
    atomic_write_text(folder / f"{name}.vtp.series", json.dumps(series, indent=1) + "\n")
