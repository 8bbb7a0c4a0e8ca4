"""Limit cycles caused by hinge freeplay, predicted by the describing function (DESIGN.md §4).

With the freeplay replaced by its describing-function gain N(A/delta), the aeroservoelastic
model is linear and, for the spring and the EMA, affine in N: A(V, N) = (1 - N) A(V, 0) + N A(V, 1).
An LCO at speed V is a gain N* in (0, 1) at which a mode of A(V, N*) sits on the imaginary axis;
its amplitude ratio is A/delta = N^-1(N*), its frequency that mode's. It is stable when a larger
amplitude (N closer to 1) damps the mode and a smaller one does not. Freeplay without preload
is homogeneous: the ratios hold for every gap.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from aselin.analysis.flutter import flutter_sweep, track_family
from aselin.design import Design, DesignError
from aselin.models.ase import ase_airspeed_model
from aselin.models.freeplay import gain_amplitude

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["LcoPoint", "LcoResult", "lco_analysis"]

# Describing-function gains on which each speed's family A(V, N) is swept (uniform in N: the
# eigenvalues move smoothly with N, not with A/delta); the crossings are then refined.
GAINS = np.linspace(1e-4, 1.0 - 1e-4, 100)


@dataclass(frozen=True)
class LcoPoint:
    """One limit cycle predicted by the describing function."""

    speed: float  # [m/s]
    amplitude_ratio: float  # A/delta of the relative rotation across the freeplay [-]
    amplitude_deg: float | None  # A [deg] for the design's gap; None without a gap
    frequency_hz: float  # [Hz]
    stable: bool
    gain: float  # the describing-function gain N at the LCO [-]
    mode: int  # the tracked mode (index at the speed) that sits on the axis


@dataclass(frozen=True)
class LcoResult:
    """Every LCO at every speed, linked into branches."""

    actuator: str
    gap_deg: float  # [deg]
    speeds: np.ndarray  # (n,) speeds analysed [m/s]
    linear_flutter_speed: float | None  # [m/s], without freeplay
    points: tuple[LcoPoint, ...]
    branches: tuple[tuple[int, ...], ...]  # indices into points, each branch by increasing speed

    @property
    def onset_speed(self) -> float | None:
        """Lowest analysed speed with an LCO [m/s]."""
        return min((p.speed for p in self.points), default=None)

    def to_json(self) -> dict[str, object]:
        """The JSON contract of ``aselin lco --json``."""
        return {
            "gap_deg": self.gap_deg,
            "linear_flutter_speed": self.linear_flutter_speed,
            "onset_speed": self.onset_speed,
            "points": [
                {
                    "speed": p.speed,
                    "amplitude_ratio": p.amplitude_ratio,
                    "amplitude_deg": p.amplitude_deg,
                    "frequency_hz": p.frequency_hz,
                    "stable": p.stable,
                }
                for p in self.points
            ],
            "branches": [list(b) for b in self.branches],
        }

    def plot(self, ax: Axes | None = None):
        from aselin.plots.lco import plot_lco

        return plot_lco(self, ax=ax)


def _link(points: list[LcoPoint], speeds: np.ndarray) -> tuple[tuple[int, ...], ...]:
    """Chain points of neighbouring speeds with the same stability and a close amplitude and frequency."""
    by_speed = {float(v): [i for i, p in enumerate(points) if p.speed == v] for v in speeds}
    branches: list[list[int]] = []
    open_ends: list[list[int]] = []
    for v in speeds:
        here = by_speed[float(v)]
        taken: set[int] = set()
        still_open = []
        for branch in open_ends:
            last = points[branch[-1]]
            candidates = [
                i
                for i in here
                if i not in taken
                and points[i].stable == last.stable
                and abs(np.log(points[i].amplitude_ratio / last.amplitude_ratio)) < 0.7
                and abs(points[i].frequency_hz - last.frequency_hz) < 0.5
            ]
            if candidates:
                best = min(candidates, key=lambda i: abs(np.log(points[i].amplitude_ratio / last.amplitude_ratio)))
                branch.append(best)
                taken.add(best)
                still_open.append(branch)
        for i in here:
            if i not in taken:
                branch = [i]
                branches.append(branch)
                still_open.append(branch)
        open_ends = still_open
    return tuple(tuple(b) for b in branches)


def default_speeds(design: Design, linear_flutter: float | None, n: int = 60) -> np.ndarray:
    """From the sweep's lowest speed (at least 1 m/s) to 1.1 times the linear flutter speed."""
    top = design.sweep.v_max if linear_flutter is None else min(1.1 * linear_flutter, design.sweep.v_max)
    return np.linspace(max(design.sweep.v_min, 1.0), top, n)


def lco_analysis(design: Design, *, actuator: str | None = None, speeds: ArrayLike | None = None) -> LcoResult:
    """Describing-function LCOs of the design's hinge freeplay at each speed [m/s]."""
    if design.control_surface is None:
        raise DesignError("control_surface", "missing, expected a table: the freeplay is at its hinge")
    kind = design.actuator if actuator is None else actuator
    if kind == "ema-failed":
        raise DesignError("hinge.actuator", "got 'ema-failed', expected 'spring', 'ema' or 'sha': no freeplay model")
    gap_deg = 0.0 if design.freeplay is None else design.freeplay.gap_deg
    free = ase_airspeed_model(design, kind, contact=0.0)
    held = ase_airspeed_model(design, kind, contact=1.0)
    linear = flutter_sweep(design, actuator=kind).flutter_speed
    v = default_speeds(design, linear) if speeds is None else np.asarray(speeds, dtype=float)
    if v.ndim != 1 or v.size == 0 or np.any(~np.isfinite(v)) or np.any(v <= 0):
        raise ValueError("speeds: expected positive airspeeds [m/s]")
    points: list[LcoPoint] = []
    delta_deg = gap_deg / 2
    for speed in v:
        a0, a1 = free.state_matrix(speed), held.state_matrix(speed)

        def matrix(n: ArrayLike, a0: np.ndarray = a0, a1: np.ndarray = a1) -> np.ndarray:
            n = np.asarray(n, dtype=float)[..., None, None]
            return (1.0 - n) * a0 + n * a1

        for gain, root, mode, destabilising in track_family(matrix, GAINS).crossings:
            if abs(root.imag) < 1e-6:
                continue  # a static (divergence-like) crossing, not a cycle
            ratio = gain_amplitude(gain)
            points.append(
                LcoPoint(
                    speed=float(speed),
                    amplitude_ratio=ratio,
                    amplitude_deg=ratio * delta_deg if gap_deg > 0 else None,
                    frequency_hz=abs(root.imag) / (2 * np.pi),
                    # Growing amplitude raises N: the cycle is stable if that damps the mode.
                    stable=not destabilising,
                    gain=gain,
                    mode=mode,
                )
            )
    return LcoResult(kind, gap_deg, v, linear, tuple(points), _link(points, v))
