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

The state it carries between calls is in two small arrays (:data:`INTS`, :data:`FLOATS`).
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
    "INTS",
    "MAX_SURFACES",
    "NEED",
    "REGIONS",
    "SLIDING",
    "cubic_root",
    "region_id",
    "region_of",
    "run",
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
