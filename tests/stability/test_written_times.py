"""Written times: two times that round alike at timePrecision get folders of their own (the
precision is raised, as OpenFOAM does, and the log says so), and no sliver of a step is left
before the end time."""

import pytest
from stability_runs import Stopwatch, Watch, fresh, run_watched, tank_case

from josephine.io.timedirs import list_times, read_time_state

WIDTH, DEPTH, DX, C0 = 0.4, 0.2, 0.02, 20.0


def tank(root, end_time, **control):
    case = tank_case(
        root,
        width=WIDTH,
        depth=DEPTH,
        dx=DX,
        end_time=end_time,
        c0=C0,
        control={"writeInterval": 0.1, **control},
    )
    return fresh(case)


def test_times_that_round_alike_are_written_apart(tmp_path):
    with Stopwatch("writes at 0.1 and 0.104 s at timePrecision 2") as sw:
        # at 2 digits 0.104 is named 0.1, the folder of the write at 0.1
        case = tank(tmp_path / "tank", 0.104, timePrecision=2)
        log = []
        _, summary = run_watched(case, log_lines=log)
        assert summary.written == ["0.1", "0.104"]
        assert [(t, p.name) for t, p in list_times(case)] == [
            (0.0, "0"),
            (0.1, "0.1"),
            (0.104, "0.104"),
        ]
        assert read_time_state(case / "0.1")[0] == 0.1  # t = 0.1 kept, not overwritten
        assert read_time_state(case / "0.104")[0] == 0.104
        warning = (
            "Increased the timePrecision from 2 to 3 to distinguish between timeNames at time 0.104"
        )
        assert warning in log
        sw.outcome = f"written {' '.join(summary.written)}"


def test_no_sliver_of_a_step_before_the_end_time(tmp_path):
    with Stopwatch("endTime 1e-6 s after the write at 0.1 s") as sw:
        end = 0.1 + 1e-6
        case = tank(tmp_path / "tank", end)
        watch = Watch()
        _, summary = run_watched(case, watch)
        dt = watch.array("dt")
        # the step that would have ended at 0.1 reaches the end time 1e-6 s later: no last
        # step of 1e-6 s (a hundredth of a percent of the step before it)
        assert watch.t[-1] == pytest.approx(end, rel=1e-12)
        assert dt[-1] > 0.99 * dt[-2]
        assert summary.written == ["0.100001"]  # the write due at 0.1 fires at the end
        sw.outcome = f"last steps {dt[-2]:.3g} s and {dt[-1]:.3g} s to t = {watch.t[-1]:.9g} s"
