"""josephineConvergence on the dam break at two coarse resolutions: each run's errors against
Buchner's P1 are those of the dam-break scoring, the table and the picture are written."""

import numpy as np
import pytest
from casebuilder import REFDATA, TUTORIALS, copy_tutorial, run_program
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


def test_two_scheme_files_side_by_side(tmp_path):
    """-schemes runs the resolutions once for each file of system/ named, as sphSchemes (the
    tutorial's and the paper's, which it ships beside): one block of rows each in errors.dat,
    in the order given, and each block the errors of its own runs (whose sphSchemes is that
    file)."""
    case = copy_tutorial("damBreak", tmp_path / "damBreak")
    done = run_program(
        "josephineConvergence",
        case,
        "-resolutions",
        "(6 8)",
        "-reference",
        str(REFERENCE),
        "-schemes",
        "(sphSchemes sphSchemes.paper)",
    )
    text = (case / "convergence/errors.dat").read_text()
    blocks = text.split("\n\n\n")
    assert len(blocks) == 2 and "# schemes sphSchemes\n" in blocks[0]
    assert blocks[1].startswith("# schemes sphSchemes.paper\n")
    assert done.stdout.count("order") == 6
    for block, name in zip(blocks, ("sphSchemes", "sphSchemes.paper"), strict=True):
        rows = np.loadtxt(block.splitlines(), comments="#")
        assert rows.shape == (2, 7) and list(rows[:, 0]) == [6, 8]
        for row in rows:
            run = case / "convergence" / name / str(int(row[0]))
            assert (run / "system/sphSchemes").read_text() == (case / "system" / name).read_text()
            _, score, ref = dambreak_of_case(run, read_case(run), REFERENCE)
            np.testing.assert_allclose(row[6], score.rms, rtol=1e-5)
    a, b = (np.loadtxt(block.splitlines(), comments="#") for block in blocks)
    assert not np.array_equal(a[:, 4:], b[:, 4:])  # the two schemes differ
    assert imread(case / "convergence/errors.png").std() > 0


def test_schemes_file_errors_name_the_file(tmp_path):
    """A file -schemes names that is missing, or has a bad entry: a clear error naming that
    file (and the line), before anything runs."""
    case = copy_tutorial("damBreak", tmp_path / "damBreak")
    args = ("-resolutions", "(6 8)", "-reference", str(REFERENCE))
    with pytest.raises(AssertionError, match=r"no file 'sphSchemes\.other' in the case's system/"):
        run_program("josephineConvergence", case, *args, "-schemes", "(sphSchemes.other)")
    bad = case / "system/sphSchemes.bad"
    bad.write_text((case / "system/sphSchemes").read_text() + "densityFlux antuono;\n")
    with pytest.raises(AssertionError) as err:
        run_program("josephineConvergence", case, *args, "-schemes", "(sphSchemes.bad)")
    assert "sphSchemes.bad:" in str(err.value) and "densityFlux" in str(err.value)
    assert not (case / "convergence/sphSchemes.bad/8").exists()


def test_the_tutorials_alternative_schemes_files_are_valid(tmp_path):
    """Each system/sphSchemes.<name> a tutorial ships for -schemes reads as its sphSchemes."""
    shipped = sorted(TUTORIALS.glob("*/system/sphSchemes.*"))
    assert {p.parent.parent.name for p in shipped} >= {"damBreak", "waveChannel"}
    for path in shipped:
        tutorial = path.parent.parent.name
        case = copy_tutorial(tutorial, tmp_path / tutorial / path.name)
        (case / "system/sphSchemes").write_text(path.read_text())
        schemes = read_case(case).schemes
        assert f"densityFlux     {schemes.density_flux};" in path.read_text(), path
