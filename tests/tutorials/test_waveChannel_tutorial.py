"""The waveChannel tutorial for a few steps from a copy: the piston starts the wave, the gauges
are written during the run and recomputed identically from the written times."""

import numpy as np
from casebuilder import copy_tutorial, run_program, set_entry

from josephine.io.functionobjectfiles import read_column_file


def test_gauges_during_the_run_and_afterwards(tmp_path):
    case = tmp_path / "waveChannel"
    copy_tutorial("waveChannel", case)
    set_entry(case / "system/particleDict", "resolution", "10")
    set_entry(case / "system/controlDict", "endTime", "0.6")
    set_entry(case / "system/controlDict", "writeInterval", "0.3")
    run_program("josephineParticles", case)
    run_program("josephineSolver", case)
    t, eta = read_column_file(case / "postProcessing/gauges/0/eta")
    dx = 0.3 / 10
    # still water at the start: the surface found within a quarter spacing of its level
    assert np.abs(eta[0]).max() < dx / 4
    # the piston (x_b = -2.5 mm at 0.6 s, half-way up its start-up ramp) has moved the surface
    # near it, and nothing has reached the far end yet
    assert abs(eta[-1, 0]) > 5e-4 and np.abs(eta[-1, -5:]).max() < dx / 4
    run_program("josephineProbes", case, "-time", "0.3:0.6")
    # beside the run's record, never over it (tests/tutorials/test_post_processing.py)
    t_post, eta_post = read_column_file(case / "postProcessing/gauges/0.3/eta_0.3")
    for time, row in zip(t_post, eta_post, strict=True):
        k = np.argmin(np.abs(t - time))
        assert abs(t[k] - time) < 1e-12
        np.testing.assert_array_equal(row, eta[k])
