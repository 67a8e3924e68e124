"""josephineParticles: fill the fluid regions of system/particleDict with particles on a
lattice, in hydrostatic equilibrium, and write them as the case's 0/ time directory."""

from __future__ import annotations

import shutil

from josephine.case.settings import read_particles, read_physical
from josephine.cli.args import ProgramArguments, run_program
from josephine.cli.log import banner, end_banner
from josephine.io.particlefields import write_particles
from josephine.particles.generate import generate_particles
from josephine.physics.eos import pressure_of, tait_eos


def main() -> int:
    args = ProgramArguments(
        "josephineParticles",
        "Generate the fluid particles of system/particleDict and write them to 0/.",
    )
    args.add_flag("-ascii", help="write the fields as text instead of binary")
    opts = args.parse()
    case = opts.case
    print(banner("josephineParticles", str(case)))
    particles_settings = read_particles(case)
    physical = read_physical(case)
    particles = generate_particles(particles_settings.regions, particles_settings.dx, physical)
    for region in particles_settings.regions:
        print(f"Region {region.name}: {region.shape} {region.points}")
    zero = case / "0"
    if zero.exists():
        shutil.rmtree(zero)
    p = pressure_of(tait_eos(physical.rho0, physical.c0), particles.y)
    write_particles(zero, particles, p, binary=not opts.ascii, time=0.0, index=0, delta_t=0.0)
    print(f"Wrote {len(particles)} particles (dx = {particles_settings.dx:g} m) to {zero}/")
    print(end_banner())
    return 0


def entry() -> None:
    run_program(main, "josephineParticles")
