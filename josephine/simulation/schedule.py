"""When to write: OpenFOAM's writeControl / writeInterval for time directories and function
objects alike.

| writeControl      | writeInterval | fires                                                  |
|-------------------|---------------|--------------------------------------------------------|
| timeStep          | n (steps)     | every n-th step                                        |
| runTime           | T (s)         | at the first step reaching each multiple of T          |
| adjustableRunTime | T (s)         | at each multiple of T exactly (the time step shortens) |

Event times are multiples of T counted from t = 0, so a restarted run keeps the same ones.
A step that would stop a sliver short of the end time or of an adjustableRunTime event is
stretched to reach it (`stretch_over_sliver`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

# Relative tolerance on event times, against round-off in t = sum of dt.
TIME_TOLERANCE = 1e-9

# What is left to a stop (an event or the end time) after a step is taken in that step when it
# is less than this fraction of the step: a step 1 % longer stays well inside the stability
# limits, whose factors (maxCo 0.2 to 0.4, viscousNumber 0.125, forceNumber 0.25) leave far
# more margin, and it spares a step of a few ulps to a few hundredths of dt that costs a whole
# right-hand side and names a time nearly equal to the one before it.
SLIVER = 0.01


@dataclass
class Schedule:
    control: str
    interval: float

    def __post_init__(self):
        self._next = math.inf

    def start(self, t: float) -> None:
        """Begin at time t (the start of a run): the first event is after t."""
        if self.control != "timeStep":
            self._next = self._following(t)

    def _following(self, t: float) -> float:
        k = math.floor(t / self.interval * (1.0 + TIME_TOLERANCE) + TIME_TOLERANCE)
        return (k + 1) * self.interval

    def due(self, t: float, step: int) -> bool:
        """Whether the event fires at time t, step index `step`; advances if it does."""
        if self.control == "timeStep":
            return step % int(self.interval) == 0
        if t >= self._next * (1.0 - TIME_TOLERANCE) - TIME_TOLERANCE * self.interval:
            self._next = self._following(t)
            return True
        return False

    def next_stop(self, t: float) -> float:
        """The first time after t that steps must hit exactly: the adjustableRunTime event
        after t (within the tolerance), or infinity for the other controls."""
        if self.control != "adjustableRunTime":
            return math.inf
        return self._following(t)

    def limit_step(self, t: float, dt: float) -> float:
        """The time step shortened so that an adjustableRunTime event is hit exactly: the
        remaining interval is split into equal steps no longer than dt."""
        if self.control != "adjustableRunTime":
            return dt
        remaining = self._next - t
        if remaining <= 0.0:
            return dt
        return remaining / math.ceil(remaining / dt * (1.0 - TIME_TOLERANCE))


def stretch_over_sliver(t: float, dt: float, end: float, schedules: list[Schedule]) -> float:
    """The step dt from t, stretched to the next stop (`end` or an adjustableRunTime event of
    `schedules`) when it would end less than `SLIVER` dt short of it; the events it steps over
    then fire at that stop."""
    reached = t + dt
    if reached >= end * (1.0 - TIME_TOLERANCE):
        return dt
    stop = min([end] + [s.next_stop(reached) for s in schedules])
    return stop - t if stop - reached < SLIVER * dt else dt
