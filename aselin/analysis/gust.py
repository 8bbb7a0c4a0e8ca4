"""Linear responses of the aeroservoelastic model to the 1-cosine gust (docs/reference.md).

w_g(t) = (w_0/2)(1 - cos(2 pi t / t_g)) for 0 <= t <= t_g, t_g = L_g / V, uniform over the span.
The response comes from python-control's exact-discretisation ``forced_response``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import control
import numpy as np

from aselin.assembly import ase_lti
from aselin.design import Design, DesignError, Gust, check_design, missing_table
from aselin.errors import (
    FLIGHT_SPEED,
    MAX_SAMPLES,
    POSITIVE_TIME,
    InputError,
    check_finite_response,
    check_samples,
    one_of,
)
from aselin.models.roots import linearly_unstable
from aselin.models.structure import structure_outputs
from aselin.results import JsonResult
from aselin.sim.history import HISTORY, Peaks, history_csv

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "GustResponse",
    "Spectrum",
    "amplitude_spectrum",
    "gust_response",
    "one_minus_cosine",
]


def one_minus_cosine(t: np.ndarray, amplitude: float, duration: float) -> np.ndarray:
    """(w_0/2)(1 - cos(2 pi t / t_g)) on [0, t_g], zero elsewhere [m/s]."""
    t = np.asarray(t, dtype=float)
    inside = (t >= 0) & (t <= duration)
    return np.where(inside, 0.5 * amplitude * (1 - np.cos(2 * np.pi * t / duration)), 0.0)


@dataclass(frozen=True)
class GustResponse(JsonResult):
    """Tip deflection, tip twist and control rotation after a 1-cosine gust."""

    t: np.ndarray  # [s]
    w_gust: np.ndarray  # [m/s]
    z_tip: np.ndarray  # [m], positive down
    theta_tip: np.ndarray  # [rad], nose up
    beta: np.ndarray  # [rad], trailing edge down
    speed: float  # [m/s]
    actuator: str
    amplitude: float  # [m/s]
    length: float  # [m]
    # the model has a root on or right of the imaginary axis at this speed: the response does not
    # die out, it grows (or rings) without bound, and its peaks are those of the run's length
    linearly_unstable: bool = False
    # the first two histories as the structure names them: the wing's tip deflection and twist, or
    # a typical section's plunge and pitch (h, alpha): the CSV's headers and the figures' axes
    coordinates: tuple[str, str] = ("z_tip", "theta_tip")

    @property
    def peaks(self) -> Peaks:
        return Peaks.of(self)

    JSON = (*HISTORY, "linearly_unstable")  # the JSON contract of ``aselin simulate --json``

    def to_csv(self) -> str:
        return history_csv(self, ("w_gust_m_per_s", self.w_gust))

    def plot(self, ax=None, **kwargs) -> Figure:
        """z, theta and beta against time on three new axes, or on ``ax`` (three); returns the Figure."""
        from aselin.plots.gust import plot_gust_responses

        return plot_gust_responses([self], axes=ax, **kwargs)[0]


GUST_SAMPLES = 10  # the fewest time steps a gust simulation samples the gust with


def gust_response(
    design: Design,
    speed: float,
    *,
    actuator: str | None = None,
    amplitude: float | None = None,
    length: float | None = None,
    t_end: float | None = None,
    dt: float | None = None,
) -> GustResponse:
    """Linear response of the ASE model at ``speed`` [m/s] to the 1-cosine gust (a GustResponse).

    ``amplitude`` [m/s] and ``length`` [m] default to the design's ``[gust]``; ``t_end`` [s]
    to max(5 s, 4 t_g); ``dt`` [s] to min(t_g/100, 2 ms), and at most t_g/10 (a coarser step
    does not resolve the gust: refused).

    Examples
    --------
    >>> import aselin
    >>> response = aselin.gust_response(aselin.load_design("designs/baseline.toml"), 60.0, actuator="spring")
    >>> f"{response.amplitude:g} m/s over {response.length:g} m: tip {abs(response.z_tip).max() * 1e3:.0f} mm"
    '10 m/s over 10 m: tip 104 mm'
    """
    check_design(design)
    if not design.has_control_surface:
        raise missing_table(design, "control_surface", "the gust response reports beta")
    speed = FLIGHT_SPEED.validate("speed", speed)
    gust = design.gust
    if amplitude is None or length is None:
        if gust is None:
            raise DesignError("gust", "missing, expected a table (or give the gust amplitude and length)")
        amplitude = gust.amplitude if amplitude is None else amplitude
        length = gust.length if length is None else length
    gust = Gust(amplitude=amplitude, length=length)  # checked like the design's [gust]
    amplitude, length = gust.amplitude, gust.length
    duration = length / speed
    default_length = t_end is None
    t_end = max(5.0, 4 * duration) if t_end is None else POSITIVE_TIME.validate("t_end", t_end)
    dt = min(duration / 100, 2e-3) if dt is None else POSITIVE_TIME.validate("dt", dt)
    if dt > duration / GUST_SAMPLES:
        raise InputError(
            "dt",
            f"got {dt:g} s, expected at most {duration / GUST_SAMPLES:.3g} s: the gust lasts L_g / V = "
            f"{duration:.3g} s and is sampled at least {GUST_SAMPLES} times (a coarser step misses it)",
        )
    if default_length and t_end / dt > MAX_SAMPLES:  # the speed sets the run (the gust lasts L_g / V)
        raise InputError(
            "speed",
            f"got {speed:g} m/s, at which the gust lasts L_g / V = {duration:.3g} s and the run (4 times that, "
            f"every {dt:.3g} s) would be {t_end / dt:.3g} samples, more than {MAX_SAMPLES:,}: expected another "
            "airspeed or gust length, or give a shorter t_end",
        )
    check_samples("t_end", t_end, dt)
    t = np.arange(0.0, t_end + 0.5 * dt, dt)
    w = one_minus_cosine(t, amplitude, duration)
    sys = ase_lti(design, speed, actuator)
    unstable = linearly_unstable(sys.A, count_neutral=False)  # a neutral response does not grow
    u = np.vstack([np.zeros_like(t), w])  # beta_cmd, w_gust
    with np.errstate(over="ignore", invalid="ignore"):  # a response that overflows: refused just below
        response = control.forced_response(sys, t, u)
    y = np.asarray(response.outputs)
    check_finite_response(y, speed, t_end)
    # the first two outputs (the reference deflection and twist; a section's h and alpha in the fields z_tip,
    # theta_tip) and beta
    rows = [0, 1, sys.output_labels.index("beta")]
    return GustResponse(
        t=t,
        w_gust=w,
        z_tip=y[rows[0]],
        theta_tip=y[rows[1]],
        beta=y[rows[2]],
        speed=float(speed),
        actuator=design.actuator if actuator is None else actuator,
        amplitude=float(amplitude),
        length=float(length),
        linearly_unstable=unstable,
        coordinates=structure_outputs(design)[:2],
    )


@dataclass(frozen=True)
class Spectrum:
    """One-sided amplitude spectrum of a sampled signal (Hann window, amplitude-corrected)."""

    frequency_hz: np.ndarray  # [Hz]
    amplitude: np.ndarray  # [unit], the signal's
    label: str
    unit: Literal["m", "rad"] = "m"  # the signal's: a displacement, or a rotation

    @property
    def peak_hz(self) -> float:
        """The frequency [Hz] of the spectrum's largest line above 0 Hz."""
        return float(self.frequency_hz[1 + int(np.argmax(self.amplitude[1:]))])

    def plot(self, ax=None, **kwargs) -> Figure:
        """A displacement in mm on a linear axis; a rotation in degrees on a logarithmic one; on a
        new axes or on ``ax``; returns the Figure."""
        from aselin.plots.gust import plot_beta_spectra, plot_spectra

        draw = plot_beta_spectra if self.unit == "rad" else plot_spectra
        return draw([self], ax=ax, **kwargs)[0]


def amplitude_spectrum(
    t: np.ndarray, signal: np.ndarray, label: str = "", *, unit: Literal["m", "rad"] = "m"
) -> Spectrum:
    """FFT amplitude of a uniformly sampled ``signal`` [unit] at times ``t`` [s]: Hann-windowed,
    its window-weighted mean removed, so that the 0 Hz bin is zero (removing the plain mean leaves
    the windowed mean of a growing or decaying record in the first bins)."""
    one_of("unit", unit, ("m", "rad"))
    t = np.asarray(t, dtype=float)
    x = np.asarray(signal, dtype=float)
    dt = np.diff(t)
    if t.size < 8 or not np.allclose(dt, dt[0], rtol=1e-6):
        raise InputError("t", "expected at least 8 uniformly spaced samples")
    window = np.hanning(x.size)
    spectrum = np.fft.rfft((x - np.average(x, weights=window)) * window)
    amplitude = 2 * np.abs(spectrum) / window.sum()
    return Spectrum(np.fft.rfftfreq(x.size, dt[0]), amplitude, label, unit)
