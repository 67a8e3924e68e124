"""Loads on a submerged body against the waves above it: what the paper's figure 6(b) shows
(lift maxima with the crests above the plate's centre, minima with the troughs, drag an order
of magnitude below the lift and near zero at crests and troughs).

Over the last whole wave periods of the records: the first-harmonic amplitudes of lift (Fy)
and drag (Fx), the phase of the lift's fundamental relative to the elevation's (0: maxima at
the crests), and the loads sampled at each period's crest and trough of eta, about their
means (the constants of the same least-squares fits).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from josephine.analysis.waves import fit_harmonic, whole_periods


@dataclass(frozen=True)
class WaveLoads:
    periods: int
    eta_amplitude: float  # first harmonic of eta above the body (m)
    lift_amplitude: float  # first harmonic of Fy (N/m)
    drag_amplitude: float  # first harmonic of Fx (N/m)
    lift_phase: float  # phase of the lift's fundamental after eta's (degrees, -180..180)
    drag_phase: float  # the same for the drag (+-90: zero at crests and troughs)
    lift_at_crests: float  # mean Fy at the crests of eta, minus the mean Fy (N/m)
    lift_at_troughs: float  # mean Fy at the troughs, minus the mean Fy (N/m)
    drag_at_crests_troughs: float  # mean |Fx - mean Fx| at crests and troughs (N/m)
    mean_lift: float
    mean_drag: float

    def report(self) -> str:
        ratio = self.drag_amplitude / self.lift_amplitude if self.lift_amplitude else math.nan
        return (
            f"over the last {self.periods} periods: eta amplitude {self.eta_amplitude:.4g} m; "
            f"lift amplitude {self.lift_amplitude:.4g} N/m, phase {self.lift_phase:+.0f} deg "
            f"after the crests (at crests {self.lift_at_crests:+.4g}, at troughs "
            f"{self.lift_at_troughs:+.4g} N/m about its mean {self.mean_lift:+.4g}); drag "
            f"amplitude {self.drag_amplitude:.4g} N/m = {ratio:.3f} x lift, phase "
            f"{self.drag_phase:+.0f} deg, {self.drag_at_crests_troughs:.4g} N/m at crests and "
            "troughs"
        )


def wave_loads(
    t_eta: np.ndarray,
    eta: np.ndarray,
    t_force: np.ndarray,
    force: np.ndarray,
    frequency: float,
    periods: int = 10,
) -> WaveLoads:
    """Loads `force` (T, 2: Fx, Fy) against the elevation eta above the body, over the last
    `periods` whole periods common to both records (force interpolated onto eta's times)."""
    omega = 2.0 * math.pi * frequency
    t_end = min(t_eta[-1], t_force[-1])
    keep = t_eta <= t_end + 1e-12
    t, eta = t_eta[keep], eta[keep]
    t_start = t_end - periods / frequency
    if t_start < max(t[0], t_force[0]) - 1e-9:
        held = (t_end - max(t[0], t_force[0])) * frequency
        raise ValueError(f"the records hold {held:.1f} wave periods, fewer than {periods}")
    window = whole_periods(t, frequency, t_start)
    t, eta = t[window], eta[window]
    n_periods = round((t[-1] - t[0]) * frequency)
    fx = np.interp(t, t_force, force[:, 0])
    fy = np.interp(t, t_force, force[:, 1])
    (_, z_eta), (mean_lift, z_lift), (mean_drag, z_drag) = (
        fit_harmonic(t, s, omega) for s in (eta, fy, fx)
    )
    # eta = Re(Z e^{-i w t}): a later maximum has a larger arg(Z)
    lag, drag_lag = (
        math.degrees(np.angle(z / z_eta)) if abs(z_eta) > 0 else math.nan for z in (z_lift, z_drag)
    )
    crests, troughs = [], []
    period = 1.0 / frequency
    for k in range(n_periods):
        inside = np.flatnonzero((t >= t[0] + k * period - 1e-12) & (t < t[0] + (k + 1) * period))
        if len(inside):
            crests.append(inside[np.argmax(eta[inside])])
            troughs.append(inside[np.argmin(eta[inside])])
    extremes = np.array(crests + troughs, dtype=int)
    return WaveLoads(
        periods=n_periods,
        eta_amplitude=abs(z_eta),
        lift_amplitude=abs(z_lift),
        drag_amplitude=abs(z_drag),
        lift_phase=lag,
        drag_phase=drag_lag,
        lift_at_crests=float(fy[crests].mean() - mean_lift),
        lift_at_troughs=float(fy[troughs].mean() - mean_lift),
        drag_at_crests_troughs=float(np.abs(fx[extremes] - mean_drag).mean()),
        mean_lift=mean_lift,
        mean_drag=mean_drag,
    )
