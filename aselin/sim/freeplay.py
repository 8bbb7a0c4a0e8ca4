"""Time simulation of the aeroservoelastic model with hinge freeplay (DESIGN.md §4).

The freeplay makes the model piecewise linear with three regions of the relative rotation
Delta across it (far side of the gap minus the surface): contact below -delta, the open gap,
contact above +delta. In contact the drive sees the surface shifted by the gap edge (the
beta_offset input of :func:`aselin.models.ase.ase_airspeed_model`); in the gap it sees its own
far side and carries no torque. Each region is propagated exactly as the linear system it is,
every switching instant is located by root-finding on that exact solution, and the propagation
continued from it, so the switching does not depend on the sampling step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from aselin.analysis.gust import SIGNALS, Peaks, history_csv, history_json
from aselin.design import Design, DesignError
from aselin.models.airspeed import AirspeedModel
from aselin.models.ase import ase_airspeed_model, ase_parts, far_side_map

__all__ = ["Lco", "NonlinearResponse", "simulate_freeplay"]

GAP, POSITIVE, NEGATIVE = 0, 1, -1


@dataclass(frozen=True)
class Lco:
    """The cycle the settled response sits on."""

    settled: bool  # the amplitude of the last two windows agrees within 3 %
    amplitude_ratio: float  # half peak-to-peak of Delta over delta, last window [-]
    amplitude_deg: float  # the same in degrees
    frequency_hz: float | None  # from the zero crossings of Delta - mean; None if it died out

    def to_json(self) -> dict[str, object]:
        return {
            "settled": self.settled,
            "amplitude_ratio": self.amplitude_ratio,
            "amplitude_deg": self.amplitude_deg,
            "frequency_hz": self.frequency_hz,
        }


@dataclass(frozen=True)
class NonlinearResponse:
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
    limit_use: tuple[float, float] | None = None  # EMA: peak |i_cmd|/current_limit, peak |omega_m|/speed_limit

    @property
    def limits_exceeded(self) -> bool:
        """The EMA's current or speed limit was passed (they are not simulated as saturations)."""
        return self.limit_use is not None and max(self.limit_use) > 1.0

    @property
    def peaks(self) -> Peaks:
        return Peaks.of(self)

    def to_json(self) -> dict[str, object]:
        """The JSON contract of ``aselin simulate --nonlinear --json``."""
        return {**history_json(self), "lco": self.lco.to_json()}

    def to_csv(self) -> str:
        return history_csv(self, ("relative_rotation_rad", self.relative))

    def plot(self, axes=None):
        from aselin.plots.gust import plot_gust_responses

        return plot_gust_responses([self], axes=axes)


def _extract_lco(t: np.ndarray, delta_t: np.ndarray, half_gap: float) -> Lco:
    n = t.size
    last, before = slice(int(0.8 * n), n), slice(int(0.6 * n), int(0.8 * n))

    def half_p2p(s: slice) -> float:
        return 0.5 * float(delta_t[s].max() - delta_t[s].min())

    a_last, a_before = half_p2p(last), half_p2p(before)
    settled = abs(a_last - a_before) <= 0.03 * max(a_last, 1e-300)
    x = delta_t[last] - delta_t[last].mean()
    ups = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    frequency = None
    if ups.size >= 3:
        tt = t[last]
        times = tt[ups] - x[ups] * (tt[ups + 1] - tt[ups]) / (x[ups + 1] - x[ups])
        frequency = float((ups.size - 1) / (times[-1] - times[0]))
    ratio = a_last / half_gap if half_gap > 0 else np.inf
    return Lco(settled, ratio, float(np.degrees(a_last)), frequency)


def _edge_function(s: float, m: np.ndarray, z: np.ndarray, gz: np.ndarray, edge: float) -> float:
    """Delta - edge at time s into a piece that starts at z, on the exact solution."""
    return float(gz @ (scipy.linalg.expm(m * s) @ z)) - edge


EXTRA = 5  # generator states appended to x: cos Wt, sin Wt (gust), 1, cos Wc t, sin Wc t (command)


def _augmented(
    a: np.ndarray, *, offset: np.ndarray, gust: np.ndarray | None, omega: float, command: np.ndarray, omega_c: float
) -> np.ndarray:
    """z = (x, cos Wt, sin Wt, 1, cos Wc t, sin Wc t):
    x' = A x + offset + gust (1 - cos Wt) + command sin Wc t, one linear system."""
    n = a.shape[0]
    m = np.zeros((n + EXTRA, n + EXTRA))
    m[:n, :n] = a
    m[:n, n + 2] = offset
    if gust is not None:
        m[:n, n + 2] += gust
        m[:n, n] -= gust
        m[n, n + 1], m[n + 1, n] = -omega, omega
    m[:n, n + 4] = command
    m[n + 3, n + 4], m[n + 4, n + 3] = -omega_c, omega_c
    return m


def simulate_freeplay(  # noqa: PLR0912, PLR0915 - one event loop, clearer in one piece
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
) -> NonlinearResponse:
    """Nonlinear response at ``speed`` [m/s] from an initial surface rotation ``beta0`` [rad],
    the 1-cosine gust (``gust_amplitude`` [m/s], ``gust_length`` [m], the design's ``[gust]``
    length by default) and/or a sinusoidal command beta_cmd = ``command_amplitude`` [rad]
    sin(2 pi ``command_frequency_hz`` t), sampled every ``dt`` [s] up to ``t_end`` [s].

    Each linear piece is propagated exactly by the matrix exponential of an augmented state
    that carries the gust generator; an edge crossed within a sample step is located by
    root-finding on that exact solution, and the rest of the step continues in the new region.
    """
    fp = design.freeplay
    if fp is None or fp.gap_deg <= 0:
        raise DesignError("freeplay.gap_deg", "expected a gap > 0 for the nonlinear simulation")
    kind = design.actuator if actuator is None else actuator
    if kind == "sha":
        raise DesignError("hinge.actuator", "got 'sha', expected 'spring' or 'ema': the SHA has no freeplay model yet")
    if not (np.isfinite(speed) and speed >= 0 and t_end > 0 and dt > 0):
        raise ValueError("speed, t_end, dt: expected speed >= 0 [m/s] and positive times [s]")
    delta = fp.half_gap
    held = ase_airspeed_model(design, kind, contact=1.0, offset_input=True)
    free = ase_airspeed_model(design, kind, contact=0.0, offset_input=True)
    parts = ase_parts(design, kind)
    n = held.n_states
    nw = n - parts.drive.nstates
    beta_row = held.c[held.outputs.index("beta")]
    g = np.concatenate([np.zeros(nw), far_side_map(design, parts)[0]]) - beta_row  # Delta = g . x
    gz = np.concatenate([g, np.zeros(EXTRA)])

    amplitude = 0.0 if gust_amplitude is None else float(gust_amplitude)
    if amplitude:
        length = gust_length if gust_length is not None else (design.gust.length if design.gust else None)
        if length is None or not length > 0 or not speed > 0:
            raise ValueError("gust: expected a positive gust length [m] and airspeed [m/s]")
        t_gust = length / speed
    else:
        t_gust = 0.0
    b = held.input_matrix(speed)
    gust_col = 0.5 * amplitude * b[:, 1]
    omega = 2 * np.pi / t_gust if t_gust else 0.0
    a = {GAP: free.state_matrix(speed), POSITIVE: held.state_matrix(speed), NEGATIVE: held.state_matrix(speed)}
    offset = {GAP: np.zeros(n), POSITIVE: delta * b[:, 2], NEGATIVE: -delta * b[:, 2]}
    if not (np.isfinite(command_amplitude) and command_frequency_hz > 0):
        raise ValueError("command: expected a finite amplitude [rad] and a positive frequency [Hz]")
    command_col = command_amplitude * b[:, 0]
    omega_c = 2 * np.pi * command_frequency_hz
    systems = {
        (r, phase): _augmented(
            a[r], offset=offset[r], gust=gust_col if phase else None, omega=omega, command=command_col, omega_c=omega_c
        )
        for r in (GAP, POSITIVE, NEGATIVE)
        for phase in (True, False)
    }
    step_cache: dict[tuple[int, bool], np.ndarray] = {}

    def propagator(key: tuple[int, bool], tau: float) -> np.ndarray:
        if tau == dt:
            if key not in step_cache:
                step_cache[key] = scipy.linalg.expm(systems[key] * dt)
            return step_cache[key]
        return scipy.linalg.expm(systems[key] * tau)

    def edges(region: int) -> list[tuple[float, int]]:
        """(edge value of Delta, region entered) that can end ``region``."""
        if region == GAP:
            return [(delta, POSITIVE), (-delta, NEGATIVE)]
        return [(delta if region == POSITIVE else -delta, GAP)]

    z = np.zeros(n + EXTRA)
    z[held.states.index("wing_q_beta")] = beta0
    z[n], z[n + 2], z[n + 3] = 1.0, 1.0, 1.0  # cos(0) of the gust, the constant, cos(0) of the command
    value = float(gz @ z)
    region = POSITIVE if value > delta else NEGATIVE if value < -delta else GAP
    t_grid = np.arange(0.0, t_end + 0.5 * dt, dt)
    samples = np.empty((t_grid.size, n))
    regions = np.empty(t_grid.size, dtype=int)
    samples[0], regions[0] = z[:n], region
    switches: list[float] = []
    t = 0.0
    for k in range(1, t_grid.size):
        target = t_grid[k]
        while t < target - 1e-15:
            phase = t < t_gust
            end = min(target, t_gust) if phase else target
            tau = end - t
            key = (region, phase)
            z_end = propagator(key, tau if abs(tau - dt) > 1e-15 else dt) @ z
            crossing = None
            for edge, entered in edges(region):
                h0, h1 = float(gz @ z) - edge, float(gz @ z_end) - edge
                # Starting on the edge just crossed (|h0| at round-off) is not a new crossing;
                # round-off of Delta = g . z is bounded by a few eps |g| |z|.
                roundoff = 64 * np.finfo(float).eps * float(np.abs(gz) @ np.abs(z))
                if abs(h0) <= max(1e-9 * delta, roundoff) or h0 * h1 >= 0:
                    continue
                s = brentq(_edge_function, 0.0, tau, args=(systems[key], z, gz, edge), xtol=1e-14, rtol=1e-13)
                if crossing is None or s < crossing[0]:
                    crossing = (s, entered)
            if crossing is None:
                z, t = z_end, end
                continue
            s, entered = crossing
            z = scipy.linalg.expm(systems[key] * s) @ z
            t += s
            region = entered
            switches.append(t)
        if t_gust and t >= t_gust:
            z[n], z[n + 1] = 1.0, 0.0  # the gust has passed: its generator no longer matters
        samples[k], regions[k] = z[:n], region
    y = samples @ held.c.T
    out = {name: y[:, held.outputs.index(name)] for name in SIGNALS}
    relative = samples @ g
    limits = _limit_use(design, kind, samples=samples, regions=regions, models=(held, free), delta=delta)
    return NonlinearResponse(
        t=t_grid,
        z_tip=out["z_tip"],
        theta_tip=out["theta_tip"],
        beta=out["beta"],
        relative=relative,
        switches=np.array(switches),
        half_gap=delta,
        speed=float(speed),
        actuator=kind,
        lco=_extract_lco(t_grid, relative, delta),
        states=samples,
        state_labels=held.states,
        limit_use=limits,
    )


def _limit_use(
    design: Design,
    kind: str,
    *,
    samples: np.ndarray,
    regions: np.ndarray,
    models: tuple[AirspeedModel, AirspeedModel],
    delta: float,
) -> tuple[float, float] | None:
    """Peak |current command| / current limit and peak |motor speed| / speed limit (EMA only).

    The simulation does not saturate them yet; these ratios say whether it should have: above 1,
    the real actuator would have been limited and the linear-loop result is optimistic.
    """
    if kind != "ema":
        return None
    held, free = models
    out = np.empty((samples.shape[0], 2))
    rows = [held.outputs.index("i_cmd"), held.outputs.index("omega_m")]
    for region, model, shift in ((GAP, free, 0.0), (POSITIVE, held, delta), (NEGATIVE, held, -delta)):
        mask = regions == region
        if mask.any():
            out[mask] = samples[mask] @ model.c[rows].T + shift * model.d[rows, 2]
    ema = design.ema
    return float(np.abs(out[:, 0]).max() / ema.current_limit), float(np.abs(out[:, 1]).max() / ema.speed_limit)
