"""josephineConvergence on the dam break at two coarse resolutions: each run's errors against
Buchner's P1 are those of the dam-break scoring, the table and the picture are written."""

import numpy as np
from casebuilder import REFDATA, copy_tutorial, run_program
from matplotlib.image import imread

from josephine.analysis.cases import dambreak_of_case
from josephine.case.settings import read_case

REFERENCE = REFDATA / "db2d_pressure_Buchner2002_P1_digitized_trixi.csv"


def test_dambreak_error_against_run_time(tmp_path):
    case = copy_tutorial("damBreak", tmp_path / "damBreak")
    done = run_program(
        "josephineConvergence", case, "-resolutions", "(6 8)", "-reference", str(REFERENCE)
    )
    assert "order" in done.stdout
    rows = np.loadtxt(case / "convergence/errors.dat", comments="#")
    assert rows.shape == (2, 7) and list(rows[:, 0]) == [6, 8]
    assert np.allclose(rows[:, 1], 0.6 / rows[:, 0])  # dx = H / resolution
    assert np.all(rows[:, 3] > 0)  # wall times
    for row in rows:
        run = case / "convergence" / str(int(row[0]))
        _, score, ref = dambreak_of_case(run, read_case(run), REFERENCE)
        np.testing.assert_allclose(
            row[4:],
            [abs(score.arrival - ref.arrival), abs(score.plateau / ref.plateau - 1), score.rms],
            rtol=1e-5,
        )
    picture = imread(case / "convergence/errors.png")
    assert picture.std() > 0 and len(np.unique(picture.reshape(-1, picture.shape[-1]), axis=0)) > 20
