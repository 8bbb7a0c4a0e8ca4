"""The event loop of :func:`aselin.sim.flow.propagate`, compiled (numba): the same steps as the
interpreted loop, on the same matrices, without the interpreter's cost per step.

Between two switchings a simulation of the freeplay is a product of a cached matrix with the
state; at a switching it is a root-finding on the exact solution. Each costs the interpreter
tens of microseconds, the arithmetic a few: a survey of the exact cycles simulates millions of
steps. This kernel runs the loop until it meets what it has not been given, and hands back:

- a region (its linear piece, before or after the gust) it has no matrices for: the caller
  prepares them (:class:`aselin.sim.flow.Propagator`) and calls again;
- a piece whose exponential is not given by its modes (a defective or ill-conditioned matrix):
  the caller takes that sample step with scipy's expm and calls again;
- a motion that slides on a switching surface, which the model does not describe;
- a full record of switchings: the caller makes room and calls again.

The exact limit cycles' trips (:meth:`aselin.analysis.orbits._Flow.trip`: from the Poincaré
section back to it, with the sensitivity of the state to its start through every piece and
switching) are compiled too (:func:`trip`), on each piece's modes; they hand back the same way.

The state the event loop carries between calls is in two small arrays (:data:`INTS`, :data:`FLOATS`).
Regions are numbered ``region_id``; a region's and phase's matrices are in slot
``slots[2 * region_id + phase]`` (-1: not prepared).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = [
    "DONE",
    "FALLBACK",
    "FLOATS",
    "FULL",
    "HORIZON",
    "INTS",
    "MAX_SURFACES",
    "NEED",
    "OVERFLOW",
    "REGIONS",
    "SLIDING",
    "TRIP_ASKED",
    "TRIP_FOUND",
    "TRIP_POINTS",
    "cubic_root",
    "region_id",
    "region_of",
    "run",
    "trip",
]

DONE, NEED, FALLBACK, SLIDING, FULL = 0, 1, 2, 3, 4  # what a call of :func:`run` ends on
REGIONS = 27  # (freeplay, speed limit, current limit), each -1, 0 or 1
MAX_SURFACES = 6  # a region's switching surfaces: the gap's two edges, each limit's two sides
# The carried state, by index: INTS k (the next sample), region, immediate (switchings in a row
# at s = 0), switches (recorded in this call's array), resume_set, the resume's k, region,
# immediate and switches, the slot asked for (NEED; the region entered, SLIDING), and within (the
# loop stopped within the step to sample k); FLOATS t and the resume's t.
INTS = ("k", "region", "immediate", "switches", "resume_set", "resume_k", "resume_region", "resume_immediate",
        "resume_switches", "need", "within")  # fmt: skip
FLOATS = ("t", "resume_t")
_EPS = float(np.finfo(float).eps)


def region_id(region: tuple[int, int, int]) -> int:
    """The number of a region (freeplay, speed limit, current limit), each -1, 0 or 1: 0 to 26."""
    fp, sp, cur = region
    return (fp + 1) * 9 + (sp + 1) * 3 + (cur + 1)


def region_of(number: int) -> tuple[int, int, int]:
    """The region numbered ``number`` (:func:`region_id`)."""
    return (number // 9 - 1, (number // 3) % 3 - 1, number % 3 - 1)


@njit(cache=True)
def cubic_root(h0: float, d0: float, h1: float, d1: float) -> float:
    """The root in [0, 1] of the cubic Hermite interpolant of (0, h0, d0) and (1, h1, d1), h0 h1 <= 0,
    by a few safeguarded Newton steps from the secant's root (both loops' crossings start there)."""
    lo, hi = 0.0, 1.0
    x = h0 / (h0 - h1) if h0 != h1 else 0.5
    for _ in range(6):
        t2 = x * x
        t3 = x * x * x
        p = (2 * t3 - 3 * t2 + 1) * h0 + (t3 - 2 * t2 + x) * d0 + (-2 * t3 + 3 * t2) * h1 + (t3 - t2) * d1
        dp = (6 * t2 - 6 * x) * h0 + (3 * t2 - 4 * x + 1) * d0 + (-6 * t2 + 6 * x) * h1 + (3 * t2 - 2 * x) * d1
        if p * h0 > 0:
            lo = x
        else:
            hi = x
        step = x - p / dp if dp != 0 else 0.5 * (lo + hi)
        x = step if lo < step < hi else 0.5 * (lo + hi)
    return x


@njit(cache=True)
def _crossing(modes, surface, z0, z1, width):
    # aselin.sim.flow.crossing_in with the modes (Lambda, V, V^-1): the time into [0, width] at
    # which f . z = edge, surface = (f, f M, edge)
    lam, v, inverse = modes
    f, fm, edge = surface
    weights = (f.astype(np.complex128) @ v) * (inverse @ z0.astype(np.complex128))
    rates = weights * lam
    lo, hi = 0.0, width
    h_lo = f @ z0 - edge
    h_hi = f @ z1 - edge
    if h_lo * h_hi > 0:
        return 0.0
    s = cubic_root(h_lo, (fm @ z0) * width, h_hi, (fm @ z1) * width) * width
    floor = 64 * _EPS * (np.abs(f) @ np.abs(z0))
    for _ in range(40):
        e = np.exp(lam * s)
        h = (weights @ e).real - edge
        slope = (rates @ e).real
        if h * h_lo > 0:
            lo, h_lo = s, h
        else:
            hi = s
        if abs(h) <= floor or hi - lo <= 1e-14 * max(width, 1e-300):
            return s
        step = s - h / slope if slope != 0 else 0.5 * (lo + hi)
        s = step if lo < step < hi else 0.5 * (lo + hi)
    return s


@njit(cache=True)
def _advance(modes, times, z):
    # V (exp(Lambda t) V^-1 z) at each of times, stacked
    lam, v, inverse = modes
    w = inverse @ z.astype(np.complex128)
    out = np.empty((times.size, z.size))
    for i in range(times.size):
        out[i] = (v @ (np.exp(lam * times[i]) * w)).real
    return out


# The carried integers and floats, by index (INTS, FLOATS)
K, REGION, IMMEDIATE, COUNT, RESUME_SET, RESUME_K, RESUME_REGION, RESUME_IMMEDIATE, RESUME_COUNT, ASKED, WITHIN = range(
    11
)
T, RESUME_T = 0, 1
_MOVED = -1  # a block moved the loop on


@njit(cache=True)
def run(carried, grid, output, tables):
    """The event loop from the carried state to the end of the grid or to what the caller must
    give (the module docstring); returns DONE, NEED, FALLBACK, SLIDING or FULL, the carried state
    updated in place.

    carried = (z, INTS, FLOATS, the resume's z); grid = (t_grid, t_gust, dt, n, substeps,
    block); output = (samples, regions (numbers), switches (the times the gap opened or
    closed, appended)); tables = (slots, step, blocks, lam, v, inverse, has_modes, surfaces,
    f M, edges, sides, entered, counts), per slot."""
    state, ints, floats, resume_z = carried
    size, block = grid[0].size, grid[5]
    code = DONE
    while ints[K] < size and code == DONE:
        if ints[RESUME_SET] == 0 and ints[K] + block > size:
            ints[RESUME_SET], ints[RESUME_K], ints[RESUME_REGION] = 1, ints[K], ints[REGION]
            ints[RESUME_IMMEDIATE], ints[RESUME_COUNT], floats[RESUME_T] = ints[IMMEDIATE], ints[COUNT], floats[T]
            resume_z[:] = state
        if floats[T] >= grid[1] and ints[WITHIN] == 0:
            code = _block(carried, grid, output, tables)
            if code == _MOVED:
                code = DONE
                continue
            if code != DONE:
                break
        code = _to_sample(carried, grid, output, tables)
    return code


@njit(cache=True)
def _block(carried, grid, output, tables):
    # Whole steps after the gust in one piece, from a sample: a block at once, up to the first
    # that crosses a surface at any of its SUBSTEPS points.
    state, ints, floats, _ = carried
    t_grid, t_gust, _, n, substeps, block = grid
    samples, regions, _ = output
    slots, blocks, surfaces, edges, sides, counts = tables[0], tables[2], tables[7], tables[9], tables[10], tables[12]
    k, region, nz = ints[K], ints[REGION], state.size
    c = slots[2 * region]
    if c < 0:
        ints[ASKED] = 2 * region
        return NEED
    steps = min(block, t_grid.size - k)
    flat = blocks[c, : steps * substeps * nz] @ state
    path = flat.reshape(steps, substeps, nz)
    m = counts[c]
    h = (flat.reshape(steps * substeps, nz) @ np.ascontiguousarray(surfaces[c, :m].T) - edges[c, :m]) * sides[c, :m]
    quiet = steps
    for q in range(steps):
        if (h[q * substeps : (q + 1) * substeps] < 0).any():
            quiet = q
            break
    if quiet == 0:
        return DONE
    for q in range(quiet):
        samples[k + q] = path[q, substeps - 1]
        if t_gust:
            samples[k + q, n] = 1.0
            samples[k + q, n + 1] = 0.0
        regions[k + q] = region
    state[:] = samples[k + quiet - 1]
    floats[T] = t_grid[k + quiet - 1]
    ints[IMMEDIATE], ints[K] = 0, k + quiet
    return _MOVED


@njit(cache=True)
def _to_sample(carried, grid, output, tables):
    # The steps to sample k, switching region at every surface crossed (the interpreted loop's
    # inner one); on anything but DONE the state is within the step (WITHIN).
    state, ints, floats, _ = carried
    t_grid, t_gust, dt, n, substeps, _ = grid
    samples, regions, switches = output
    slots, step, has_modes, entered = tables[0], tables[1], tables[6], tables[11]
    k = ints[K]
    target = t_grid[k]
    while floats[T] < target - 1e-15:
        t, region = floats[T], ints[REGION]
        phase = 1 if t < t_gust else 0
        end = min(target, t_gust) if phase else target
        tau = end - t
        c = slots[2 * region + phase]
        if c < 0:
            ints[ASKED], ints[WITHIN] = 2 * region + phase, 1
            return NEED
        modes = (tables[3][c], tables[4][c], tables[5][c])
        if abs(tau - dt) <= 1e-9 * dt:
            path = (step[c] @ state).reshape(substeps, state.size)
        elif has_modes[c]:
            path = _advance(modes, tau * np.arange(1, substeps + 1) / substeps, state)
        else:
            ints[WITHIN] = 1
            return FALLBACK
        best, chosen = _first_crossing(c, (state, path), tau, substeps, tables)
        if chosen == -2:  # a crossing to find without modes
            ints[WITHIN] = 1
            return FALLBACK
        if chosen < 0:
            state[:] = path[substeps - 1]
            floats[T], ints[IMMEDIATE] = end, 0
            continue
        code = _switch(carried, (c, best, entered[c, chosen]), modes, has_modes[c], switches)
        if code != DONE:
            ints[WITHIN] = 1
            return code
    if t_gust and floats[T] >= t_gust:
        state[n] = 1.0
        state[n + 1] = 0.0
    samples[k] = state
    regions[k] = ints[REGION]
    ints[K], ints[WITHIN] = k + 1, 0
    return DONE


@njit(cache=True)
def _first_crossing(c, points, tau, substeps, tables):
    # The earliest surface crossed within the step (aselin.sim.flow.Propagator.first_crossing):
    # (time into it, the surface's index), the index -1 for none, -2 for one whose time needs
    # the exponential the modes do not give.
    z, path = points
    surfaces, fm, edges, sides, counts, has_modes = tables[7], tables[8], tables[9], tables[10], tables[12], tables[6]
    best, chosen = np.inf, -1
    for i in range(counts[c]):
        f = surfaces[c, i]
        below = sides[c, i] * (path @ f - edges[c, i]) < 0
        if not below.any():
            continue
        j = int(np.argmax(below))  # the sub-interval (j, j + 1) in which it is crossed
        h0 = sides[c, i] * (f @ z - edges[c, i])
        tol = max(1e-9 * abs(edges[c, i]), 64 * _EPS * (np.abs(f) @ np.abs(z)))
        if j == 0 and h0 <= tol:
            s = 0.0
        elif not has_modes[c]:
            return 0.0, -2
        else:
            left, right = j * tau / substeps, (j + 1) * tau / substeps
            start = z if j == 0 else path[j - 1]
            modes = (tables[3][c], tables[4][c], tables[5][c])
            s = left + _crossing(modes, (f, fm[c, i], edges[c, i]), start, path[j], right - left)
        if s < best:
            best, chosen = s, i
    return best, chosen


@njit(cache=True)
def _switch(carried, crossing, modes, has_modes, switches):
    # Across the surface crossed at s into the step: the state there, the region entered, the
    # switching recorded if the gap opened or closed.
    state, ints, floats, _ = carried
    _, s, into = crossing
    region = ints[REGION]
    opens = into // 9 != region // 9
    if opens and ints[COUNT] >= switches.size:
        return FULL
    if s > 0 and not has_modes:
        return FALLBACK
    ints[IMMEDIATE] = ints[IMMEDIATE] + 1 if s == 0.0 else 0
    if ints[IMMEDIATE] > 8:
        ints[ASKED] = into
        return SLIDING
    # through the modes' exp(M s) even at s = 0 (V V^-1, the identity to round-off), as the
    # interpreted loop: a motion that grazes the surface leaves it on that round-off
    if has_modes:
        state[:] = _advance(modes, np.array([s]), state)[0]
    floats[T] += s
    if opens:
        switches[ints[COUNT]] = floats[T]
        ints[COUNT] += 1
    ints[REGION] = into
    return DONE


# What a call of :func:`trip` ends on, besides DONE (the returns asked for), NEED, FALLBACK, SLIDING and
# FULL (the points' record or the passes' arrays): the horizon reached, or a motion that overflows
HORIZON, OVERFLOW = 5, 6
# trip's integers, by index: the region asked for (NEED) or entered (SLIDING), the passes found, the
# points recorded; and, carried between its pieces, the region, the switchings and those in a row at s = 0
TRIP_ASKED, TRIP_FOUND, TRIP_POINTS, _TRIP_REGION, _TRIP_SWITCHINGS, _TRIP_IMMEDIATE = range(6)


@njit(cache=True)
def trip(start, grid, tables, out):
    """The exact flow's trip of :meth:`aselin.analysis.orbits._Flow.trip` from ``start`` = (the
    augmented state on the section, its region's number) to its ``returns``-th return to the
    section (0: every return up to the horizon), with the sensitivity Phi of x to x0 through each
    piece and switching (the saltation matrices). Every call runs the trip from its start: on NEED
    (a region not prepared), FULL (a record too short) or FALLBACK (a piece whose exponential is
    not its modes') the caller gives what is missing, or takes the trip itself; HORIZON: the
    returns asked for were not all found.

    grid = (h, horizon, returns, n, chunk): the watch step [s], the time [s] after which no return
    is looked for, the returns, the coordinates x of the augmented state, and the watch steps
    taken at once (then on by exp(M chunk h) if none crosses a surface); tables = (slots,
    has_modes, lam, v, inverse, m, surfaces, f M, edges, sides, entered, counts), per slot
    (``slots[region]``): M, its modes and its switching surfaces; out = (each pass's t, z, Phi,
    F_-, F_+, switchings and the points recorded up to it; the points; the ints TRIP_*)."""
    z0, region = start
    n = grid[3]
    ints, points = out[8], out[7]
    z, phi, clock = z0.copy(), np.eye(n), np.zeros(1)
    ints[:] = 0
    ints[_TRIP_REGION], ints[TRIP_POINTS] = region, 1
    points[0] = z
    while clock[0] < grid[1]:
        code = _trip_piece((z, phi, clock), grid, tables, out)
        if code != _MOVED:
            return code
    return HORIZON


@njit(cache=True)
def _trip_piece(carried, grid, tables, out):
    # One chunk of a region's piece: on to its end, or to the switching within it.
    z, phi, clock = carried
    h, _, _, n, chunk = grid
    slots, has_modes, lam, v, inverse = tables[0], tables[1], tables[2], tables[3], tables[4]
    ints = out[8]
    c = slots[ints[_TRIP_REGION]]
    if c < 0:
        ints[TRIP_ASKED] = ints[_TRIP_REGION]
        return NEED
    if not has_modes[c]:
        return FALLBACK
    j, previous, point = _watch(c, z, (h, chunk), tables, out)
    if j < 0:
        return FULL
    if j == chunk:  # none crossed: on by the chunk's exponential
        whole = np.ascontiguousarray(((v[c] * np.exp(lam[c] * (chunk * h))) @ inverse[c]).real)
        z[:] = whole @ z
        phi[:] = np.ascontiguousarray(whole[:n, :n]) @ phi
        clock[0] += j * h
        ints[_TRIP_IMMEDIATE] = 0
        if not (np.all(np.isfinite(z)) and np.all(np.isfinite(phi))):
            return OVERFLOW
        return _MOVED
    return _trip_switch(carried, (c, j, previous, point), grid, tables, out)


@njit(cache=True)
def _watch(c, z, steps, tables, out):
    # The points h apart from z, recorded, up to the first past any of slot c's surfaces: (its
    # index, chunk for none, or -1 for a full record; the point before it and it). Each point
    # is V (exp(Lambda t) V^-1 z), summed in place (no temporary arrays: most of the trip's time).
    h, chunk = steps
    lam, v, inverse = tables[2][c], tables[3][c], tables[4][c]
    surfaces, edges, sides, count = tables[6][c], tables[8][c], tables[9][c], tables[11][c]
    points, ints = out[7], out[8]
    nz = z.size
    w = inverse @ z.astype(np.complex128)
    e = np.empty(nz, dtype=np.complex128)
    previous, point = z.copy(), z.copy()
    for k in range(chunk):
        t = h * (k + 1)
        for a in range(nz):
            e[a] = np.exp(lam[a] * t) * w[a]
        point = np.empty(nz)
        for r in range(nz):
            total = 0.0
            for a in range(nz):
                total += v[r, a].real * e[a].real - v[r, a].imag * e[a].imag
            point[r] = total
        for i in range(count):
            if sides[i] * (surfaces[i] @ point - edges[i]) < 0:
                return k, previous, point
        if ints[TRIP_POINTS] >= points.shape[0]:
            return -1, previous, point
        points[ints[TRIP_POINTS]] = point
        ints[TRIP_POINTS] += 1
        previous = point
    return chunk, previous, point


@njit(cache=True)
def _trip_switch(carried, crossing, grid, tables, out):
    # Across the surface crossed first within step j of the chunk: the state, Phi and region
    # entered, the pass recorded where the gap closes on its positive edge.
    z, phi, clock = carried
    c, j, previous, point = crossing
    h, _, returns, n, _ = grid
    lam, v, inverse, m, entered, surfaces = tables[2], tables[3], tables[4], tables[5], tables[10], tables[6]
    ints = out[8]
    best, chosen, identity = _earliest(c, j, (z, previous, point), h, tables)
    ints[_TRIP_IMMEDIATE] = ints[_TRIP_IMMEDIATE] + 1 if best == 0.0 else 0
    into = entered[c, chosen]
    if ints[_TRIP_IMMEDIATE] > 8:
        ints[TRIP_ASKED] = into
        return SLIDING
    if tables[0][into] < 0 or ints[TRIP_POINTS] >= out[7].shape[0] or ints[TRIP_FOUND] >= out[0].size:
        ints[TRIP_ASKED] = into
        return NEED if tables[0][into] < 0 else FULL
    if not identity:  # exp(M s) from the modes (just left through the surface entered: the identity itself)
        step = np.ascontiguousarray(((v[c] * np.exp(lam[c] * best)) @ inverse[c]).real)
        z[:] = step @ z
        phi[:] = np.ascontiguousarray(step[:n, :n]) @ phi
    clock[0] += best
    f_minus = np.ascontiguousarray((m[c] @ z)[:n])
    f_plus = np.ascontiguousarray((m[tables[0][into]] @ z)[:n])
    ints[_TRIP_SWITCHINGS] += 1
    out[7][ints[TRIP_POINTS]] = z
    ints[TRIP_POINTS] += 1
    if ints[_TRIP_REGION] // 9 == 1 and into // 9 == 2:  # the gap (0) closing on its positive edge (1)
        k = ints[TRIP_FOUND]
        out[0][k], out[1][k], out[2][k], out[3][k], out[4][k] = clock[0], z, phi, f_minus, f_plus
        out[5][k], out[6][k] = ints[_TRIP_SWITCHINGS], ints[TRIP_POINTS]
        ints[TRIP_FOUND] += 1
        if ints[TRIP_FOUND] == returns:
            return DONE
    normal = np.ascontiguousarray(surfaces[c, chosen][:n])
    phi[:] = phi + np.outer(f_plus - f_minus, normal @ phi) / (normal @ f_minus)  # the saltation
    ints[_TRIP_REGION] = into
    return _MOVED


@njit(cache=True)
def _earliest(c, j, points, h, tables):
    # The surface of slot c crossed first within step j (from previous to point): its time from
    # the chunk's start, its index, and whether it was left at once (exp(M 0) then the identity).
    z, previous, point = points
    lam, v, inverse = tables[2], tables[3], tables[4]
    surfaces, fm, edges, sides, counts = tables[6], tables[7], tables[8], tables[9], tables[11]
    best, chosen, identity = np.inf, -1, False
    for i in range(counts[c]):
        f = surfaces[c, i]
        if not sides[c, i] * (f @ point - edges[c, i]) < 0:
            continue
        h0 = sides[c, i] * (f @ z - edges[c, i])
        tol = max(1e-9 * abs(edges[c, i]), 64 * _EPS * (np.abs(f) @ np.abs(z)))
        if j == 0 and h0 <= tol:  # just entered through it, and leaving at once
            time, exact = 0.0, True
        else:
            modes = (lam[c], v[c], inverse[c])
            time = j * h + _crossing(modes, (f, fm[c, i], edges[c, i]), previous, point, h)
            exact = False
        if time < best:
            best, chosen, identity = time, i, exact
    return best, chosen, identity


def precompile() -> None:
    """Compile the loop for the types :func:`aselin.sim.flow.propagate` gives it, into numba's
    cache beside this file (``make`` runs it once after installing: no process then compiles it
    again, and a report's worker processes do not each compile it at once)."""
    nz, slots = 2, 1
    state, empty = np.zeros(nz), np.zeros(0)
    carried = (state, np.zeros(len(INTS), dtype=np.int64), np.zeros(len(FLOATS)), np.zeros(nz))
    grid = (empty, 0.0, 1.0, 1, 1, 1)
    output = (np.zeros((0, nz)), np.zeros(0, dtype=np.int64), np.zeros(1))
    tables = (
        np.full(2 * REGIONS, -1, dtype=np.int64), np.zeros((slots, nz, nz)), np.zeros((slots, nz, nz)),
        np.zeros((slots, nz), complex), np.zeros((slots, nz, nz), complex), np.zeros((slots, nz, nz), complex),
        np.zeros(slots, dtype=np.bool_), np.zeros((slots, MAX_SURFACES, nz)), np.zeros((slots, MAX_SURFACES, nz)),
        np.zeros((slots, MAX_SURFACES)), np.zeros((slots, MAX_SURFACES)),
        np.zeros((slots, MAX_SURFACES), dtype=np.int64), np.zeros(slots, dtype=np.int64),
    )  # fmt: skip
    run(carried, grid, output, tables)
    complex_ = np.complex128
    trip_tables = (
        np.full(REGIONS, -1, dtype=np.int64), np.zeros(slots, dtype=np.bool_), np.zeros((slots, nz), complex_),
        np.zeros((slots, nz, nz), complex_), np.zeros((slots, nz, nz), complex_), np.zeros((slots, nz, nz)),
        np.zeros((slots, MAX_SURFACES, nz)),
        np.zeros((slots, MAX_SURFACES, nz)), np.zeros((slots, MAX_SURFACES)), np.zeros((slots, MAX_SURFACES)),
        np.zeros((slots, MAX_SURFACES), dtype=np.int64), np.zeros(slots, dtype=np.int64),
    )  # fmt: skip
    passes = 1
    trip_out = (
        np.zeros(passes), np.zeros((passes, nz)), np.zeros((passes, 1, 1)), np.zeros((passes, 1)),
        np.zeros((passes, 1)), np.zeros(passes, dtype=np.int64), np.zeros(passes, dtype=np.int64),
        np.zeros((1, nz)), np.zeros(6, dtype=np.int64),
    )  # fmt: skip
    trip((state, 0), (1.0, 0.0, 0, 1, 1), trip_tables, trip_out)
