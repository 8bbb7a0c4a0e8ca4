"""Time simulation of the aeroservoelastic model with hinge freeplay (docs/theory.md#freeplay).

The freeplay makes the model piecewise linear with three regions of the relative rotation
Delta across it (far side of the gap minus the surface): contact below -delta, the open gap,
contact above +delta. In contact the drive sees the surface shifted by the gap edge (the
beta_offset input of :func:`aselin.models.ase.ase_airspeed_model`); in the gap it sees its own
far side and carries no torque. Each region is propagated exactly as the linear system it is,
every switching instant is located by root-finding on that exact solution, and the propagation
continued from it, so the switching does not depend on the sampling step.

With the EMA its two saturations multiply the regions by nine: the speed command w* and the
current command i* are each limited (held at -/+ their limit) or not, and each limit is a
switching surface of the same kind, a linear function of the state crossing a constant.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from aselin.design import Design, DesignError, Gust, check_design, freeplay_hinge
from aselin.errors import AIRSPEED, POSITIVE_TIME, Bound, InputError, check_finite_response, check_samples
from aselin.models.freeplay import MAX_CYCLE_DEG, require_gap
from aselin.models.roots import linearly_unstable
from aselin.models.structure import structure_outputs
from aselin.results import JsonResult
from aselin.sim.flow import GAP, POSITIVE, SMALL_ANGLE, Loop, Pieces, Propagator, Resume, propagate
from aselin.sim.history import HISTORY, SIGNALS, Peaks, history_csv
from aselin.sim.kernel import region_id, region_of

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["FreeplayRun", "Lco", "NonlinearResponse", "freeplay_run", "simulate_freeplay"]


@dataclass(frozen=True)
class Lco(JsonResult):
    """The cycle the settled response sits on."""

    settled: bool  # the amplitude of the last two windows agrees within 3 %
    amplitude_ratio: float  # half peak-to-peak of Delta over delta, last window [-]
    amplitude_deg: float  # the same in degrees
    frequency_hz: float | None  # from the zero crossings of Delta - mean (HYSTERESIS); None if it died out
    decaying: bool = False  # the last window's amplitude is below the one before by more than the 3 %


@dataclass(frozen=True)
class EmaCommands:
    """The EMA's current and speed commands over a simulation (none for another hinge)."""

    limit_use: tuple[float, float] | None = None  # peak |command| / limit before the limits (> 1: reached)
    commands: np.ndarray | None = None  # (n, 2) current [A] and speed [rad/s] commands as applied
    demands: np.ndarray | None = None  # (n, 2) the same before their limits: what the loops ask [A], [rad/s]
    limits: tuple[float, float] | None = None  # current_limit [A], speed_limit [rad/s]


@dataclass(frozen=True)
class NonlinearResponse(JsonResult):
    """Time histories of the model with freeplay."""

    t: np.ndarray  # [s]
    z_tip: np.ndarray  # [m]
    theta_tip: np.ndarray  # [rad]
    beta: np.ndarray  # [rad]
    relative: np.ndarray  # Delta, relative rotation across the freeplay [rad]
    switches: np.ndarray  # instants the gap opened or closed [s]
    half_gap: float  # delta [rad]
    speed: float  # [m/s]
    actuator: str
    lco: Lco
    states: np.ndarray  # (n_samples, n_states) the model's state at each sample
    state_labels: tuple[str, ...]
    saturated: bool = False  # the EMA's limits were applied (simulate_freeplay's ``saturate``)
    ema: EmaCommands = EmaCommands()  # the EMA's commands (empty for another hinge)
    # [N m] the torque the drive applies on the surface through the freeplay (zero in the open gap)
    hinge_moment: np.ndarray | None = None
    # the linear model with the gap closed is unstable at this speed: a large enough motion grows
    # without bound (unless the EMA's limits bound it), whatever the simulated time shows
    linearly_unstable: bool = False
    # the first two histories as the structure names them: the wing's tip deflection and twist, or
    # a typical section's plunge and pitch (h, alpha): the CSV's headers and the figures' axes
    coordinates: tuple[str, str] = ("z_tip", "theta_tip")

    @property
    def beyond_model(self) -> bool:
        """The last window's amplitude exceeds :data:`aselin.analysis.lco.MAX_CYCLE_DEG`: the
        small-angle, attached-flow model no longer describes the motion."""
        return not self.lco.amplitude_deg <= MAX_CYCLE_DEG

    @property
    def limit_use(self) -> tuple[float, float] | None:
        """EMA: peak |i*| / current_limit and peak |w*| / speed_limit, of the current and speed
        commands before their limits (above 1: the limit was reached)."""
        return self.ema.limit_use

    @property
    def commands(self) -> np.ndarray | None:
        """EMA: (n_samples, 2) the current command i* [A] and speed command w* [rad/s] as applied."""
        return self.ema.commands

    @property
    def limits(self) -> tuple[float, float] | None:
        """EMA: current_limit [A], speed_limit [rad/s]."""
        return self.ema.limits

    @property
    def limits_reached(self) -> bool:
        """The EMA's current or speed command reached its limit."""
        return self.limit_use is not None and max(self.limit_use) > 1.0

    @property
    def peaks(self) -> Peaks:
        return Peaks.of(self)

    JSON = (*HISTORY, "lco", "linearly_unstable", "beyond_model")  # ``aselin simulate --nonlinear --json``

    def to_csv(self) -> str:
        return history_csv(self, ("relative_rotation_rad", self.relative))

    def plot(self, ax=None, **kwargs) -> Figure:
        """z, theta and beta against time on three new axes, or on ``ax`` (three); returns the Figure."""
        from aselin.plots.gust import plot_gust_responses

        return plot_gust_responses([self], axes=ax, **kwargs)[0]


# A cycle's period is counted between upward zero crossings that follow a dip below -HYSTERESIS
# times its amplitude: the flat stretches and harmonics of a motion through a freeplay cross zero
# several times a period, and a plain count took them for a higher frequency.
HYSTERESIS = 0.3


def _up_crossings(x: np.ndarray, level: float) -> np.ndarray:
    """Indices i with x[i] < 0 <= x[i + 1], each after x last went below -``level``."""
    ups = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    lows = np.flatnonzero(x < -level)
    if ups.size == 0 or lows.size == 0:
        return ups[:0]
    # the last dip before each crossing, and the crossing before that dip
    dip = np.searchsorted(lows, ups, side="right") - 1
    armed = dip >= 0
    last_dip = np.where(armed, lows[np.maximum(dip, 0)], -1)
    previous = np.concatenate(([-1], ups[:-1]))
    return ups[armed & (last_dip > previous)]


def _extract_lco(t: np.ndarray, delta_t: np.ndarray, half_gap: float) -> Lco:
    n = t.size
    last, before = slice(int(0.8 * n), n), slice(int(0.6 * n), int(0.8 * n))

    def half_p2p(s: slice) -> float:
        return 0.5 * float(delta_t[s].max() - delta_t[s].min())

    a_last, a_before = half_p2p(last), half_p2p(before)
    settled = abs(a_last - a_before) <= 0.03 * max(a_last, 1e-300)
    x = delta_t[last] - delta_t[last].mean()
    ups = _up_crossings(x, HYSTERESIS * a_last)
    frequency = None
    if ups.size >= 3:
        tt = t[last]
        times = tt[ups] - x[ups] * (tt[ups + 1] - tt[ups]) / (x[ups + 1] - x[ups])
        frequency = float((ups.size - 1) / (times[-1] - times[0]))
    ratio = a_last / half_gap if half_gap > 0 else np.inf
    return Lco(settled, ratio, float(np.degrees(a_last)), frequency, bool(a_last < 0.97 * a_before))


def _gust_duration(design: Design, speed: float, amplitude: float, length: float | None) -> float:
    """How long the 1-cosine gust lasts [s], L_g / V (0 without a gust)."""
    if not amplitude:
        return 0.0
    length = length if length is not None else (design.gust.length if design.gust else None)
    if length is None:
        raise DesignError("gust", "missing, expected a table (or give the gust length)")
    if not speed > 0:
        raise InputError("speed", "got 0.0, expected a positive airspeed [m/s]: the gust is carried by the flow")
    gust = Gust(amplitude=amplitude, length=length)  # checked like the design's [gust]
    return gust.length / speed


def _start(pieces: Pieces, beta0: float, initial_state: ArrayLike | None) -> np.ndarray:
    """The augmented initial state: at rest with the surface turned by ``beta0``, or ``initial_state``."""
    z = pieces.initial_state(beta0)
    if initial_state is not None:
        x = np.asarray(initial_state, dtype=float)
        if x.shape != (pieces.n,) or not np.all(np.isfinite(x)):
            raise InputError("initial_state", f"expected {pieces.n} finite numbers, the model's state")
        z[: pieces.n] = x
    return z


def simulate_freeplay(
    design: Design,
    speed: float,
    *,
    actuator: str | None = None,
    beta0: float = 0.0,
    gust_amplitude: float | None = None,
    gust_length: float | None = None,
    command_amplitude: float = 0.0,
    command_frequency_hz: float = 1.0,
    t_end: float = 20.0,
    dt: float = 2e-3,
    saturate: bool = True,
    initial_state: ArrayLike | None = None,
) -> NonlinearResponse:
    """Nonlinear response at ``speed`` [m/s] from an initial surface rotation ``beta0`` [rad]
    (or from ``initial_state``, a state of the model, such as an exact orbit's),
    the 1-cosine gust (``gust_amplitude`` [m/s], ``gust_length`` [m], the design's ``[gust]``
    length by default) and/or a sinusoidal command beta_cmd = ``command_amplitude`` [rad]
    sin(2 pi ``command_frequency_hz`` t), sampled every ``dt`` [s] up to ``t_end`` [s].

    With the EMA and ``saturate`` (default), its speed command is limited to +-``speed_limit``
    and its current command to +-``current_limit``, with back-calculation anti-windup on the
    speed integral (:func:`aselin.models.ema.saturated_drive`); ``saturate=False`` keeps the
    loops linear (the describing function's assumption).

    Each linear piece is propagated exactly by the matrix exponential of an augmented state
    that carries the gust and command generators; a switching surface (a gap edge, a limit)
    crossed within a sample step is located by root-finding on that exact solution, and the
    rest of the step continues in the new region.
    """
    return freeplay_run(
        design, speed, actuator=actuator, beta0=beta0, gust_amplitude=gust_amplitude, gust_length=gust_length,
        command_amplitude=command_amplitude, command_frequency_hz=command_frequency_hz, t_end=t_end, dt=dt,
        saturate=saturate, initial_state=initial_state,
    ).response  # fmt: skip


def freeplay_run(
    design: Design,
    speed: float,
    *,
    actuator: str | None = None,
    beta0: float = 0.0,
    gust_amplitude: float | None = None,
    gust_length: float | None = None,
    command_amplitude: float = 0.0,
    command_frequency_hz: float = 1.0,
    t_end: float = 20.0,
    dt: float = 2e-3,
    saturate: bool = True,
    initial_state: ArrayLike | None = None,
) -> FreeplayRun:
    """:func:`simulate_freeplay` (the same arguments, checked the same way) as a run that
    :meth:`FreeplayRun.extended` carries on to a later time."""
    check_design(design)
    require_gap(design, "the nonlinear simulation", "it simulates the freeplay")
    kind = freeplay_hinge(design, actuator)
    speed = AIRSPEED.validate("speed", speed)
    if not isinstance(saturate, bool):
        raise InputError("saturate", f"got {saturate!r}, expected true or false")
    beta0 = Bound(-SMALL_ANGLE, SMALL_ANGLE, unit="rad", why="the models are linear in beta: small angles").validate(
        "beta0", beta0
    )
    t_end, dt = POSITIVE_TIME.validate("t_end", t_end), POSITIVE_TIME.validate("dt", dt)
    check_samples("t_end", t_end, dt)
    command_amplitude = Bound(unit="rad").validate("command_amplitude", command_amplitude)
    command_frequency_hz = Bound(0.0, 0.25 / dt, low_open=True, unit="Hz", why="4 samples per period").validate(
        "command_frequency_hz", command_frequency_hz
    )
    pieces = Pieces(design, kind, speed, saturate=saturate)
    amplitude = 0.0 if gust_amplitude is None else float(gust_amplitude)
    t_gust = _gust_duration(design, speed, amplitude, gust_length)
    gust = (amplitude, 2 * np.pi / t_gust if t_gust else 0.0)
    prop = Propagator(pieces, speed, dt, gust, (command_amplitude, 2 * np.pi * command_frequency_hz))
    z = _start(pieces, beta0, initial_state)
    region = pieces.initial_region(z, command_amplitude)
    begun = Loop(prop, t_gust, z[None, :].copy(), np.array([region_id(region)]), [], Resume(1, z, region, 0.0, 0, 0))
    return FreeplayRun(design, kind, speed, command_amplitude, begun).extended(t_end)


@dataclass(frozen=True)
class FreeplayRun:
    """A simulation with freeplay (:func:`freeplay_run`) and its ``response`` so far, which
    :meth:`extended` carries on: the response to a later time is that of
    :func:`simulate_freeplay` to that time alone, to the bit, without simulating again the time
    already simulated (a motion looked at briefly, then run on only where it has not settled)."""

    design: Design
    actuator: str
    speed: float  # [m/s]
    command_amplitude: float  # [rad]
    loop: Loop
    response: NonlinearResponse | None = None

    def extended(self, t_end: float) -> FreeplayRun:
        """The run carried on to ``t_end`` [s] (no earlier than its response's end)."""
        loop, dt = self.loop, self.loop.prop.dt
        t_end = POSITIVE_TIME.validate("t_end", t_end)
        check_samples("t_end", t_end, dt)
        t_grid = np.arange(0.0, t_end + 0.5 * dt, dt)
        start = loop.resume
        if t_grid.size < loop.samples.shape[0]:
            raise InputError("t_end", f"got {t_end:g}, expected no earlier than the run's {self.response.t[-1]:g} s")
        samples = np.empty((t_grid.size, loop.samples.shape[1]))
        samples[: start.k] = loop.samples[: start.k]
        regions = np.empty(t_grid.size, dtype=np.int64)
        regions[: start.k], switches = loop.regions[: start.k], loop.switches[: start.switches]
        carried = Loop(loop.prop, loop.t_gust, samples, regions, switches, start)
        carried = dataclasses.replace(carried, resume=propagate(carried, t_grid))
        return dataclasses.replace(self, loop=carried, response=self._response(t_end, t_grid, carried))

    def _response(self, t_end: float, t_grid: np.ndarray, loop: Loop) -> NonlinearResponse:
        """The response from an event loop's record over ``t_grid`` (to ``t_end`` [s])."""
        design, kind, speed, command_amplitude = self.design, self.actuator, self.speed, self.command_amplitude
        pieces, samples, regions = loop.prop.pieces, loop.samples, loop.regions
        first = pieces.model((GAP, 0, 0))
        x = samples[:, : pieces.n]
        check_finite_response(x, speed, t_end)
        y = x @ first.c.T
        # the first two outputs (the reference deflection and twist; a section's h and alpha in the fields
        # z_tip, theta_tip) and beta
        rows = [0, 1, first.outputs.index("beta")]
        out = dict(zip(SIGNALS, y[:, rows].T, strict=True))
        relative = x @ pieces.g
        return NonlinearResponse(
            t=t_grid,
            **out,
            relative=relative,
            switches=np.array(loop.switches),
            half_gap=pieces.delta,
            speed=float(speed),
            actuator=kind,
            lco=_extract_lco(t_grid, relative, pieces.delta),
            states=x,
            state_labels=first.states,
            saturated=pieces.saturate,
            ema=_ema_commands(
                design, kind, samples=samples, regions=regions, pieces=pieces, command_amplitude=command_amplitude
            ),
            hinge_moment=_region_output(pieces, samples, regions, "T_hinge", command_amplitude),
            linearly_unstable=linearly_unstable(pieces.model((POSITIVE, 0, 0)).state_matrix(speed)),
            coordinates=structure_outputs(design)[:2],
        )


def _region_output(
    pieces: Pieces, samples: np.ndarray, regions: np.ndarray, name: str, command_amplitude: float
) -> np.ndarray:
    """Output ``name`` of the model at each sample, each in the region it was in (``regions``: by
    number, :func:`aselin.sim.kernel.region_id`)."""
    out = np.empty(samples.shape[0])
    for number in np.unique(regions):
        mask = regions == number
        out[mask] = samples[mask] @ pieces.output(region_of(int(number)), name, command_amplitude)
    return out


def _ema_commands(
    design: Design,
    kind: str,
    *,
    samples: np.ndarray,
    regions: np.ndarray,
    pieces: Pieces,
    command_amplitude: float,
) -> EmaCommands:
    """The EMA's current and speed commands, before their limits (as peak use of the limits:
    above 1, the limit was reached) and as applied."""
    if kind != "ema":
        return EmaCommands()
    ema = design.ema
    raw = np.column_stack(
        [_region_output(pieces, samples, regions, name, command_amplitude) for name in ("i_cmd_raw", "omega_cmd_raw")]
    )
    # held: -1, 0 or +1 at each sample, the current's and the speed's (kernel.region_id's digits)
    held = np.column_stack([regions % 3 - 1, (regions // 3) % 3 - 1]).astype(float)
    limits = np.array([ema.current_limit, ema.speed_limit])
    applied = np.where(held != 0, held * limits, raw)
    peaks = np.abs(raw).max(axis=0)
    return EmaCommands(
        limit_use=(float(peaks[0] / ema.current_limit), float(peaks[1] / ema.speed_limit)),
        commands=applied,
        limits=(ema.current_limit, ema.speed_limit),
        demands=raw,
    )
