"""Describing function against nonlinear simulation, as a product feature (``aselin validate-lco``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aselin.analysis.flutter import flutter_sweep
from aselin.analysis.lco import LcoResult, lco_analysis
from aselin.design import Design, DesignError, check_design
from aselin.results import JsonResult
from aselin.sim.freeplay import simulate_freeplay

__all__ = ["GustOnset", "LcoValidation", "ValidationPoint", "flutter_branch_onset", "gust_onsets", "validate_lco"]

# Initial surface rotations beta0 / delta: the freeplay makes several attractors (a cycle, and
# rest inside the gap), so each speed is started from several and the largest settled cycle kept.
START_RATIOS = (2.0, 4.0, 8.0, 16.0)


@dataclass(frozen=True)
class ValidationPoint(JsonResult):
    """One speed of the DF against the simulation."""

    speed: float  # [m/s]
    df_amplitude_ratio: float | None  # largest stable DF cycle at this speed [-]
    df_frequency_hz: float | None
    sim_amplitude_ratio: float  # settled cycle of the simulation [-] (below 1: it died out in the gap)
    sim_frequency_hz: float | None
    settled: bool  # no start settled: the largest unsettled run's last window (a long transient)

    JSON = (
        "speed",
        "df_amplitude_ratio",
        "df_frequency_hz",
        "sim_amplitude_ratio",
        "sim_frequency_hz",
        "settled",
        "amplitude_error",
        "frequency_error",
    )

    @property
    def sustained(self) -> bool:
        """The simulation settled on a cycle across the gap (not dying out, not a transient)."""

        return self.settled and self.sim_amplitude_ratio > 1.0

    @property
    def amplitude_error(self) -> float | None:
        """(DF - simulation) / simulation [-]."""
        if self.df_amplitude_ratio is None or not self.sustained:
            return None
        return self.df_amplitude_ratio / self.sim_amplitude_ratio - 1.0

    @property
    def frequency_error(self) -> float | None:
        if self.df_frequency_hz is None or self.sim_frequency_hz is None or not self.sustained:
            return None
        return self.df_frequency_hz / self.sim_frequency_hz - 1.0


@dataclass(frozen=True)
class LcoValidation(JsonResult):
    df: LcoResult  # the describing-function curve
    points: tuple[ValidationPoint, ...]
    t_end: float  # [s] simulated from each initial rotation at each speed

    @property
    def disagreements(self) -> tuple[float, ...]:
        """Speeds where one method finds a sustained cycle and the other does not [m/s]."""
        return tuple(p.speed for p in self.points if (p.df_amplitude_ratio is not None) != p.sustained)

    @property
    def max_amplitude_error(self) -> float | None:
        errors = [abs(p.amplitude_error) for p in self.points if p.amplitude_error is not None]
        return max(errors, default=None)

    @property
    def max_frequency_error(self) -> float | None:
        errors = [abs(p.frequency_error) for p in self.points if p.frequency_error is not None]
        return max(errors, default=None)

    # The JSON contract of ``aselin validate-lco --json``.
    JSON = (
        "gap_deg",
        "actuator",
        "linear_flutter_speed",
        "points",
        "max_amplitude_error",
        "max_frequency_error",
        "disagreements",
    )

    @property
    def gap_deg(self) -> float:
        return self.df.gap_deg

    @property
    def actuator(self) -> str:
        return self.df.actuator

    @property
    def linear_flutter_speed(self) -> float | None:
        return self.df.linear_flutter_speed

    def plot(self, ax=None, **kwargs):
        from aselin.plots.lco import plot_lco

        return plot_lco(self.df, ax=ax, validation=self, **kwargs)[1]


def largest_stable(df: LcoResult, speed: float) -> tuple[float | None, float | None]:
    stable = [p for p in df.points if p.stable and p.speed == speed]
    if not stable:
        return None, None
    best = max(stable, key=lambda p: p.amplitude_ratio)
    return best.amplitude_ratio, best.frequency_hz


def validate_lco(
    design: Design, *, actuator: str | None = None, speeds: np.ndarray | None = None, t_end: float = 30.0
) -> LcoValidation:
    """Simulate at 8 speeds (by default spread over the DF's LCO range) and compare."""
    check_design(design)
    if design.freeplay is None or design.freeplay.gap_deg <= 0:
        raise DesignError("freeplay.gap_deg", "expected a gap > 0: validate-lco simulates the freeplay")
    df = lco_analysis(design, actuator=actuator)
    if speeds is None:
        onset = df.onset_speed if df.onset_speed is not None else df.speeds[0]
        top = df.linear_flutter_speed if df.linear_flutter_speed is not None else df.speeds[-1]
        speeds = np.linspace(onset + 0.1 * (top - onset), 0.97 * top, 8)
    speeds = np.asarray(speeds, dtype=float)
    curve = lco_analysis(design, actuator=actuator, speeds=speeds)
    delta = design.freeplay.half_gap
    points = []
    for v in speeds:
        runs = [
            simulate_freeplay(design, float(v), actuator=actuator, beta0=r * delta, t_end=t_end).lco
            for r in START_RATIOS
        ]
        settled = [lco for lco in runs if lco.settled] or runs
        best = max(settled, key=lambda lco: lco.amplitude_ratio)
        a, f = largest_stable(curve, float(v))
        points.append(ValidationPoint(float(v), a, f, best.amplitude_ratio, best.frequency_hz, best.settled))
    return LcoValidation(df, tuple(points), t_end)


def flutter_branch_onset(df: LcoResult) -> float | None:
    """First speed of the longest stable DF branch, the one that grows into linear flutter
    (isolated cycles, such as a near-zero-speed hunting or one past flutter, are left out)."""
    stable = [b for b in df.branches if df.points[b[0]].stable]
    if not stable:
        return None
    branch = max(stable, key=len)
    return df.points[branch[0]].speed


@dataclass(frozen=True)
class GustOnset(JsonResult):
    """Lowest speed at which the design gust's response does not die out, for one gap (seed Table 4.1)."""

    gap_deg: float  # [deg]
    simulated_speed: float | None  # [m/s], bisected to 0.5 % between simulations; None: none up to flutter
    df_speed: float | None  # [m/s], start of the DF's stable branch that grows into linear flutter


def gust_onsets(
    design: Design,
    gaps_deg: tuple[float, ...],
    *,
    actuator: str | None = None,
    n_scan: int = 12,
    t_end: float = 20.0,
) -> tuple[GustOnset, ...]:
    """For each gap: scan speeds up to the linear flutter speed with the design gust from rest,
    then bisect. The linear flutter speed and the DF onset (homogeneous: the same for every
    gap) are computed once."""

    linear = flutter_sweep(design, actuator=actuator).flutter_speed
    if any(g > 0 for g in gaps_deg):
        if design.gust is None:
            raise DesignError("gust", "missing, expected a table: the onset is that of the design gust")
        some_gap = next(g for g in gaps_deg if g > 0)
        df_speed = flutter_branch_onset(
            lco_analysis(design.with_values({"freeplay.gap_deg": some_gap}), actuator=actuator)
        )
    top = linear if linear is not None else design.sweep.v_max
    out = []
    for gap_deg in gaps_deg:
        if gap_deg == 0:  # linear: the gust response dies out exactly below the flutter speed
            out.append(GustOnset(0.0, linear, linear))
            continue
        variant = design.with_values({"freeplay.gap_deg": gap_deg})

        def sustained(v: float, variant: Design = variant) -> bool:
            r = simulate_freeplay(variant, v, actuator=actuator, gust_amplitude=design.gust.amplitude, t_end=t_end)
            return r.lco.amplitude_ratio > 1.0

        out.append(GustOnset(gap_deg, _lowest_sustained(sustained, top, n_scan), df_speed))
    return tuple(out)


def _lowest_sustained(sustained, top: float, n_scan: int) -> float | None:
    """Lowest speed (to 0.5 %) below ``top`` at which ``sustained`` holds: a scan, then bisection."""
    previous = None
    for v in np.linspace(0.2 * top, 0.995 * top, n_scan):
        if sustained(float(v)):
            if previous is None:
                return float(v)
            low, high = previous, float(v)
            while high - low > 0.005 * high:
                mid = 0.5 * (low + high)
                low, high = (low, mid) if sustained(mid) else (mid, high)
            return high
        previous = float(v)
    return None
