"""When to write: OpenFOAM's writeControl / writeInterval for time directories and function
objects alike.

| writeControl      | writeInterval | fires                                                  |
|-------------------|---------------|--------------------------------------------------------|
| timeStep          | n (steps)     | every n-th step                                        |
| runTime           | T (s)         | at the first step reaching each multiple of T          |
| adjustableRunTime | T (s)         | at each multiple of T exactly (the time step shortens) |

Event times are multiples of T counted from t = 0, so a restarted run keeps the same ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

# Relative tolerance on event times, against round-off in t = sum of dt.
TIME_TOLERANCE = 1e-9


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

    def limit_step(self, t: float, dt: float) -> float:
        """The time step shortened so that an adjustableRunTime event is hit exactly: the
        remaining interval is split into equal steps no longer than dt."""
        if self.control != "adjustableRunTime":
            return dt
        remaining = self._next - t
        if remaining <= 0.0:
            return dt
        return remaining / math.ceil(remaining / dt * (1.0 - TIME_TOLERANCE))
