"""The piecewise-linear flow of an aeroservoelastic model with hinge freeplay and, for the EMA, its
two saturations: the linear pieces (:class:`Pieces`), their exact propagation (:class:`Propagator`)
and the located switchings (:func:`event_loop`). The time simulation (:mod:`aselin.sim.freeplay`)
and the exact periodic orbits (:mod:`aselin.analysis.orbits`) both run on it.

The freeplay makes the model piecewise linear with three regions of the relative rotation Delta
across it (far side of the gap minus the surface): contact below -delta, the open gap, contact
above +delta. In contact the drive sees the surface shifted by the gap edge (the beta_offset input
of :func:`aselin.models.ase.ase_airspeed_model`); in the gap it sees its own far side and carries no
torque. Each region is propagated exactly as the linear system it is and every switching instant is
located by root-finding on that exact solution. With the EMA its speed and current commands are each
limited or not: nine regions, each limit a switching surface of the same kind.

The event loop itself is compiled (:mod:`aselin.sim.kernel`, numba): it is the same steps on the
same matrices as the interpreted methods of :class:`Propagator`, which prepare each piece's
matrices and take a step wherever a piece's exponential cannot come from its modes. Compiled, a
20 s simulation of the baseline wing takes 20-50 ms instead of 230-280 ms.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from aselin.assembly import assemble
from aselin.design import Design
from aselin.errors import InputError
from aselin.models.airspeed import AirspeedModel
from aselin.models.ase import ase_airspeed_model
from aselin.models.drive import actuator_drive
from aselin.models.freeplay import require_gap
from aselin.sim import kernel

__all__ = [
    "BLOCK",
    "EXTRA",
    "GAP",
    "NEGATIVE",
    "POSITIVE",
    "SMALL_ANGLE",
    "SUBSTEPS",
    "Loop",
    "Pieces",
    "Propagator",
    "Region",
    "Resume",
    "Surface",
    "crossing_in",
    "drive_far_side",
    "event_loop",
    "propagate",
    "region_model",
]

GAP, POSITIVE, NEGATIVE = 0, 1, -1  # the freeplay's regions: the open gap, contact above +delta and below -delta


def crossing_in(
    m: np.ndarray, z0: np.ndarray, z1: np.ndarray, surface, width: float, *, exponential=None, modes=None
) -> tuple[float, np.ndarray | None]:
    """The time s in [0, width] at which the exact solution from z0 (z1 at ``width``) crosses the
    surface f . z = edge, and exp(M s): Newton on h(s) = f . exp(M s) z0 - edge, h' = f . M exp(M s)
    z0, started from the cubic through both ends' values and slopes and safeguarded by bisection
    (one or two exponentials, not brentq's eight); ``exponential(s)`` gives exp(M s) (scipy's
    expm by default). With ``modes``, M's (Lambda, V, V^-1), h and h' are sums over the modes
    instead, h(s) = sum_i (f V)_i exp(lambda_i s) (V^-1 z0)_i - edge, and no exp(M s) is formed
    (None is returned for it)."""
    f, edge = surface.f, surface.edge
    fm = f @ m
    if modes is not None:
        lam, v, inverse = modes
        weights = (f @ v) * (inverse @ z0)
        rates = weights * lam

        def evaluate(s: float) -> tuple[float, float, None]:
            e = np.exp(lam * s)
            return float((weights @ e).real) - edge, float((rates @ e).real), None

    else:
        if exponential is None:
            exponential = lambda s: scipy.linalg.expm(m * s)  # noqa: E731

        def evaluate(s: float) -> tuple[float, float, np.ndarray]:
            matrix = exponential(s)
            zs = matrix @ z0
            return float(f @ zs) - edge, float(fm @ zs), matrix

    lo, hi = 0.0, width
    h_lo, h_hi = float(f @ z0) - edge, float(f @ z1) - edge
    if h_lo * h_hi > 0:  # grazed: the sub-step points and exp(M s) z0 differ by round-off
        return 0.0, None if modes is not None else np.eye(m.shape[0])
    s = kernel.cubic_root(h_lo, float(fm @ z0) * width, h_hi, float(fm @ z1) * width) * width
    floor = 64 * np.finfo(float).eps * float(np.abs(f) @ np.abs(z0))  # round-off of f . z
    for _ in range(40):
        h, slope, matrix = evaluate(s)
        if h * h_lo > 0:
            lo, h_lo = s, h
        else:
            hi = s
        if abs(h) <= floor or hi - lo <= 1e-14 * max(width, 1e-300):
            return s, matrix
        step = s - h / slope if slope != 0 else 0.5 * (lo + hi)
        s = step if lo < step < hi else 0.5 * (lo + hi)
    return s, matrix


# The part of a step at a switching takes exp(M s) from M's eigenvectors where they reproduce scipy's
# expm to this (relative to its largest entry): a product instead of a Pade approximant
EIGEN_AGREEMENT = 1e-11
MODES_CONDITION = 1e8  # V's condition number above which a piece's modes are not used
SMALL_ANGLE = 1.6  # [rad] (about 90 deg): the largest initial surface rotation accepted
SUBSTEPS = 8  # points per sample step at which the switching surfaces are watched
# Sample steps propagated at once between switchings (one product and one check for the block,
# the steps before the first that crosses a surface kept): most steps cross none.
BLOCK = 8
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


Region = tuple[int, int, int]  # freeplay (GAP, POSITIVE, NEGATIVE), EMA speed and current held (-1, 0, 1)


@dataclass(frozen=True)
class Surface:
    """A switching surface of a region: the region lies where side (f . z - edge) > 0; the motion
    that crosses to the other side enters ``entered``."""

    f: np.ndarray
    edge: float
    side: int
    entered: Region


def _moved(region: Region, place: int, to: int) -> Region:
    """``region`` with its entry ``place`` set to ``to``."""
    r = list(region)
    r[place] = to
    return tuple(r)


@functools.lru_cache(maxsize=256)
def region_model(design: Design, kind: str, gains, contact: float, saturation: tuple[int, int] | None) -> AirspeedModel:
    """One region's model, polynomial in airspeed, so the same at every speed (memoised: a study of
    many speeds builds each once)."""
    return ase_airspeed_model(design, kind, gains=gains, contact=contact, offset_input=True, saturation=saturation)


@functools.lru_cache(maxsize=64)
def drive_far_side(design: Design, kind: str, gains) -> np.ndarray:
    """The far side of the gap in the drive's states (memoised like the region models)."""
    return actuator_drive(design, kind, gains=gains).far_side


class Pieces:
    """The linear pieces of the model with freeplay and, for the EMA, its two saturations.

    Each region (freeplay region, speed held, current held) is the linear model of
    :func:`aselin.models.ase.ase_airspeed_model` with the drive seeing the surface shifted by
    the gap edge, or its own far side in the gap, and the held commands as constant inputs.
    Its switching surfaces are linear functions of the augmented state: Delta = +-delta, and
    the raw speed and current commands crossing their limits.
    """

    def __init__(self, design: Design, kind: str, speed: float, *, saturate: bool) -> None:
        require_gap(design, "the piecewise-linear model of the freeplay")
        self.design, self.kind, self.speed = design, kind, speed
        self.delta = design.freeplay.half_gap
        self.saturate = saturate and kind == "ema"
        self._models: dict[tuple[float, tuple[int, int] | None], AirspeedModel] = {}
        self.gains = assemble(design, kind).gains
        open_gap = self.model((GAP, 0, 0))
        far_side = drive_far_side(design, kind, self.gains)
        self.n = open_gap.n_states
        nw = self.n - far_side.shape[1]
        beta_row = open_gap.c[open_gap.outputs.index("beta")]
        self.g = np.concatenate([np.zeros(nw), far_side[0]]) - beta_row  # Delta = g . x
        self.gz = np.concatenate([self.g, np.zeros(EXTRA)])
        if self.saturate:
            self.limits = {"omega_cmd_raw": design.ema.speed_limit, "i_cmd_raw": design.ema.current_limit}

    def initial_state(self, beta0: float) -> np.ndarray:
        """The augmented state at rest with the surface turned by ``beta0`` [rad]: the gust's and the
        command's generators at cos(0) = 1, the constant 1."""
        n = self.n
        z = np.zeros(n + EXTRA)
        first = self.model((GAP, 0, 0))
        z[int(np.argmax(first.c[first.outputs.index("beta")]))] = beta0
        z[n], z[n + 2], z[n + 3] = 1.0, 1.0, 1.0
        return z

    def model(self, region: Region) -> AirspeedModel:
        fp, sp, cur = region
        # The EMA's models always carry the raw commands, so that their use of the limits is
        # measured even when they are not applied.
        saturation = (sp, cur) if self.saturate else (0, 0) if self.kind == "ema" else None
        key = (0.0 if fp == GAP else 1.0, saturation)
        if key not in self._models:
            self._models[key] = region_model(self.design, self.kind, self.gains, *key)
        return self._models[key]

    def constant_input(self, region: Region) -> np.ndarray:
        """The model's inputs (beta_cmd, w_gust, beta_offset, limit_bias) without command and gust."""
        m = self.model(region)
        u = np.zeros(len(m.inputs))
        u[2] = region[0] * self.delta
        if "limit_bias" in m.inputs:
            u[m.inputs.index("limit_bias")] = 1.0
        return u

    def output(self, region: Region, name: str, command_amplitude: float) -> np.ndarray:
        """Output ``name`` of ``region`` as a linear function of the augmented state."""
        m = self.model(region)
        row = m.outputs.index(name)
        if m.d[row, 1]:
            raise AssertionError(f"{name} must not feed through the gust")
        f = np.zeros(self.n + EXTRA)
        f[: self.n] = m.c[row]
        f[self.n + 2] = m.d[row] @ self.constant_input(region)
        f[self.n + 4] = m.d[row, 0] * command_amplitude
        return f

    def surfaces(self, region: Region, command_amplitude: float) -> list[Surface]:
        fp, sp, cur = region
        delta = self.delta
        if fp == GAP:
            out = [Surface(self.gz, delta, -1, (POSITIVE, sp, cur)), Surface(self.gz, -delta, 1, (NEGATIVE, sp, cur))]
        else:
            out = [Surface(self.gz, fp * delta, fp, (GAP, sp, cur))]
        if not self.saturate:
            return out
        for name, held, place in (("omega_cmd_raw", sp, 1), ("i_cmd_raw", cur, 2)):
            f = self.output(region, name, command_amplitude)
            limit = self.limits[name]

            if held == 0:
                out += [
                    Surface(f, limit, -1, _moved(region, place, 1)),
                    Surface(f, -limit, 1, _moved(region, place, -1)),
                ]
            else:
                out.append(Surface(f, held * limit, held, _moved(region, place, 0)))
        return out

    def initial_region(self, z: np.ndarray, command_amplitude: float) -> Region:
        value = float(self.gz @ z)
        delta = self.delta
        fp = POSITIVE if value > delta else NEGATIVE if value < -delta else GAP
        if not self.saturate:
            return (fp, 0, 0)

        def held_state(region: Region, name: str) -> int:
            raw, limit = float(self.output(region, name, command_amplitude) @ z), self.limits[name]
            return 1 if raw > limit else -1 if raw < -limit else 0

        sp = held_state((fp, 0, 0), "omega_cmd_raw")
        return (fp, sp, held_state((fp, sp, 0), "i_cmd_raw"))


class Propagator:
    """The exact propagation of each linear piece, cached per (region, gust phase): the augmented
    state matrix, its stacked sub-step exponentials over a sample step, and the region's watched
    switching surfaces."""

    def __init__(
        self, pieces: Pieces, speed: float, dt: float, gust: tuple[float, float], command: tuple[float, float]
    ):
        self.pieces, self.speed, self.dt = pieces, speed, dt
        (self.gust_amplitude, self.omega), (self.command_amplitude, self.omega_c) = gust, command
        self._systems: dict[tuple[Region, bool], np.ndarray] = {}
        self._steps: dict[tuple[Region, bool], np.ndarray] = {}
        self._blocks: dict[Region, np.ndarray] = {}
        self._surfaces: dict[Region, tuple[list[Surface], np.ndarray, np.ndarray, np.ndarray]] = {}
        self._modes: dict[tuple[Region, bool], tuple[np.ndarray, np.ndarray, np.ndarray] | None] = {}
        self.tables = _Tables(self)

    def system(self, key: tuple[Region, bool]) -> np.ndarray:
        if key not in self._systems:
            region, phase = key
            m = self.pieces.model(region)
            b = m.input_matrix(self.speed)
            self._systems[key] = _augmented(
                m.state_matrix(self.speed),
                offset=b @ self.pieces.constant_input(region),
                gust=0.5 * self.gust_amplitude * b[:, 1] if phase else None,
                omega=self.omega,
                command=self.command_amplitude * b[:, 0],
                omega_c=self.omega_c,
            )
        return self._systems[key]

    def modes(self, key: tuple[Region, bool]) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(Lambda, V, V^-1) of the system, computed once, where V exp(Lambda s) V^-1 agrees with
        scipy's expm to EIGEN_AGREEMENT at both ends of a step: at s = dt, and at s = 0, where it
        is V V^-1 (its error grows from the inverse's at 0 with s); None for a defective or
        ill-conditioned M (V's condition number, in the 1-norm, above MODES_CONDITION)."""
        if key not in self._modes:
            m = self.system(key)
            lam, v = np.linalg.eig(m)
            modes = None
            try:
                inverse = np.linalg.inv(v)
            except np.linalg.LinAlgError:  # defective to working precision
                inverse = None
            if inverse is not None and np.linalg.norm(v, 1) * np.linalg.norm(inverse, 1) < MODES_CONDITION:
                exact = scipy.linalg.expm(m * self.dt)
                step = np.max(np.abs((v * np.exp(lam * self.dt)) @ inverse - exact))
                start = np.max(np.abs(v @ inverse - np.eye(m.shape[0])))
                if step <= EIGEN_AGREEMENT * np.max(np.abs(exact)) and start <= EIGEN_AGREEMENT:
                    modes = (lam, v, inverse)
            self._modes[key] = modes
        return self._modes[key]

    def exponential(self, key: tuple[Region, bool], s: float) -> np.ndarray:
        """exp(M s) for the part of a step at a switching, 0 <= s <= dt: from the system's modes
        (:meth:`modes`) where they hold, scipy's expm otherwise.
        The whole steps between switchings always take scipy's expm (``step``)."""
        modes = self.modes(key)
        if modes is None:
            return scipy.linalg.expm(self.system(key) * s)
        lam, v, inverse = modes
        return ((v * np.exp(lam * s)) @ inverse).real

    def advance(self, key: tuple[Region, bool], times: np.ndarray, z: np.ndarray) -> np.ndarray:
        """exp(M t) z at each of ``times`` (0 <= t <= dt), stacked (len(times), N): two products
        from the modes, V (exp(Lambda t) V^-1 z), where they hold (not the matrices exp(M t))."""
        modes = self.modes(key)
        if modes is None:
            return np.stack([self.exponential(key, t) @ z for t in times])
        lam, v, inverse = modes
        return ((np.exp(np.outer(times, lam)) * (inverse @ z)) @ v.T).real

    def step(self, key: tuple[Region, bool]) -> np.ndarray:
        """exp(M k dt / SUBSTEPS) for k = 1..SUBSTEPS, stacked: a sample step is watched at SUBSTEPS
        points for surfaces crossed and crossed back within it."""
        if key not in self._steps:
            sub = scipy.linalg.expm(self.system(key) * self.dt / SUBSTEPS)
            powers = [sub]
            for _ in range(SUBSTEPS - 1):
                powers.append(sub @ powers[-1])
            self._steps[key] = np.vstack(powers)
        return self._steps[key]

    def path(self, key: tuple[Region, bool], tau: float, z: np.ndarray) -> np.ndarray:
        """The states (SUBSTEPS, N) at the SUBSTEPS points of a step of ``tau`` [s] from ``z``: a
        whole sample step (to round-off of the grid's times) by the cached :meth:`step`, a part of
        one (after a switching, or up to the gust's end) by :meth:`advance`."""
        if abs(tau - self.dt) <= 1e-9 * self.dt:
            return (self.step(key) @ z).reshape(SUBSTEPS, -1)
        if self.modes(key) is not None:
            return self.advance(key, tau * np.arange(1, SUBSTEPS + 1) / SUBSTEPS, z)
        sub = scipy.linalg.expm(self.system(key) * tau / SUBSTEPS)
        points = [sub @ z]
        for _ in range(SUBSTEPS - 1):
            points.append(sub @ points[-1])
        return np.stack(points)

    def block(self, region: Region, steps: int) -> np.ndarray:
        """exp(M k dt / SUBSTEPS) for k = 1..``steps`` SUBSTEPS (``steps`` <= BLOCK), stacked, after the gust."""
        if region not in self._blocks:
            key = (region, False)
            sub = self.step(key)
            whole = sub[-sub.shape[1] :]  # exp(M dt)
            powers = [sub]
            for _ in range(BLOCK - 1):
                powers.append(powers[-1] @ whole)
            self._blocks[region] = np.vstack(powers)
        return self._blocks[region][: steps * SUBSTEPS * self.step((region, False)).shape[1]]

    def watched(self, region: Region) -> tuple[list[Surface], np.ndarray, np.ndarray, np.ndarray]:
        """The region's surfaces and, stacked, their f, edges and sides."""
        if region not in self._surfaces:
            found = self.pieces.surfaces(region, self.command_amplitude)
            self._surfaces[region] = (
                found,
                np.array([x.f for x in found]),
                np.array([x.edge for x in found]),
                np.array([x.side for x in found], dtype=float),
            )
        return self._surfaces[region]

    def surface_rows(self, key: tuple[Region, bool]) -> tuple[np.ndarray, ...]:
        """The region's switching surfaces as the compiled loops read them: f, f M (M the system of
        ``key``, the region before or after the gust), the edges, the sides and the regions entered
        (by number), each padded to kernel.MAX_SURFACES rows, and their count."""
        found, f_all, edges, sides = self.watched(key[0])
        m, count, size = self.system(key), len(found), kernel.MAX_SURFACES
        surfaces, fm = np.zeros((size, m.shape[0])), np.zeros((size, m.shape[0]))
        pad_edges, pad_sides, entered = np.zeros(size), np.zeros(size), np.zeros(size, dtype=np.int64)
        surfaces[:count], fm[:count] = f_all, f_all @ m
        pad_edges[:count], pad_sides[:count] = edges, sides
        entered[:count] = [kernel.region_id(x.entered) for x in found]
        return surfaces, fm, pad_edges, pad_sides, entered, count

    def first_crossing(
        self, key: tuple[Region, bool], z: np.ndarray, path: np.ndarray, tau: float
    ) -> tuple[float, Surface] | None:
        """The earliest switching surface of the region crossed within the step from ``z`` along
        ``path`` (its SUBSTEPS points): (time into the step [s], the surface), or None."""
        found, f_all, edges, sides = self.watched(key[0])
        h = sides * (path @ f_all.T - edges)  # (SUBSTEPS, surfaces): < 0 past a surface
        crossing = None
        eps = np.finfo(float).eps
        for i in np.flatnonzero((h < 0).any(axis=0)):
            surface = found[i]
            j = int(np.argmax(h[:, i] < 0))  # the sub-interval (j, j + 1) in which it is crossed
            # Round-off of f . z is bounded by a few eps |f| |z|. Starting on the surface
            # (just entered through it) and leaving at once is a crossing at s = 0.
            h0 = surface.side * (float(surface.f @ z) - surface.edge)
            tol = max(1e-9 * abs(surface.edge), 64 * eps * float(np.abs(surface.f) @ np.abs(z)))
            if j == 0 and h0 <= tol:
                s = 0.0
            else:
                left, right = j * tau / SUBSTEPS, (j + 1) * tau / SUBSTEPS
                start = z if j == 0 else path[j - 1]
                within = crossing_in(
                    self.system(key), start, path[j], surface, right - left,
                    exponential=lambda s: self.exponential(key, s), modes=self.modes(key),
                )[0]  # fmt: skip
                s = left + within
            if crossing is None or s < crossing[0]:
                crossing = (s, surface)
        return crossing


def event_loop(
    prop: Propagator, z: np.ndarray, region: Region, t_grid: np.ndarray, t_gust: float
) -> tuple[np.ndarray, np.ndarray, list[float]]:
    """Propagate ``z`` over ``t_grid`` piece by piece, switching region at every surface crossed;
    returns the samples, each sample's region (by number, :func:`aselin.sim.kernel.region_id`) and
    the times the gap opened or closed."""
    loop = Loop(
        prop, t_gust, np.empty((t_grid.size, z.size)), np.empty(t_grid.size, dtype=np.int64), [],
        Resume(1, z, region, 0.0, 0, 0),
    )  # fmt: skip
    loop.samples[0], loop.regions[0] = z, kernel.region_id(region)
    propagate(loop, t_grid)
    return loop.samples, loop.regions, loop.switches


@dataclass(frozen=True)
class Resume:
    """Where the event loop takes up again: sample ``k`` next, from the state ``z`` in ``region``
    at time ``t``, after ``immediate`` switchings in a row at s = 0 and ``switches`` gap switchings."""

    k: int
    z: np.ndarray
    region: Region
    t: float
    immediate: int
    switches: int


@dataclass(frozen=True)
class Loop:
    """An event loop's record (its samples filled up to ``resume.k``) and where it takes up again."""

    prop: Propagator
    t_gust: float  # [s]
    samples: np.ndarray
    regions: np.ndarray  # each sample's region by number (kernel.region_id), allocated with the samples
    switches: list[float]
    resume: Resume


def propagate(loop: Loop, t_grid: np.ndarray) -> Resume:
    """The event loop of :func:`event_loop` from ``loop.resume`` to the end of ``t_grid``, filling
    ``loop.samples`` and ``loop.regions`` (allocated for the grid) and appending to its switches. Returns
    where a longer grid (the same times, more of them) takes up again to give, to the bit, the run
    over it from the beginning: the first pass whose block of steps the grid's end may have cut
    short (every pass before it is the same on both grids).

    The loop is compiled (:func:`aselin.sim.kernel.run`); this function gives it each piece's
    matrices as it reaches them, and takes the step to a sample itself where a piece's
    exponential is not its modes' (scipy's expm)."""
    prop, start = loop.prop, loop.resume
    tables = prop.tables
    state = start.z.copy()
    ints = np.zeros(len(kernel.INTS), dtype=np.int64)
    ints[kernel.K], ints[kernel.REGION], ints[kernel.IMMEDIATE] = (
        start.k,
        kernel.region_id(start.region),
        start.immediate,
    )
    floats = np.array([start.t, 0.0])
    resume_z = np.empty_like(state)
    regions = loop.regions
    switches = np.empty(64)
    n, t_gust = prop.pieces.n, loop.t_gust
    grid = (t_grid, float(t_gust), float(prop.dt), n, SUBSTEPS, BLOCK)
    while True:
        code = kernel.run((state, ints, floats, resume_z), grid, (loop.samples, regions, switches), tables.arrays())
        if code == kernel.DONE:
            break
        if code == kernel.NEED:
            tables.prepare(int(ints[kernel.ASKED]))
        elif code == kernel.FULL:
            switches = np.concatenate([switches, np.empty(switches.size)])
        elif code == kernel.SLIDING:
            region, entered = kernel.region_of(int(ints[kernel.REGION])), kernel.region_of(int(ints[kernel.ASKED]))
            raise _sliding(float(floats[kernel.T]), region, entered)
        else:  # FALLBACK: the rest of the step to sample k here
            switches = _interpreted_sample(loop, t_grid, (state, ints, floats), regions, switches)
    k = int(ints[kernel.K])
    before = len(loop.switches)
    loop.switches.extend(float(x) for x in switches[: ints[kernel.COUNT]])
    if ints[kernel.RESUME_SET]:
        return Resume(
            int(ints[kernel.RESUME_K]), resume_z, kernel.region_of(int(ints[kernel.RESUME_REGION])),
            float(floats[kernel.RESUME_T]), int(ints[kernel.RESUME_IMMEDIATE]), before + int(ints[kernel.RESUME_COUNT]),
        )  # fmt: skip
    region = kernel.region_of(int(ints[kernel.REGION]))
    return Resume(k, state.copy(), region, float(floats[kernel.T]), int(ints[kernel.IMMEDIATE]), len(loop.switches))


def _sliding(t: float, region: Region, entered: Region) -> InputError:
    """The refusal of a motion that switches at once, again and again, at ``t`` [s]."""
    return InputError(
        "simulation",
        f"the motion slides on a switching surface at t = {t:.6g} s ({region} -> {entered}), "
        "which the piecewise-linear simulation does not model",
    )


def _interpreted_sample(
    loop: Loop,
    t_grid: np.ndarray,
    carried: tuple[np.ndarray, np.ndarray, np.ndarray],
    regions: np.ndarray,
    switches: np.ndarray,
) -> np.ndarray:
    """The step to the compiled loop's next sample from its carried state (z, its integers and
    floats), interpreted (scipy's expm where a piece has no modes); the carried state moved past
    it. Returns the switches' array (grown if full)."""
    state, ints, floats = carried
    prop, t_gust = loop.prop, loop.t_gust
    n, k = prop.pieces.n, int(ints[kernel.K])
    z, t = state.copy(), float(floats[kernel.T])
    region, immediate, count = (
        kernel.region_of(int(ints[kernel.REGION])),
        int(ints[kernel.IMMEDIATE]),
        int(ints[kernel.COUNT]),
    )
    target = t_grid[k]
    while t < target - 1e-15:
        phase = t < t_gust
        end = min(target, t_gust) if phase else target
        tau = end - t
        key = (region, phase)
        path = prop.path(key, tau, z)
        crossing = prop.first_crossing(key, z, path, tau)
        if crossing is None:
            z, t = path[-1], end
            immediate = 0
            continue
        s, entered = crossing[0], crossing[1].entered
        immediate = immediate + 1 if s == 0.0 else 0
        if immediate > 8:
            raise _sliding(t, region, entered)
        z = prop.advance(key, np.array([s]), z)[0]  # (at s = 0 too, as the compiled loop)
        t += s
        if entered[0] != region[0]:
            if count >= switches.size:
                switches = np.concatenate([switches, np.empty(switches.size)])
            switches[count] = t
            count += 1
        region = entered
    if t_gust and t >= t_gust:
        z[n], z[n + 1] = 1.0, 0.0  # the gust has passed: its generator no longer matters
    loop.samples[k] = z
    regions[k] = kernel.region_id(region)
    state[:] = z
    ints[kernel.K], ints[kernel.REGION], ints[kernel.IMMEDIATE] = k + 1, kernel.region_id(region), immediate
    ints[kernel.COUNT], ints[kernel.WITHIN] = count, 0
    floats[kernel.T] = t
    return switches


class _Tables:
    """A propagator's pieces as the compiled loop reads them: per slot (a region before or after
    the gust, :mod:`aselin.sim.kernel`) its step and block exponentials, its modes and its
    switching surfaces, stacked; prepared as the loop reaches each."""

    def __init__(self, prop: Propagator) -> None:
        self.prop = prop
        self.slots = np.full(2 * kernel.REGIONS, -1, dtype=np.int64)
        self._rows: list[tuple] = []
        self._arrays: tuple | None = None

    def prepare(self, slot: int) -> None:
        prop = self.prop
        region, phase = kernel.region_of(slot // 2), bool(slot % 2)
        key = (region, phase)
        m = prop.system(key)
        nz = m.shape[0]
        step = prop.step(key)
        block = prop.block(region, BLOCK) if not phase else np.zeros((BLOCK * SUBSTEPS * nz, nz))
        modes = prop.modes(key)
        if modes is None:
            lam, v, inverse = np.zeros(nz, complex), np.zeros((nz, nz), complex), np.zeros((nz, nz), complex)
        else:
            lam, v, inverse = (np.asarray(x, dtype=complex) for x in modes)
        surfaces, fm, edges, sides, entered, count = prop.surface_rows(key)
        self._rows.append((step, block, lam, v, inverse, modes is not None, surfaces, fm, edges, sides, entered, count))
        self.slots[slot] = len(self._rows) - 1
        self._arrays = None

    def arrays(self) -> tuple:
        """(slots, step, blocks, lam, v, inverse, has_modes, surfaces, fm, edges, sides, entered, counts)."""
        if self._arrays is None:
            if not self._rows:
                nz = self.prop.pieces.n + EXTRA
                empty = (
                    np.zeros((0, SUBSTEPS * nz, nz)), np.zeros((0, BLOCK * SUBSTEPS * nz, nz)),
                    np.zeros((0, nz), complex), np.zeros((0, nz, nz), complex), np.zeros((0, nz, nz), complex),
                    np.zeros(0, dtype=np.bool_), np.zeros((0, kernel.MAX_SURFACES, nz)),
                    np.zeros((0, kernel.MAX_SURFACES, nz)), np.zeros((0, kernel.MAX_SURFACES)),
                    np.zeros((0, kernel.MAX_SURFACES)), np.zeros((0, kernel.MAX_SURFACES), dtype=np.int64),
                    np.zeros(0, dtype=np.int64),
                )  # fmt: skip
                self._arrays = (self.slots, *empty)
            else:
                columns = list(zip(*self._rows, strict=True))
                stacked = [np.ascontiguousarray(np.stack(c)) for c in columns[:5]]
                has_modes = np.array(columns[5], dtype=np.bool_)
                rest = [np.ascontiguousarray(np.stack(c)) for c in columns[6:11]]
                counts = np.array(columns[11], dtype=np.int64)
                self._arrays = (self.slots, *stacked, has_modes, *rest, counts)
        return self._arrays
