"""Function objects: what `functions { }` in system/controlDict asks the solver to do while it
runs, and what the post-processing programs do over written times with the same code.

Each type reads its own keywords (a Usage table in its docstring), executes on its own
schedule and writes under postProcessing/<name>/<startTime>/.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from josephine.case.reader import DictReader
from josephine.case.settings import WRITE_CONTROLS, FunctionObjectSettings
from josephine.io.functionobjectfiles import ColumnFile, probe_header
from josephine.neighbours.celllist import WP, WRHO, WU, WV, Neighbourhood
from josephine.physics.interpolation import interpolate
from josephine.simulation.scene import Scene
from josephine.simulation.schedule import Schedule

PROBE_FIELDS = {"p": (WP,), "rho": (WRHO,), "U": (WU, WV)}


def read_schedule(r: DictReader) -> Schedule:
    control = r.word("writeControl", WRITE_CONTROLS, "timeStep")
    if control == "timeStep":
        return Schedule(control, float(r.integer("writeInterval", 1, minimum=1)))
    return Schedule(control, r.scalar("writeInterval", positive=True))


class Probes:
    """Fields interpolated at fixed points (`josephine.physics.interpolation`), written as
    OpenFOAM's probes write them: postProcessing/<name>/<startTime>/<field>.

    | keyword        | meaning                                            | default  |
    |----------------|----------------------------------------------------|----------|
    | type           | probes                                             | required |
    | fields         | any of (p rho U)                                   | required |
    | probeLocations | ((x y z) ...) (m)                                  | required |
    | writeControl   | timeStep, runTime or adjustableRunTime             | timeStep |
    | writeInterval  | steps or seconds between samples                   | 1        |
    """

    def __init__(self, fo: FunctionObjectSettings, case: Path, start_time_name: str):
        r = fo.reader
        self.name = fo.name
        self.fields = r.words("fields")
        for f in self.fields:
            if f not in PROBE_FIELDS:
                raise r.error("fields", f"probes can sample {', '.join(PROBE_FIELDS)}, not '{f}'")
        locations = np.array(r.vectors("probeLocations"), dtype=float)
        if locations.shape[1] == 3 and np.any(locations[:, 2] != 0.0):
            raise r.error("probeLocations", "probe locations must have z = 0 in 2D runs")
        self.points = np.ascontiguousarray(locations[:, :2])
        self.schedule = read_schedule(r)
        r.finish()
        header, columns = probe_header(np.column_stack([self.points, np.zeros(len(self.points))]))
        self.columns = np.array([c for f in self.fields for c in PROBE_FIELDS[f]], dtype=np.int64)
        self.files = {
            f: ColumnFile(case, self.name, start_time_name, f, header, columns) for f in self.fields
        }

    def execute(self, t: float, nb: Neighbourhood, scene: Scene) -> None:
        values = np.empty((len(self.points), len(self.columns)))
        interpolate(nb, scene.kernel, self.points, self.columns, values)
        q = 0
        for f in self.fields:
            width = len(PROBE_FIELDS[f])
            block = values[:, q : q + width]
            q += width
            if width == 1:
                self.files[f].append(t, list(block[:, 0]))
            else:
                self.files[f].append(t, [(*row, 0.0) for row in block])

    def close(self) -> None:
        for f in self.files.values():
            f.close()


FUNCTION_OBJECT_TYPES = {"probes": Probes}


def make_function_objects(
    functions: list[FunctionObjectSettings], case: Path, start_time_name: str
) -> list:
    out = []
    for fo in functions:
        cls = FUNCTION_OBJECT_TYPES.get(fo.type)
        if cls is None:
            raise fo.reader.error(
                "type",
                f"unknown function object type '{fo.type}'; known: "
                f"{', '.join(FUNCTION_OBJECT_TYPES)}",
            )
        out.append(cls(fo, case, start_time_name))
    return out
