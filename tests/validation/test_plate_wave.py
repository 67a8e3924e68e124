"""The plate under waves (the paper's section 4.3, tutorials/plateWave) at its default 20
particles over the depth, the full 14 s: the reflection coefficient against the paper's
0.13, and the loads against the waves above the plate as the paper describes them."""

from casebuilder import copy_tutorial, run_program

from josephine.analysis.cases import channel_of_case, loads_of_case
from josephine.case.settings import read_case


def test_plate_reflection_and_loads(tmp_path):
    case = copy_tutorial("plateWave", tmp_path / "plateWave")
    run_program("josephineParticles", case)
    run_program("josephineSolver", case)
    settings = read_case(case)
    channel = channel_of_case(case, settings, periods=10)
    _, _, loads = loads_of_case(case, settings, periods=10)
    print(f"\nplateWave 20: K_R {channel.reflection:.3f}; {loads.report()}")
    # Measured 0.126 at 20 particles over the depth, 0.123 at 30 and 0.128 at 40 (least
    # squares over the 13 gauges, see the closing note of issue 4), against the paper's 0.13
    # from 1.6 million particles. Runs that differ by round-off only (the kernel's exp, a
    # fresh or a cached compilation) gave 0.109, 0.120 and 0.126 at 20: the violent
    # free-surface flow amplifies round-off, and K_R from 10 periods carries that scatter
    # (+-0.01); the absorber's own reflection (0.012 without the plate) adds to or takes
    # from the plate's with its phase. Hence 0.04.
    assert abs(channel.reflection - 0.13) < 0.04
    # Under a crest the fluid pushes the plate down (the dynamic pressure is larger above
    # it): the lift of the fluid on the plate is at its minimum with the crests, i.e. the
    # paper's forcing on the fluid, of the opposite sign, at its maximum (measured -168 deg).
    assert abs(loads.lift_phase) > 150.0
    assert loads.lift_at_crests < -0.7 * loads.lift_amplitude
    assert loads.lift_at_troughs > 0.7 * loads.lift_amplitude
    # Drag in quadrature with the elevation, so near zero at crests and troughs: measured
    # -86 deg at 20 particles over the depth, -83 at 30, -77 at 40 (the in-phase, viscous
    # part grows as the plate's diffuse thickness shrinks); 30 deg bounds that. Its
    # amplitude is 0.19-0.21 of the lift's at 20, 0.15 at 30, 0.12 at 40: not yet the
    # paper's order of magnitude below at this resolution, because the forcing spreads the
    # plate over the transfer radius (2 dx either side), a thickness that shrinks with dx.
    # 0.25 bounds what is measured here.
    assert abs(abs(loads.drag_phase) - 90.0) < 30.0
    assert loads.drag_amplitude < 0.25 * loads.lift_amplitude
