"""josephineForces: the forces and moments on the immersed bodies over written times, from the
marker forcing each time directory holds (`<time>/bodies/<name>/`), with the code of the
solver's forces function object (`josephine.simulation.functionobjects.Forces`).

Writes postProcessing/<name>/<firstSelectedTime>/force.dat and moment.dat, as the solver
would have at those times.
"""

from __future__ import annotations

from josephine.cli.args import run_program
from josephine.cli.overtimes import over_written_times
from josephine.io.particlefields import read_body_forcing


def sample(forces, t, folder, scene) -> None:
    written = read_body_forcing(folder)
    bodies = {b.name: b for b in scene.bodies}
    for fo in forces:
        forcing = {}
        for name in fo.bodies:
            x = bodies[name].at(t)[0]
            # a time without forcing (the initial one) has none yet: zero, as in the run
            forcing[name] = written.get(name, (x, 0.0 * x))
        fo.record(t, forcing, bodies[fo.bodies[0]].at(t)[2])


def main() -> int:
    return over_written_times(
        "josephineForces",
        "Forces and moments of the fluid on the immersed bodies over written times.",
        ("forces",),
        sample,
    )


def entry() -> None:
    run_program(main, "josephineForces")
