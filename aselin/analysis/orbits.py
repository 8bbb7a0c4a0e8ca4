"""Exact limit cycles of the piecewise-linear model with freeplay: shooting on the exact flow,
Floquet stability, continuation in airspeed (issue 15, docs/reference.md).

Between switchings each piece is linear and propagated exactly (matrix exponentials, as in
:mod:`aselin.sim.freeplay`: from each piece's modes, in a compiled loop, :func:`aselin.sim.kernel.trip`);
every switching instant is root-found on that exact solution. A
periodic orbit is a fixed point of the return map P to the Poincaré section Delta = +delta,
crossed into contact (the gap closing on its positive edge). Its Jacobian is exact too:

    dP/dx0 = (I - F_- g^T / (g^T F_-)) Phi,   Phi = E_K S_K-1 ... S_1 E_1,

E_k the exponential of each piece over its duration, S_k = I + (F_+ - F_-) f^T / (f^T F_-) the
saltation matrix of each switching surface f . x = e crossed (F_-, F_+ the vector fields before
and after it; the identity where the field is continuous across it, as for a dead-zone spring,
not where it jumps, as for a damper that acts only in contact), and the projection along the flow
onto the section at the return. Newton on P(x0) - x0 = 0 with g . x0 = delta then converges
quadratically. The monodromy matrix of the orbit is S_0 Phi: its eigenvalues are the Floquet
multipliers, one of them 1 (a shift along the orbit, its eigenvector the flow), the others decide
stability: all inside the unit circle, the orbit is stable.
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from aselin.analysis.lco import LcoResult, cycles_json, lco_analysis, link_branches
from aselin.design import Design, check_design, freeplay_hinge
from aselin.errors import AIRSPEED, InputError
from aselin.models.freeplay import MAX_CYCLE_DEG, require_gap
from aselin.results import JsonResult
from aselin.sim import kernel
from aselin.sim.flow import (
    EXTRA,
    GAP,
    POSITIVE,
    SUBSTEPS,
    Pieces,
    Propagator,
    Region,
    crossing_in,
    event_loop,
    region_model,
)
from aselin.sim.freeplay import freeplay_run, simulate_freeplay

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "Bifurcation",
    "Branch",
    "ExactLcoResult",
    "Orbit",
    "OrbitError",
    "SettledMotion",
    "continue_branch",
    "exact_lco_analysis",
    "exact_orbit",
    "orbit_from_df",
    "period_multiple",
    "section_state",
]

STEPS_PER_PERIOD = 64  # watch steps per period (SUBSTEPS points each) for switchings
CHUNK = 256  # points of the exact solution computed in one product
TOLERANCE = 1e-11  # |P(x0) - x0| relative to |x0| at which Newton stops
ROUND_OFF = 1e-9  # ... or where no step lowers it any more, if it is below this
MAX_NEWTON = 30
SAMPLES = 2048  # per period, for the amplitude and RMS of a converged orbit
BRANCH_SAMPLES = 256  # per period, for a continued branch's points (amplitude to about 1e-4)


class OrbitError(InputError):
    """No periodic orbit from this start: the motion does not return, or Newton does not converge."""


@dataclass(frozen=True)
class Orbit(JsonResult):
    """An exact periodic orbit of the model with freeplay, and its stability."""

    JSON = (
        "speed",
        "amplitude_ratio",
        "frequency_hz",
        "period_s",
        "period_multiple",
        "dominant_frequency_hz",
        "stable",
        "floquet_max",
    )

    speed: float  # [m/s]
    period_s: float  # [s]
    state: np.ndarray  # (n,) the state where the orbit crosses the section (Delta = +delta, closing)
    amplitude_ratio: float  # half the peak-to-peak of Delta over delta [-]
    rms_beta: float  # RMS of the surface rotation over a period [rad]
    multipliers: np.ndarray  # the non-trivial Floquet multipliers, by decreasing magnitude
    trivial_multiplier: complex  # the one along the flow: 1 to the accuracy of the orbit
    iterations: int  # Newton steps
    residuals: tuple[float, ...]  # |P(x0) - x0| / |x0| at each Newton step
    switchings: int  # per period
    half_gap: float = field(repr=False, default=0.0)  # delta [rad]
    # the oscillations in a period, each a crossing of the whole gap (period_multiple()): 1 for a
    # simple cycle, n for an orbit that repeats only after n (after a period doubling, 2) [-]
    period_multiple: int = 1

    @property
    def frequency_hz(self) -> float:
        """1 / period [Hz]: for an orbit of several oscillations, a fraction of what it oscillates at."""
        return 1.0 / self.period_s

    @property
    def dominant_frequency_hz(self) -> float:
        """The frequency the orbit oscillates at, ``period_multiple`` / period [Hz] (a simulation on it measures it)."""
        return self.period_multiple / self.period_s

    @property
    def floquet_max(self) -> float:
        """The largest magnitude of the non-trivial multipliers: below 1 the orbit is stable."""
        return float(np.abs(self.multipliers).max()) if self.multipliers.size else 0.0

    @property
    def stable(self) -> bool:
        return self.floquet_max < 1.0


@dataclass(frozen=True)
class _Pass:
    """One trip of the flow from the section back to it."""

    period: float
    end: np.ndarray  # augmented state at the return
    phi: np.ndarray  # (n, n) sensitivity of the state at the return to x0, at the return time
    f_minus: np.ndarray  # (n,) vector field just before the return (in the gap)
    f_plus: np.ndarray  # (n,) just after (in contact)
    switchings: int
    returns: int  # the section crossings it took (1, or more for an orbit that closes the gap twice a period)
    points: np.ndarray = field(repr=False, default=None)  # (k, N) the exact solution at the watch points on the way


class _Steps:
    """A piece's exact solution at CHUNK steps of h from any state, and exp(M t) within them: from
    M's modes where they hold (:meth:`aselin.sim.flow.Propagator.modes`; V exp(Lambda t) V^-1, two
    products for the points, the crossing time from sums over the modes), else from exp(M h)'s
    powers (one product gives the CHUNK points) and scipy's expm at a crossing."""

    def __init__(self, m: np.ndarray, h: float, modes) -> None:
        self.m, self.h, self.modes = m, h, modes
        times = h * np.arange(1, CHUNK + 1)
        if modes is not None:
            lam, v, inverse = modes
            with np.errstate(over="ignore", invalid="ignore"):  # a motion that overflows: trip says so
                self.rates = np.exp(np.outer(times, lam))  # (CHUNK, N)
                self.whole = ((v * self.rates[-1]) @ inverse).real
            return
        step = scipy.linalg.expm(m * h)
        powers = np.empty((CHUNK, *step.shape))
        powers[0], done = step, 1
        with np.errstate(over="ignore", invalid="ignore"):
            while done < CHUNK:  # by doubling: exp(M h)^(k + j) = exp(M h)^k exp(M h)^j, j = 1..k at once
                more = min(done, CHUNK - done)
                np.matmul(powers[done - 1], powers[:more], out=powers[done : done + more])
                done += more
        self.powers, self.whole = powers, powers[-1]

    def path(self, z: np.ndarray) -> np.ndarray:
        """The states (CHUNK, N) at h, 2 h, ... CHUNK h from z."""
        if self.modes is None:
            return self.powers @ z
        _, v, inverse = self.modes
        with np.errstate(over="ignore", invalid="ignore"):
            return ((self.rates * (inverse @ z)) @ v.T).real

    def crossing(self, j: int, start: np.ndarray, end: np.ndarray, surface) -> tuple[float, np.ndarray]:
        """The time from the chunk's start at which the solution crosses ``surface`` within its step
        j (from ``start`` to ``end``), and exp(M time)."""
        if self.modes is None:
            within, matrix = crossing_in(self.m, start, end, surface, self.h)
            return j * self.h + within, matrix if j == 0 else matrix @ self.powers[j - 1]
        within = crossing_in(self.m, start, end, surface, self.h, modes=self.modes)[0]
        lam, v, inverse = self.modes
        time = j * self.h + within
        with np.errstate(over="ignore", invalid="ignore"):
            return time, ((v * np.exp(lam * time)) @ inverse).real


def _trip_record(n: int, nz: int, passes: int, points: int) -> tuple[np.ndarray, ...]:
    """The compiled trip's output arrays (:func:`aselin.sim.kernel.trip`): room for ``passes``
    returns and ``points`` recorded states."""
    return (
        np.zeros(passes), np.zeros((passes, nz)), np.zeros((passes, n, n)), np.zeros((passes, n)),
        np.zeros((passes, n)), np.zeros(passes, dtype=np.int64), np.zeros(passes, dtype=np.int64),
        np.zeros((points, nz)), np.zeros(6, dtype=np.int64),
    )  # fmt: skip


class _TripTables:
    """A flow's regions as the compiled trip reads them (:func:`aselin.sim.kernel.trip`): per
    slot M, its modes and its switching surfaces, in arrays of room for ROOM slots (grown by
    doubling); each prepared when the trip first reaches it."""

    ROOM = 4

    def __init__(self, flow: _Flow) -> None:
        self.flow = flow
        self.slots = np.full(kernel.REGIONS, -1, dtype=np.int64)
        self.count = 0
        self._arrays: tuple | None = None

    def _room(self, nz: int) -> None:
        """Arrays for twice the slots (ROOM at first), the prepared ones copied."""
        size, surfaces = max(self.ROOM, 2 * self.count), kernel.MAX_SURFACES
        arrays = (
            self.slots, np.zeros(size, dtype=np.bool_), np.zeros((size, nz), complex),
            np.zeros((size, nz, nz), complex), np.zeros((size, nz, nz), complex), np.zeros((size, nz, nz)),
            np.zeros((size, surfaces, nz)), np.zeros((size, surfaces, nz)), np.zeros((size, surfaces)),
            np.zeros((size, surfaces)), np.zeros((size, surfaces), dtype=np.int64), np.zeros(size, dtype=np.int64),
        )  # fmt: skip
        if self._arrays is not None:
            for new, old in zip(arrays[1:], self._arrays[1:], strict=True):
                new[: self.count] = old[: self.count]
        self._arrays = arrays

    def prepare(self, number: int) -> None:
        flow, region = self.flow, kernel.region_of(number)
        prop = flow.propagator(flow.step)
        m = prop.system((region, False))
        if self._arrays is None or self.count == self._arrays[1].size:
            self._room(m.shape[0])
        _, has_modes, lam, v, inverse, matrices, surfaces, fm, edges, sides, entered, counts = self._arrays
        k = self.count
        modes = prop.modes((region, False))
        has_modes[k], matrices[k] = modes is not None, m
        if modes is not None:
            lam[k], v[k], inverse[k] = modes
        surfaces[k], fm[k], edges[k], sides[k], entered[k], counts[k] = prop.surface_rows((region, False))
        self.slots[number] = k
        self.count += 1

    def arrays(self) -> tuple:
        """(slots, has_modes, lam, v, inverse, m, surfaces, f M, edges, sides, entered, counts)."""
        return self._arrays


class _Flow:
    """The exact piecewise-linear flow of a design's hinge with freeplay at one airspeed, without
    gust or command."""

    def __init__(self, pieces: Pieces, speed: float) -> None:
        self.pieces = pieces  # or anything with its n, g, gz, delta, model, constant_input, surfaces, initial_region
        self.speed = speed
        self.n = self.pieces.n
        self.g = self.pieces.g
        self.delta = self.pieces.delta
        self._props: dict[float, Propagator] = {}
        self._chunks: dict[Region, _Steps] = {}
        self.step: float | None = None  # [s] between the points at which switchings are watched
        self._tables = _TripTables(self)
        self._record = _trip_record(self.n, self.n + EXTRA, 8, 4096)

    def propagator(self, dt: float) -> Propagator:
        if dt not in self._props:
            self._props[dt] = Propagator(self.pieces, self.speed, dt, (0.0, 0.0), (0.0, 0.0))
        return self._props[dt]

    def augmented(self, x: np.ndarray) -> np.ndarray:
        z = np.zeros(self.n + EXTRA)
        z[: self.n] = x
        z[self.n], z[self.n + 2], z[self.n + 3] = 1.0, 1.0, 1.0
        return z

    def start_region(self, z: np.ndarray) -> Region:
        """The region just after crossing the section into contact on the positive edge."""
        region = self.pieces.initial_region(z, 0.0)
        return (POSITIVE, region[1], region[2])

    def field(self, region: Region, z: np.ndarray) -> np.ndarray:
        return (self.propagator(1.0).system((region, False)) @ z)[: self.n]

    def _steps(self, region: Region) -> _Steps:
        """The region's exact solution over CHUNK steps of h (fixed at the flow's first trip)."""
        if region not in self._chunks:
            modes = self.propagator(self.step).modes((region, False))
            self._chunks[region] = _Steps(self.propagator(1.0).system((region, False)), self.step, modes)
        return self._chunks[region]

    def _next_switch(self, region: Region, z: np.ndarray) -> tuple[tuple[float, object] | None, np.ndarray]:
        """The first switching surface the exact solution from z crosses within CHUNK steps: (time,
        surface, exp(M time)), or None; and the chunk's points (all of them, or those before it)."""
        steps = self._steps(region)
        found, f_all, edges, sides = self.propagator(1.0).watched(region)
        with np.errstate(over="ignore", invalid="ignore"):  # a motion that overflows: trip reports it
            path = steps.path(z)  # (CHUNK, N)
            h = sides * (path @ f_all.T - edges)  # < 0 past a surface
        past = h < 0
        if not past.any():
            return None, path
        first = np.where(past.any(axis=0), np.argmax(past, axis=0), CHUNK)
        j = int(first.min())
        eps = np.finfo(float).eps
        best = None
        for i in np.flatnonzero(first == j):
            surface = found[i]
            h0 = surface.side * (float(surface.f @ z) - surface.edge)
            tol = max(1e-9 * abs(surface.edge), 64 * eps * float(np.abs(surface.f) @ np.abs(z)))
            if j == 0 and h0 <= tol:
                time, matrix = 0.0, np.eye(steps.m.shape[0])  # just entered through it, and leaving at once
            else:
                start = z if j == 0 else path[j - 1]
                time, matrix = steps.crossing(j, start, path[j], surface)
            if best is None or time < best[0]:
                best = (time, surface, matrix)
        return best, path[:j]

    def trip(self, x0: np.ndarray, period_guess: float, returns: int | None = None) -> _Pass:
        """From x0 on the section (entering contact) to its ``returns``-th return to the section,
        exactly; with ``returns`` None, to the return nearest ``period_guess`` after it (an orbit
        whose harmonics close the gap twice a period crosses the section twice).

        The trip is compiled (:func:`aselin.sim.kernel.trip`) on each region's modes, prepared as
        it reaches them; where a piece has none (a defective or ill-conditioned matrix) it is taken
        here instead (:meth:`interpreted_trip`), with the powers of exp(M h) and scipy's expm."""
        if not (np.isfinite(period_guess) and period_guess > 0) or not np.all(np.isfinite(x0)):
            raise OrbitError("orbit", f"no period to follow at {self.speed:g} m/s (the start is not an orbit's)")
        if self.step is None:
            self.step = period_guess / (STEPS_PER_PERIOD * SUBSTEPS)
        z = self.augmented(x0)
        region = kernel.region_id(self.start_region(z))
        horizon = 4.0 * period_guess if returns is not None else 1.6 * period_guess
        grid = (float(self.step), float(horizon), 0 if returns is None else int(returns), self.n, CHUNK)
        out = self._record
        if self._tables.slots[region] < 0:
            self._tables.prepare(region)
        while True:
            code = kernel.trip((z, region), grid, self._tables.arrays(), out)
            if code == kernel.NEED:
                self._tables.prepare(int(out[8][kernel.TRIP_ASKED]))
            elif code == kernel.FULL:
                self._record = out = _trip_record(self.n, z.size, 2 * out[0].size, 2 * out[7].shape[0])
            else:
                break
        if code == kernel.FALLBACK:
            return self.interpreted_trip(x0, period_guess, returns)
        if code == kernel.SLIDING:
            raise OrbitError("orbit", f"the motion slides on a switching surface at {self.speed:g} m/s")
        if code == kernel.OVERFLOW:
            raise OrbitError("orbit", f"the motion grows without bound at {self.speed:g} m/s")
        t, ends, phis, minus, plus, switchings, counts, points, ints = out
        found = [
            _Pass(float(t[k]), ends[k].copy(), phis[k].copy(), minus[k].copy(), plus[k].copy(), int(switchings[k]),
                  k + 1, points[: counts[k]].copy())
            for k in range(int(ints[kernel.TRIP_FOUND]))
        ]  # fmt: skip
        if code == kernel.DONE:
            return self._differentiable(found[-1])
        return self._nearest([] if returns is not None else found, period_guess, horizon)

    def _differentiable(self, trip: _Pass) -> _Pass:
        """``trip``, refused where it grazed a switching surface (the field tangent to it: the
        saltation, and so the return map's Jacobian, is not defined)."""
        if not np.all(np.isfinite(trip.phi)):
            raise OrbitError("orbit", f"the motion grazes a switching surface at {self.speed:g} m/s")
        return trip

    def _nearest(self, found: list[_Pass], period_guess: float, horizon: float) -> _Pass:
        """Of the returns found within the horizon, the one whose period is nearest ``period_guess``
        (none: refused; a trip that was asked for a number of returns passes none)."""
        if found:
            return self._differentiable(min(found, key=lambda p: abs(p.period - period_guess)))
        raise OrbitError(
            "orbit",
            f"the motion does not return to the gap's edge within {horizon / period_guess:.1f} periods at "
            f"{self.speed:g} m/s",
        )

    def interpreted_trip(self, x0: np.ndarray, period_guess: float, returns: int | None = None) -> _Pass:
        """:meth:`trip`, interpreted: each chunk's points from the modes or exp(M h)'s powers."""
        n = self.n
        if self.step is None:
            self.step = period_guess / (STEPS_PER_PERIOD * SUBSTEPS)
        z = self.augmented(x0)
        region = self.start_region(z)
        phi = np.eye(n)
        t, switchings, immediate = 0.0, 0, 0
        found: list[_Pass] = []
        horizon = 4.0 * period_guess if returns is not None else 1.6 * period_guess
        record: list[np.ndarray] = [z[None, :]]
        while t < horizon:
            switch, path = self._next_switch(region, z)
            record.append(path)
            if switch is None:
                whole = self._steps(region).whole
                with np.errstate(over="ignore", invalid="ignore"):  # checked just below
                    z, t = whole @ z, t + CHUNK * self.step
                    phi = whole[:n, :n] @ phi
                immediate = 0
                if not np.all(np.isfinite(z)) or not np.all(np.isfinite(phi)):
                    raise OrbitError("orbit", f"the motion grows without bound at {self.speed:g} m/s")
                continue
            s, surface, step = switch  # step = exp(M s), from the root-finding
            immediate = immediate + 1 if s == 0.0 else 0
            if immediate > 8:
                raise OrbitError("orbit", f"the motion slides on a switching surface at {self.speed:g} m/s")
            z, t = step @ z, t + s
            phi = step[:n, :n] @ phi
            f_minus, f_plus = self.field(region, z), self.field(surface.entered, z)
            normal = surface.f[:n]
            switchings += 1
            record.append(z[None, :])
            if region[0] == GAP and surface.entered[0] == POSITIVE:
                found.append(_Pass(t, z, phi, f_minus, f_plus, switchings, len(found) + 1, np.vstack(record)))
                if returns is not None and len(found) == returns:
                    return self._differentiable(found[-1])
            with np.errstate(divide="ignore", invalid="ignore"):  # a grazing: the pass is refused (_nearest)
                phi = phi + np.outer(f_plus - f_minus, normal @ phi) / (normal @ f_minus)  # saltation
            region = surface.entered
        return self._nearest([] if returns is not None else found, period_guess, horizon)

    def samples(self, x0: np.ndarray, period: float, count: int = SAMPLES) -> np.ndarray:
        """The orbit's augmented state at ``count`` + 1 instants over one period."""
        prop = self.propagator(period / count)
        z = self.augmented(x0)
        t_grid = np.linspace(0.0, period, count + 1)
        return event_loop(prop, z, self.start_region(z), t_grid, 0.0)[0]


def _residual(flow: _Flow, x0: np.ndarray, period: float, returns: int | None) -> tuple[_Pass, np.ndarray, float]:
    trip = flow.trip(x0, period, returns)
    r = trip.end[: flow.n] - x0
    return trip, r, float(np.linalg.norm(r) / max(np.linalg.norm(x0), np.finfo(float).tiny))


def _newton(
    flow: _Flow, x0: np.ndarray, period: float, effort: tuple[int, int] = (MAX_NEWTON, 5)
) -> tuple[np.ndarray, _Pass, list[float], int]:
    """Newton on P(x0) - x0 = 0, g . x0 = delta (least squares on the bordered system), the step
    halved while it does not reduce the residual (so that a start between two orbits does not
    jump to the farther one)."""
    g, delta = flow.g, flow.delta
    trip, r, size = _residual(flow, x0, period, None)
    returns = trip.returns  # fixed from here on: the same orbit's section crossings
    residuals = [size]
    steps, halvings = effort  # at most: Newton steps, and halvings of one step
    for iteration in range(steps):
        if size <= TOLERANCE:
            return x0, trip, residuals, iteration
        projection = np.eye(flow.n) - np.outer(trip.f_minus, g) / (g @ trip.f_minus)
        jacobian = np.vstack([projection @ trip.phi - np.eye(flow.n), g[None, :]])
        rhs = -np.concatenate([r, [g @ x0 - delta]])
        step = np.linalg.lstsq(jacobian, rhs, rcond=None)[0]
        for _ in range(halvings):
            try:
                trial = _residual(flow, x0 + step, trip.period, returns)
            except OrbitError:
                trial = None
            if trial is not None and trial[2] < size:
                break
            step = 0.5 * step
        else:
            if size <= ROUND_OFF:  # converged to the round-off of the exact flow's event times
                return x0, trip, residuals, iteration
            raise OrbitError("orbit", f"Newton stalled at {flow.speed:g} m/s (residual {size:.1e})")
        x0 = x0 + step
        trip, r, size = trial
        residuals.append(size)
    raise OrbitError("orbit", f"Newton did not converge at {flow.speed:g} m/s (residual {size:.1e})")


def exact_orbit(
    design: Design,
    speed: float,
    x0: np.ndarray,
    period: float,
    *,
    actuator: str | None = None,
    saturate: bool = False,
) -> Orbit:
    """The exact periodic orbit through the section nearest the start (x0 [state], period [s])."""
    check_design(design)
    speed = AIRSPEED.validate("speed", speed)
    kind = freeplay_hinge(design, actuator)
    flow = _Flow(Pieces(design, kind, speed, saturate=saturate), speed)
    return _orbit(flow, np.asarray(x0, dtype=float), float(period))


def _orbit(
    flow: _Flow, x0: np.ndarray, period: float, *, samples: int = SAMPLES, effort: tuple[int, int] = (MAX_NEWTON, 5)
) -> Orbit:
    x0, trip, residuals, iterations = _newton(flow, x0, period, effort)
    n = flow.n
    # an earlier return may close already: the orbit of that shorter period (the first return, or
    # for an orbit that touches the edge twice an oscillation, a later one: each divisor in turn)
    for j in (j for j in range(1, trip.returns) if trip.returns % j == 0):
        try:
            first = flow.trip(x0, trip.period * j / trip.returns, j)
        except OrbitError:
            break
        if np.linalg.norm(first.end[:n] - x0) <= 1e-8 * np.linalg.norm(x0):
            x0, trip, residuals, iterations = _newton(flow, x0, first.period, effort)
            break
    saltation = np.eye(n) + np.outer(trip.f_plus - trip.f_minus, flow.g) / (flow.g @ trip.f_minus)
    monodromy = saltation @ trip.phi
    values, vectors = np.linalg.eig(monodromy)
    along = np.abs(vectors.conj().T @ trip.f_plus) / np.linalg.norm(trip.f_plus)
    trivial = int(np.argmax(along))
    others = np.delete(values, trivial)
    others = others[np.argsort(-np.abs(others))]
    # the amplitude from the watch points of the converged trip (STEPS_PER_PERIOD x SUBSTEPS a period,
    # and every switching), or from a uniform sampling when ``samples`` asks for more
    x = trip.points[:, :n] if samples <= STEPS_PER_PERIOD * SUBSTEPS else flow.samples(x0, trip.period, samples)[:, :n]
    relative = x @ flow.g
    beta_row = flow.pieces.model((GAP, 0, 0)).c[flow.pieces.model((GAP, 0, 0)).outputs.index("beta")]
    beta = x @ beta_row
    return Orbit(
        speed=flow.speed,
        period_s=trip.period,
        state=x0,
        amplitude_ratio=0.5 * float(relative.max() - relative.min()) / flow.delta,
        rms_beta=float(np.sqrt(np.mean((beta[:-1] - beta[:-1].mean()) ** 2))),
        multipliers=others,
        trivial_multiplier=complex(values[trivial]),
        iterations=iterations,
        residuals=tuple(residuals),
        switchings=trip.switchings,
        half_gap=flow.delta,
        period_multiple=period_multiple((trip.points[:, :n] @ flow.g), flow.delta),
    )


def period_multiple(relative: np.ndarray, delta: float) -> int:
    """How many times a period an orbit crosses the whole gap, from its negative edge to its positive
    one: ``relative`` (Delta [rad]) in time order over one period, with every switching instant,
    ``delta`` the half-gap [rad]. 1 for a simple cycle, n for a motion that repeats only after n
    oscillations; an excursion that turns back inside the gap (a wiggle of the harmonics, a second
    touch of the same edge) is no oscillation, so a plain count of crossings of the mean would
    overcount it. At least 1 (an orbit that touches one edge only)."""
    tol = 1e-6 * delta
    edges = np.sign(relative) * (np.abs(relative) >= delta - tol)  # +1, -1 on each edge, 0 inside the gap
    edges = edges[edges != 0]
    rises = np.count_nonzero((np.roll(edges, 1) < 0) & (edges > 0))  # cyclically: the period wraps round
    return max(1, int(rises))


def _df_start(flow: _Flow, design: Design, kind: str, point) -> tuple[np.ndarray, float]:
    """The first harmonic of a DF cycle (an ``LcoPoint``) on the section: its mode at the DF gain,
    scaled to the cycle's amplitude, where Delta rises through +delta; and its period."""
    gains = flow.pieces.gains
    free = region_model(design, kind, gains, 0.0, None).state_matrix(point.speed)
    closed = region_model(design, kind, gains, 1.0, None).state_matrix(point.speed)
    lam, vec = np.linalg.eig((1 - point.contact) * free + point.contact * closed)
    omega = 2 * np.pi * point.frequency_hz
    v = vec[:, int(np.argmin(np.abs(lam - 1j * omega)))]
    c = point.amplitude_ratio * flow.delta / (flow.g @ v)  # Delta(t) = A cos(omega t)
    return np.real(c * v * np.exp(-1j * np.arccos(1.0 / point.amplitude_ratio))), 2 * np.pi / omega


def orbit_from_df(design: Design, point, *, actuator: str | None = None, saturate: bool = False) -> Orbit:
    """The exact orbit started from a describing-function cycle (an ``LcoPoint``), by Newton from
    its first harmonic (:func:`_df_start`)."""
    check_design(design)
    kind = freeplay_hinge(design, actuator)
    flow = _Flow(Pieces(design, kind, float(point.speed), saturate=saturate), float(point.speed))
    return _orbit(flow, *_df_start(flow, design, kind, point))


# --- continuation in airspeed ----------------------------------------------------------------

MAX_BRANCH_POINTS = 120  # points of a continued branch, both ways: a bound on its work
MAX_AMPLITUDE_RATIO = 60.0  # a branch is followed while its cycle stays below this many half-gaps
CORRECTOR_STEPS = 8
MAX_STRETCH = 1.5  # a corrected point farther than this many arclength steps from the last has jumped branch
BIFURCATION_MULTIPLIER = 0.15  # how near +1 (fold) or -1 (period doubling) a multiplier must be at one


@dataclass(frozen=True)
class Bifurcation(JsonResult):
    """A fold (a stable and an unstable branch meet, the branch turns back in airspeed) or a
    period doubling (a Floquet multiplier through -1) found along a continued branch."""

    JSON = ("speed", "kind", "amplitude_ratio")

    speed: float  # [m/s]
    kind: str  # "fold" | "period-doubling"
    amplitude_ratio: float  # A/delta there [-]


@dataclass(frozen=True)
class Branch:
    """A branch of exact orbits continued in airspeed (pseudo-arclength), in arclength order."""

    orbits: tuple[Orbit, ...]
    bifurcations: tuple[Bifurcation, ...]
    stop: str  # why the continuation ended, in words

    @property
    def speeds(self) -> np.ndarray:
        return np.array([o.speed for o in self.orbits])


class _Continuation:
    """Pseudo-arclength continuation of (x0, V): the orbit's section state and the airspeed, in
    coordinates scaled by the starting orbit's own state amplitudes and 1 m/s."""

    def __init__(self, design: Design, kind: str, saturate: bool, start: Orbit, returns: int) -> None:
        self.design, self.kind, self.saturate, self.returns = design, kind, saturate, returns
        self._flows: dict[float, _Flow] = {}
        flow = self.flow(start.speed)
        samples = flow.samples(start.state, start.period_s)[:, : flow.n]
        peak = np.abs(samples).max(axis=0)
        self.scale = np.maximum(peak, 1e-6 * peak.max())

    def flow(self, speed: float) -> _Flow:
        if speed not in self._flows:
            if len(self._flows) > 64:
                self._flows.clear()
            self._flows[speed] = _Flow(Pieces(self.design, self.kind, speed, saturate=self.saturate), speed)
        return self._flows[speed]

    def residual(self, y: np.ndarray, period: float) -> tuple[np.ndarray, _Pass]:
        x0, speed = y[:-1] * self.scale, float(y[-1])
        flow = self.flow(speed)
        trip = flow.trip(x0, period, self.returns)
        return np.concatenate([(trip.end[: flow.n] - x0) / self.scale, [(flow.g @ x0 - flow.delta) / flow.delta]]), trip

    def jacobian(self, y: np.ndarray, trip: _Pass, r: np.ndarray) -> np.ndarray:
        """(n + 1, n + 1): exact in x0, by a finite difference in V."""
        flow = self.flow(float(y[-1]))
        n = flow.n
        projection = np.eye(n) - np.outer(trip.f_minus, flow.g) / (flow.g @ trip.f_minus)
        jx = np.vstack(
            [(projection @ trip.phi - np.eye(n)) * self.scale / self.scale[:, None], flow.g * self.scale / flow.delta]
        )
        h = 1e-6 * max(abs(float(y[-1])), 1.0)
        shifted = y.copy()
        shifted[-1] += h
        jv = (self.residual(shifted, trip.period)[0] - r) / h
        return np.column_stack([jx, jv])

    def tangent(self, y: np.ndarray, period: float, previous: np.ndarray | None) -> np.ndarray:
        r, trip = self.residual(y, period)
        t = np.linalg.svd(self.jacobian(y, trip, r))[2][-1]
        if previous is not None and t @ previous < 0:
            t = -t
        return t

    def correct(self, y_pred: np.ndarray, t: np.ndarray, period: float) -> tuple[np.ndarray, _Pass, np.ndarray] | None:
        """Newton on the orbit's equations and t . (y - y_pred) = 0; the point, its trip and the
        tangent there (from the last Jacobian, oriented along ``t``), or None."""
        y = y_pred.copy()
        jacobian = None
        for _ in range(CORRECTOR_STEPS):
            try:
                r, trip = self.residual(y, period)
            except OrbitError:
                return None
            if jacobian is not None and np.linalg.norm(r[:-1]) <= 10 * TOLERANCE * np.linalg.norm(y[:-1]):
                tangent = np.linalg.svd(jacobian)[2][-1]
                return y, trip, tangent if tangent @ t > 0 else -tangent
            try:
                jacobian = self.jacobian(y, trip, r)
            except OrbitError:
                return None
            rhs = -np.concatenate([r, [t @ (y - y_pred)]])
            y = y + np.linalg.lstsq(np.vstack([jacobian, t[None, :]]), rhs, rcond=None)[0]
            period = trip.period
        return None


def continue_branch(
    design: Design,
    start: Orbit,
    speed_range: tuple[float, float],
    *,
    actuator: str | None = None,
    saturate: bool = False,
    step: float = 0.5,
) -> Branch:
    """Follow the orbit ``start`` in airspeed within ``speed_range`` [m/s] both ways, through
    folds, by pseudo-arclength continuation (``step`` [m/s], the first arclength step, grown
    and shrunk with the corrector's work); the folds and period doublings on the way."""
    check_design(design)
    kind = freeplay_hinge(design, actuator)
    low, high = speed_range
    flow = _Flow(Pieces(design, kind, start.speed, saturate=saturate), start.speed)
    returns = flow.trip(start.state, start.period_s).returns
    c = _Continuation(design, kind, saturate, start, returns)
    y0 = np.concatenate([start.state / c.scale, [start.speed]])
    halves: list[list[Orbit]] = []
    stops = []
    for direction in (1.0, -1.0):
        t = direction * c.tangent(y0, start.period_s, None)
        y, period, ds = y0, start.period_s, step
        points: list[Orbit] = []  # each corrected point, confirmed by Newton at its speed
        stop = "the point limit"
        while len(points) < MAX_BRANCH_POINTS // 2:
            found = c.correct(y + ds * t, t, period)
            if found is None or np.linalg.norm(found[0] - y) > MAX_STRETCH * ds:  # failed, or jumped
                # (the corrected point is ds from the last along t, and near it across t on this branch)
                ds *= 0.5
                if ds < step / 32:
                    stop = "the corrector failed (a switching sequence that changes, or sliding) or jumped branch"
                    break
                continue
            y, trip, t = found
            period = trip.period
            speed = float(y[-1])
            if not low <= speed <= high:
                stop = f"the speed range's end ({speed:.2f} m/s)"
                break
            try:
                orbit = _orbit(c.flow(speed), y[:-1] * c.scale, period, samples=BRANCH_SAMPLES)
            except OrbitError:
                stop = "the orbit was lost (Newton from the continued point failed)"
                break
            points.append(orbit)
            if orbit.amplitude_ratio > MAX_AMPLITUDE_RATIO:
                stop = f"the amplitude limit (A/delta {MAX_AMPLITUDE_RATIO:g}): towards linear flutter"
                break
            ds = min(2.0 * step, 1.3 * ds)
        halves.append(points)
        stops.append(stop)
    orbits = (*halves[1][::-1], start, *halves[0])
    return Branch(
        orbits,
        _bifurcations(orbits),
        "; ".join(f"{w}: {s}" for w, s in zip(("one way", "the other"), stops, strict=True)),
    )


def _bifurcations(orbits: tuple[Orbit, ...]) -> tuple[Bifurcation, ...]:
    """Folds where the speed turns back along the branch; period doublings where the number of
    real multipliers below -1 changes."""
    found = []
    speeds = np.array([o.speed for o in orbits])

    def near(o: Orbit, value: float) -> bool:  # a non-trivial multiplier close to ``value``
        return bool(o.multipliers.size) and float(np.min(np.abs(o.multipliers - value))) < BIFURCATION_MULTIPLIER

    # A turn of the speed along the branch is a fold only where a multiplier passes +1 there; a
    # corrector that jumped to a neighbouring branch turns the speed too, with no multiplier near 1.
    for k in range(1, len(orbits) - 1):
        if (speeds[k] - speeds[k - 1]) * (speeds[k + 1] - speeds[k]) < 0 and near(orbits[k], 1.0):
            found.append(Bifurcation(float(speeds[k]), "fold", orbits[k].amplitude_ratio))

    def real_negative(o: Orbit) -> np.ndarray:  # not the round-off multipliers near 0
        mu = o.multipliers
        return mu.real[(np.abs(mu.imag) <= 1e-9 * np.abs(mu)) & (mu.real < -0.5)]

    for a, b in itertools.pairwise(orbits):
        # a real multiplier through -1; not a complex pair that meets on the negative axis (which
        # changes the count of real negative multipliers by two)
        ra, rb = real_negative(a), real_negative(b)
        odd = np.count_nonzero(ra < -1) % 2 != np.count_nonzero(rb < -1) % 2
        if ra.size == rb.size and odd and (near(a, -1.0) or near(b, -1.0)):
            found.append(
                Bifurcation(0.5 * (a.speed + b.speed), "period-doubling", 0.5 * (a.amplitude_ratio + b.amplitude_ratio))
            )
    return tuple(sorted(found, key=lambda f: f.speed))


def section_state(response) -> np.ndarray | None:
    """The state of a simulated response at its last crossing of the section (Delta rising through
    +delta), linearly interpolated between samples; None if it never crosses."""
    rel = response.relative
    delta = response.half_gap
    up = np.flatnonzero((rel[:-1] < delta) & (rel[1:] >= delta))
    if up.size == 0:
        return None
    i = int(up[-1])
    w = (delta - rel[i]) / (rel[i + 1] - rel[i])
    return response.states[i] + w * (response.states[i + 1] - response.states[i])


# --- the exact cycles of a design at a list of speeds --------------------------------------------

TRANSIENT_PERIODS = 40  # a seed that Newton cannot take directly is first simulated this long
DF_EFFORT = (8, 2)  # Newton steps and halvings spent on a DF seed (one that converges does so in a few)
RESEED = 10  # speeds between two simulations seeding a stable DF branch that no orbit follows yet
SAME_ORBIT = 1e-6  # two orbits at a speed are one when amplitude and period agree to this
# At every speed, simulations from rest with the surface turned by these many half-gaps (also
# validate-lco's: the freeplay makes several attractors) are run SETTLE_T_END [s] each, and the
# exact orbit sought through where each settles, guessed at one, two and three of its periods (an
# orbit of a longer period closes at a multiple)
SIMULATION_STARTS = (2.0, 4.0, 8.0, 16.0)
SETTLE_T_END = 20.0
LOOK_T = 3.0  # [s] each start is first simulated this long: at rest by then, or on a stable orbit, it is not run on
SECOND_LOOK_T = 8.0  # [s] ... and, if not, this long: on a stable orbit by then, it is not run on either
PERIOD_MULTIPLES = (1, 2, 3)
# A settled simulation is on a stable orbit when their amplitudes agree to this fraction (the
# simulation's own settling test: the amplitude of its last two fifths agrees to 3 %)
SETTLED_ON = 0.03


@dataclass(frozen=True)
class SettledMotion(JsonResult):
    """Where a simulation from rest with the surface turned by ``start_ratio`` half-gaps went, and
    what it is:

    - ``"orbit"``: a stable exact orbit (listed with the result's orbits),
    - ``"rest"``: it died out inside the gap,
    - ``"not-periodic"``: it settled (its amplitude steady), but on no periodic orbit of one, two or
      three of its periods (quasi-periodic, chaotic, or of a longer period),
    - ``"unsettled"``: its amplitude was still changing after ``SETTLE_T_END``,
    - ``"sliding"``: it slides on a switching surface, which the piecewise-linear model does not describe,
    - ``"beyond-model"``: it settled past :data:`aselin.analysis.lco.MAX_CYCLE_DEG` or grew without bound.
    """

    JSON = ("speed", "start_ratio", "outcome", "amplitude_ratio", "frequency_hz")

    speed: float  # [m/s]
    start_ratio: float  # the initial surface rotation over delta [-]
    outcome: str
    amplitude_ratio: float | None  # of the last fifth of the simulation [-]; None where the 3 s look
    # found it at rest, or it slid or overflowed, or grew beyond the model
    frequency_hz: float | None  # of the last fifth [Hz]; None likewise, or if it died out


@dataclass(frozen=True)
class ExactLcoResult:
    """The exact cycles at each speed, seeded by the describing function, continued from the
    neighbouring speeds and through where simulations settle; their bifurcations."""

    df: LcoResult
    orbits: tuple[Orbit, ...]  # by increasing speed, distinct at each speed, within MAX_CYCLE_DEG
    predicted: tuple[bool, ...]  # each orbit's: a DF cycle's seed converged to it (else: a branch the DF misses)
    bifurcations: tuple[Bifurcation, ...]
    continued: tuple[Branch, ...]  # the branches continued in airspeed (for the figures)
    saturated: bool = False  # the EMA's current and speed limits were applied (``saturate``)
    motions: tuple[SettledMotion, ...] = ()  # the seeding simulations, by speed and start
    beyond_model: tuple[Orbit, ...] = ()  # orbits found larger than MAX_CYCLE_DEG (not in ``orbits``)

    @property
    def unstable_speeds(self) -> tuple[float, ...]:
        return self.df.unstable_speeds

    @property
    def branches(self) -> tuple[tuple[int, ...], ...]:
        return link_branches(list(self.orbits), np.asarray(self.df.speeds))

    @property
    def beyond_speeds(self) -> tuple[float, ...]:
        """The speeds at which the motion is beyond the model [m/s]: a stable orbit larger than
        MAX_CYCLE_DEG, or a seeding simulation that grew past it."""
        speeds = {o.speed for o in self.beyond_model if o.stable}
        speeds |= {m.speed for m in self.motions if m.outcome == "beyond-model"}
        return tuple(sorted(speeds))

    @property
    def not_periodic_speeds(self) -> tuple[float, ...]:
        """The speeds at which a simulation settled on a motion that is no periodic orbit found [m/s]."""
        return tuple(sorted({m.speed for m in self.motions if m.outcome == "not-periodic"}))

    @property
    def onset_speed(self) -> float | None:
        """The lowest speed with an orbit, or with a motion beyond the model [m/s]."""
        return min([o.speed for o in self.orbits] + list(self.beyond_speeds), default=None)

    def to_json(self) -> dict[str, object]:
        """``aselin lco --method exact --json``: the JSON of the DF's with the exact cycles, each with
        ``floquet_max`` and ``period_s`` (and ``predicted_by_df``; ``period_multiple``, the oscillations a
        period holds, and ``dominant_frequency_hz``, the frequency it oscillates at), the bifurcations, and
        ``limits_applied`` (the EMA's current and speed limits; false for the other hinges). Where the
        linear model is unstable, an orbit followed there is a point with ``"linearly_unstable": true``
        and its numbers (the point of nulls only where none is found); at a speed beyond the model, a
        point of nulls with ``"beyond_model": true``. ``simulated_motions``: where each seeding
        simulation went (:class:`SettledMotion`); ``not_periodic_speeds``: where one settled on no
        periodic orbit."""
        delta_deg = self.df.gap_deg / 2
        unstable = set(self.df.unstable_speeds)
        cycles = [
            {
                "speed": o.speed, "amplitude_ratio": o.amplitude_ratio, "amplitude_deg": o.amplitude_ratio * delta_deg,
                "frequency_hz": o.frequency_hz, "stable": o.stable, "linearly_unstable": o.speed in unstable,
                "beyond_model": False, "floquet_max": o.floquet_max, "period_s": o.period_s, "predicted_by_df": p,
                "period_multiple": o.period_multiple, "dominant_frequency_hz": o.dominant_frequency_hz,
            }
            for o, p in zip(self.orbits, self.predicted, strict=True)
        ]  # fmt: skip
        extra = ("floquet_max", "period_s", "predicted_by_df", "period_multiple", "dominant_frequency_hz")
        return {
            **cycles_json(self.df, cycles, self.onset_speed, self.branches, extra, beyond=self.beyond_speeds),
            "bifurcations": [b.to_json() for b in self.bifurcations],
            "limits_applied": self.saturated,
            "simulated_motions": [m.to_json() for m in self.motions],
            "not_periodic_speeds": list(self.not_periodic_speeds),
        }

    def plot(self, ax=None, **kwargs) -> Figure:
        """A/delta (top) and frequency (bottom) of the exact orbits, the continued branches and the
        DF's against airspeed, on two new axes or on ``ax`` (a pair); returns the Figure."""
        from aselin.plots.lco import plot_exact_lco

        return plot_exact_lco(self, axes=ax, **kwargs)[0]


def _seeded(flow: _Flow, design: Design, kind: str, point, saturate: bool) -> Orbit | None:
    """The exact orbit from a DF cycle: Newton from its first harmonic, else from where a simulation
    started on it settles (a stable orbit the harmonic is too far from)."""
    try:
        return orbit_from_df(design, point, actuator=kind, saturate=saturate)
    except OrbitError:
        pass
    x0, period = _df_start(flow, design, kind, point)
    try:
        response = simulate_freeplay(
            design, flow.speed, actuator=kind, t_end=TRANSIENT_PERIODS * period, dt=period / 64,
            saturate=saturate, initial_state=x0,
        )  # fmt: skip
    except InputError:
        return None
    x = section_state(response)
    if x is None or not response.lco.settled or response.lco.frequency_hz is None:
        return None
    try:
        return _orbit(flow, x, 1.0 / response.lco.frequency_hz, samples=BRANCH_SAMPLES)
    except OrbitError:
        return None


def _settled(
    flow: _Flow,
    design: Design,
    kind: str,
    saturate: bool,
    known: list[Orbit],
    *,
    starts: tuple[float, ...] = SIMULATION_STARTS,
    t_end: float = SETTLE_T_END,
) -> tuple[list[Orbit], list[SettledMotion]]:
    """Simulations from each of ``starts`` half-gaps at the flow's speed: the stable exact orbits
    where they settle that ``known`` lacks, and what each motion is (:class:`SettledMotion`).

    Each start is simulated LOOK_T [s] first: with the gap-open model stable, a motion inside the
    gap with no switching over its second half is at rest (it stays there and dies out); a motion
    already on a stable orbit is Newton's in a few steps. Any other is run on to SECOND_LOOK_T
    [s] and looked at again the same way (at rest, or on an orbit), and then, if it is on no
    orbit yet, to ``t_end`` [s] (most motions that settle do so within a few seconds: the second
    look spares them the rest); one still dying out is on no orbit yet, one that has settled is
    given to Newton at one, two and three of its periods."""
    speed = flow.speed
    found: list[Orbit] = []
    motions: list[SettledMotion] = []
    free = flow.pieces.model((GAP, 0, 0)).state_matrix(speed)
    rests = bool(np.all(np.linalg.eigvals(free).real < 0))  # the gap-open model is stable: a motion can rest
    for start in starts:

        def motion(outcome: str, lco=None, start=start) -> SettledMotion:
            numbers = (None, None) if lco is None else (lco.amplitude_ratio, lco.frequency_hz)
            return SettledMotion(speed, start, outcome, *numbers)

        try:
            looked = _looked(flow, design, kind, saturate=saturate, start=start, t_end=t_end, rests=rests)
            if looked is None:
                motions.append(motion("rest"))  # inside the gap, a stable linear motion: it stays there
                continue
            run, orbit = looked
        except InputError as err:
            if err.key == "simulation":  # it slides on a switching surface, which the model does not describe
                motions.append(motion("sliding"))
            elif err.key == "speed":  # it overflows: grows without bound
                motions.append(motion("beyond-model"))
            else:  # a start the simulation refuses (a surface turned past small angles): no motion
                continue
            continue
        lco = run.lco
        if not np.isfinite(lco.amplitude_ratio) or (lco.amplitude_deg > MAX_CYCLE_DEG and not lco.decaying):
            motions.append(motion("beyond-model"))
            continue
        if lco.amplitude_ratio <= 1.0:
            motions.append(motion("rest", lco))
            continue
        if orbit is None and not lco.decaying and lco.amplitude_deg <= MAX_CYCLE_DEG:
            orbit = _on_orbit(flow, run)  # (one still dying out is on no orbit yet)
        if orbit is not None and not any(_same(orbit, o) for o in (*known, *found)):
            found.append(orbit)
        outcome = "orbit" if orbit is not None else "not-periodic" if lco.settled else "unsettled"
        motions.append(motion(outcome, lco))
    return found, motions


def _looked(
    flow: _Flow, design: Design, kind: str, *, saturate: bool, start: float, t_end: float, rests: bool
) -> tuple[object, Orbit | None] | None:
    """One start of :func:`_settled` simulated through its looks: None where it is at rest at one
    (``rests``: the gap-open model is stable), else the simulation to judge and the stable orbit a
    look found it on (None: on none yet, simulated to ``t_end``)."""

    def at_rest(response) -> bool:  # inside the gap, with no switching, over the second half of ``response``
        half = response.t >= 0.5 * response.t[-1]
        quiet = response.switches.size == 0 or response.switches[-1] < 0.5 * response.t[-1]
        return rests and quiet and np.abs(response.relative[half]).max() < flow.delta

    look = freeplay_run(
        design, flow.speed, actuator=kind, beta0=start * flow.delta, t_end=min(t_end, LOOK_T), saturate=saturate
    )
    if at_rest(look.response):
        return None
    orbit = _on_orbit(flow, look.response, multiples=(1,))
    # run on from the look (the simulation to t_end from the start, to the bit: its first LOOK_T
    # seconds are not simulated twice), looking again at SECOND_LOOK_T: a motion at rest or on a
    # stable orbit by then is not run on
    run = look.response
    if orbit is None and t_end > SECOND_LOOK_T:
        look = look.extended(SECOND_LOOK_T)
        if at_rest(look.response):
            return None
        orbit = _on_orbit(flow, look.response, multiples=(1,))
        run = look.response
    if orbit is None:
        run = look.extended(t_end).response
    return run, orbit


def _on_orbit(flow: _Flow, run, multiples: tuple[int, ...] = PERIOD_MULTIPLES) -> Orbit | None:
    """The stable exact orbit a simulation is on (its amplitude within SETTLED_ON of the last
    window's), Newton from its last crossing of the section (or, for a motion that touches only the
    gap's negative edge, its mirror image: the model is odd in the state without gust or command)
    guessed at each of ``multiples`` of the simulated period in turn (after a period doubling the
    period-one orbit nearby is unstable and the motion is on the period-two one); or None."""
    lco = run.lco
    if lco.frequency_hz is None or lco.amplitude_ratio <= 1.0 or lco.decaying:
        return None
    x = section_state(run)
    if x is None:
        x = section_state(dataclasses.replace(run, relative=-run.relative, states=-run.states))
    if x is None:
        return None
    for multiple in multiples:
        try:
            orbit = _orbit(flow, x, multiple / lco.frequency_hz, samples=BRANCH_SAMPLES, effort=DF_EFFORT)
        except OrbitError:
            continue
        if orbit.stable and abs(orbit.amplitude_ratio / lco.amplitude_ratio - 1) < SETTLED_ON:
            return orbit
    return None


def _near(point, orbit: Orbit) -> bool:
    """A DF cycle whose amplitude and frequency an exact orbit has to 3 % (the orbit it would lead to)."""
    return (
        point.stable == orbit.stable
        and abs(point.amplitude_ratio / orbit.amplitude_ratio - 1) < 0.03
        and abs(point.frequency_hz / orbit.frequency_hz - 1) < 0.03
    )


def _same(a: Orbit, b: Orbit) -> bool:
    """One orbit found twice: the same period (to SAME_ORBIT) and amplitude (to 2e-3: amplitudes
    are taken from differently spaced points)."""
    return abs(a.period_s / b.period_s - 1) < SAME_ORBIT and abs(a.amplitude_ratio / b.amplitude_ratio - 1) < 2e-3


def exact_lco_analysis(
    design: Design,
    *,
    actuator: str | None = None,
    speeds: ArrayLike | None = None,
    saturate: bool = True,
    continuation: bool = True,
) -> ExactLcoResult:
    """The exact limit cycles at each speed of the DF analysis (:func:`aselin.analysis.lco.lco_analysis`,
    the same speeds), the EMA with its current and speed limits (``saturate``):

    1. going up in speed, each speed's orbits continued from the last speed's, each new DF branch
       seeded from its DF cycle (Newton, or a simulation from it when the harmonic is too far);
    2. at every speed (past linear flutter only for the EMA with its limits), simulations from several starts
       (:func:`_settled`), and the stable exact orbit where each settles: stable cycles coexist
       (the literature wing with a 1 deg gap at 55 m/s has two, at 4.35 and 4.41 Hz, and
       continuation from 50 m/s finds only the second, the simulations only the first);
    3. going down in speed, each stable orbit that step 2 or a DF seed found continued to the
       speeds below it that lack it (so that the orbits at a speed do not depend on which other
       speeds are listed);
    4. with ``continuation``, each branch followed in airspeed through its folds to find the
       bifurcations.

    Orbits larger than MAX_CYCLE_DEG are beyond the model: left out of ``orbits``, kept in
    ``beyond_model``."""
    check_design(design)
    kind = freeplay_hinge(design, actuator)
    require_gap(
        design, "the exact cycles", "they are of a given gap (the EMA's limits do not scale with it, as the "
        "describing function's ratios do)",
    )  # fmt: skip
    df = lco_analysis(design, actuator=kind, speeds=speeds)
    bounded = saturate and kind == "ema"  # the limits may bound a motion past linear flutter
    starts = [df.points[b[0]] for b in df.branches]
    at: dict[float, list[tuple[Orbit, bool, Orbit | None]]] = {}  # each speed's orbits, DF-led, predecessor
    motions: list[SettledMotion] = []
    previous: list[tuple[Orbit, Orbit | None]] = []  # each orbit of the last speed, and its own predecessor
    since_seed = RESEED
    for speed in map(float, df.speeds):
        unstable = speed in df.unstable_speeds
        points = [] if unstable else [p for p in df.points if p.speed == speed]
        # a simulation seeds a stable DF cycle where a DF branch begins and, while no stable orbit
        # is being followed, every RESEED speeds along it (at an unstable speed there is no DF cycle:
        # the orbits of the last speed are followed, unstable unless the EMA's limits bound them)
        following = any(o.stable for o, _ in previous)
        seeds = [p for p in points if p in starts or (p.stable and not following and since_seed >= RESEED)]
        if any(p.stable for p in seeds):
            since_seed = 0
        flow = _Flow(Pieces(design, kind, speed, saturate=saturate), speed)  # (its exponentials shared below)
        here = _orbits_at(design, kind, flow, saturate=saturate, points=points, starts=seeds, previous=previous)
        since_seed += 0 if unstable else 1
        if bounded or not unstable:  # (past linear flutter, every large motion of another hinge grows)
            extra, seen = _settled(flow, design, kind, saturate, [o for o, _, _ in here])
            here = sorted(here + [(o, False, None) for o in extra], key=lambda t: t[0].amplitude_ratio)
            motions += seen
        at[speed] = here
        previous = [(o, origin) for o, _, origin in here]
    _continue_down(design, kind, saturate, at)
    found = [(o, p) for speed in map(float, df.speeds) for o, p, _ in at[speed]]
    limit = MAX_CYCLE_DEG / (df.gap_deg / 2)
    within = [(o, p) for o, p in found if o.amplitude_ratio <= limit]
    orbits = tuple(o for o, _ in within)
    branches, bifurcations = _continued(design, kind, saturate, df, orbits) if continuation else ((), ())
    return ExactLcoResult(
        df, orbits, tuple(p for _, p in within), bifurcations, branches, bounded, tuple(motions),
        tuple(o for o, _ in found if o.amplitude_ratio > limit),
    )  # fmt: skip


def _continue_down(
    design: Design, kind: str, saturate: bool, at: dict[float, list[tuple[Orbit, bool, Orbit | None]]]
) -> None:
    """Each stable orbit with no predecessor (found by a DF seed or a simulation) continued to the
    speeds below it while it converges to a stable orbit those speeds lack (``at`` updated in place)."""
    speeds = sorted(at)
    for k in range(len(speeds) - 1, 0, -1):
        for orbit, _, origin in list(at[speeds[k]]):
            if origin is not None or not orbit.stable:
                continue
            below, x, period = k - 1, orbit.state, orbit.period_s
            while below >= 0:
                speed = speeds[below]
                flow = _Flow(Pieces(design, kind, speed, saturate=saturate), speed)
                try:
                    lower = _orbit(flow, x, period, samples=BRANCH_SAMPLES)
                except OrbitError:
                    break
                if not lower.stable or lower.amplitude_ratio <= 1.0 or any(_same(lower, o) for o, _, _ in at[speed]):
                    break
                at[speed] = sorted(at[speed] + [(lower, False, orbit)], key=lambda t: t[0].amplitude_ratio)
                below, x, period = below - 1, lower.state, lower.period_s


def _orbits_at(
    design: Design,
    kind: str,
    flow: _Flow,
    *,
    saturate: bool,
    points: list,
    starts: list,
    previous: list[tuple[Orbit, Orbit | None]],
) -> list[tuple[Orbit, bool, Orbit | None]]:
    """The distinct orbits at one speed, by amplitude, each with whether a DF cycle led to it and the
    last speed's orbit it was continued from: first the last speed's orbits continued (from the
    line through each and its predecessor), then each DF cycle that none of them matches (on the
    flow at that speed)."""
    speed = flow.speed
    here: list[tuple[Orbit, bool, Orbit | None]] = []

    def add(orbit: Orbit | None, predicted: bool, origin: Orbit | None) -> None:
        if orbit is None or orbit.amplitude_ratio <= 1.0:
            return
        for k, (o, p, source) in enumerate(here):
            if _same(orbit, o):
                here[k] = (o, p or predicted, source)
                return
        here.append((orbit, predicted, origin))

    for o, before in previous:
        x, period = o.state, o.period_s
        if before is not None and before.speed != o.speed:  # extrapolated along the branch
            ratio = (speed - o.speed) / (o.speed - before.speed)
            x, period = x + ratio * (x - before.state), period + ratio * (period - before.period_s)
        try:
            add(_orbit(flow, x, period, samples=BRANCH_SAMPLES), False, o)
        except OrbitError:
            try:  # the extrapolation overshot: from the last orbit itself
                add(_orbit(flow, o.state, o.period_s, samples=BRANCH_SAMPLES), False, o)
            except OrbitError:
                continue
    for point in points:
        matched = [k for k, (o, _, _) in enumerate(here) if _near(point, o)]
        if matched:  # this DF cycle's orbit is already here (continued from the last speed)
            o, _, origin = here[matched[0]]
            here[matched[0]] = (o, True, origin)
            continue
        try:
            orbit = _orbit(flow, *_df_start(flow, design, kind, point), samples=BRANCH_SAMPLES, effort=DF_EFFORT)
            add(orbit, True, None)
        except OrbitError:
            if point in starts:  # a DF branch begins: seed it by simulation
                add(_seeded(flow, design, kind, point, saturate), True, None)
    return sorted(here, key=lambda t: t[0].amplitude_ratio)


def _continued(
    design: Design, kind: str, saturate: bool, df: LcoResult, orbits: tuple[Orbit, ...]
) -> tuple[tuple[Branch, ...], tuple[Bifurcation, ...]]:
    """Each branch of ``orbits`` continued over the analysed speeds; the bifurcations on them, once each."""
    if not orbits:
        return (), ()
    low, high = float(np.min(df.speeds)), float(np.max(df.speeds))
    branches: list[Branch] = []
    bifurcations: list[Bifurcation] = []
    for chain in link_branches(list(orbits), np.asarray(df.speeds)):
        try:
            branch = continue_branch(
                design,
                orbits[chain[0]],
                (low, high),
                actuator=kind,
                saturate=saturate,
                step=max((high - low) / 30, 1e-3),
            )
        except OrbitError:
            continue
        branches.append(branch)
        for b in branch.bifurcations:
            if not any(b.kind == c.kind and abs(b.speed - c.speed) <= 5e-3 * c.speed for c in bifurcations):
                bifurcations.append(b)
    return tuple(branches), tuple(sorted(bifurcations, key=lambda b: b.speed))


@dataclass(frozen=True)
class CycleSurvey:
    """Every exact cycle found at each speed: by the exact method (``exact``), and the stable ones
    where simulations from the survey's own starts (and lengths) settle, within MAX_CYCLE_DEG."""

    exact: ExactLcoResult
    simulated: tuple[Orbit, ...]  # exact orbits through settled simulations, not among ``exact.orbits``
    starts: tuple[float, ...]  # the simulations' initial rotations, in half-gaps

    @property
    def orbits(self) -> tuple[Orbit, ...]:
        return tuple(sorted((*self.exact.orbits, *self.simulated), key=lambda o: (o.speed, o.amplitude_ratio)))

    def plot(self, ax=None, **kwargs) -> Figure:
        """RMS of the surface rotation over the gap against U / U_f (U_f the DF analysis's linear
        flutter speed unless ``flutter_speed`` [m/s] is given), on a new axes or on ``ax``; returns
        the Figure. Keywords: ``experiment`` (U/U_f, RMS/gap) and its label, ``title``."""
        from aselin.plots.lco import plot_cycle_survey_rms

        df = self.exact.df
        kwargs.setdefault("flutter_speed", df.linear_flutter_speed)
        if kwargs["flutter_speed"] is None:
            raise InputError("flutter_speed", "the model has no linear flutter speed to scale by: give one [m/s]")
        return plot_cycle_survey_rms(self, ax, gap=np.radians(df.gap_deg), **kwargs)[0]


def survey_cycles(
    design: Design,
    speeds: ArrayLike,
    *,
    actuator: str | None = None,
    starts: tuple[float, ...] = (2.0, 8.0),
    t_end: float = 20.0,
    continuation: bool = True,
) -> CycleSurvey:
    """:func:`exact_lco_analysis` at ``speeds``, and the exact orbit through each settled simulation
    from ``starts`` half-gaps (``t_end`` [s] each) that it did not find."""
    exact = exact_lco_analysis(design, actuator=actuator, speeds=speeds, continuation=continuation)
    kind, delta_deg = exact.df.actuator, exact.df.gap_deg / 2
    extra: list[Orbit] = []
    for speed in map(float, exact.df.speeds):
        if speed in exact.df.unstable_speeds:
            continue
        flow = _Flow(Pieces(design, kind, speed, saturate=exact.saturated), speed)
        known = [o for o in (*exact.orbits, *exact.beyond_model) if o.speed == speed]
        found = _settled(flow, design, kind, exact.saturated, known, starts=tuple(starts), t_end=t_end)[0]
        extra += [o for o in found if o.amplitude_ratio * delta_deg <= MAX_CYCLE_DEG]
    return CycleSurvey(exact, tuple(extra), tuple(starts))
