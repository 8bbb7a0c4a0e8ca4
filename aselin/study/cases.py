"""The cases of a parameter study (``aselin study``): grids and random draws over design keys.

A study varies any numeric design key that ``--set`` accepts. ``--grid KEY=START:STOP:N`` gives N
values from START to STOP, evenly spaced (``KEY=log:START:STOP:N``: evenly in log); several grids
make their Cartesian product. ``--random KEY=normal(MEAN,SD)`` or ``KEY=uniform(LO,HI)`` draws
``samples`` values of each key from one seeded generator (NumPy's PCG64): the same seed gives
the same cases on any machine. With grids and random keys together, every grid point gets the
same draws (common random numbers: a difference between grid points is not sampling noise).

Each case is identified by a hash of its overrides and of what else decides its result (the
aselin version, the base design, the hinge and the quantities): a study rerun with the same
``--out`` skips the cases already in it.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
import typing
from dataclasses import dataclass

import numpy as np

from aselin.design import Design, design_key_type
from aselin.errors import InputError

__all__ = [
    "MAX_CASES",
    "Case",
    "GridAxis",
    "RandomKey",
    "case_id",
    "parse_grid",
    "parse_random",
    "study_cases",
]

MAX_CASES = 100_000  # a study's cases, grid points times samples: the table stays a few MB
MAX_GRID_POINTS = 10_000  # points of one grid axis
MAX_SAMPLES = 100_000

_NUMBER = r"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"
_DISTRIBUTION = re.compile(rf"(normal|uniform)\(\s*{_NUMBER}\s*,\s*{_NUMBER}\s*\)")


@dataclass(frozen=True)
class GridAxis:
    """One ``--grid`` key and its values."""

    key: str
    values: tuple[float, ...] | tuple[int, ...]


@dataclass(frozen=True)
class RandomKey:
    """One ``--random`` key: ``normal`` (a = mean, b = standard deviation) or ``uniform`` (a = low, b = high)."""

    key: str
    distribution: str
    a: float
    b: float

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        if self.distribution == "normal":
            return rng.normal(self.a, self.b, n)
        return rng.uniform(self.a, self.b, n)


@dataclass(frozen=True)
class Case:
    """One case: its overrides (key, value), in the order the keys were given."""

    overrides: tuple[tuple[str, float | int], ...]

    @property
    def values(self) -> dict[str, float | int]:
        return dict(self.overrides)


def _split(text: str, flag: str) -> tuple[str, str]:
    key, sep, spec = text.partition("=")
    key, spec = key.strip(), spec.strip()
    if not sep or not key or not spec:
        raise InputError(flag, f"got {text!r}, expected KEY=SPEC with a dotted design key")
    return key, spec


def _numeric_key(design: Design, key: str, flag: str) -> bool:
    """A key a study can vary: one the design file may hold, holding a number; True if a whole one."""
    annotation = design_key_type(key, flag)
    options = typing.get_args(annotation) or (annotation,)
    if not any(option in (float, int) for option in options):
        raise InputError(flag, f"{key} does not hold a number: a study varies numeric design keys")
    return float not in options


def _finite(text: str, flag: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError(flag, f"got {text!r} as {what}, expected a number") from None
    if not math.isfinite(value):
        raise InputError(flag, f"got {text!r} as {what}, expected a finite number")
    return value


def parse_grid(design: Design, text: str) -> GridAxis:
    """``KEY=START:STOP:N`` or ``KEY=log:START:STOP:N`` (START, STOP > 0) as an axis."""
    flag = "--grid"
    key, spec = _split(text, flag)
    whole = _numeric_key(design, key, flag)
    log = spec.startswith("log:")
    parts = spec.removeprefix("log:").split(":")
    if len(parts) != 3:
        raise InputError(flag, f"got {text!r}, expected KEY=START:STOP:N or KEY=log:START:STOP:N")
    start, stop = _finite(parts[0], flag, "START"), _finite(parts[1], flag, "STOP")
    try:
        n = int(parts[2])
    except ValueError:
        raise InputError(flag, f"got {parts[2]!r} as N, expected a whole number of points") from None
    if not 1 <= n <= MAX_GRID_POINTS:
        raise InputError(flag, f"got N = {n}, expected 1 to {MAX_GRID_POINTS} points")
    if n == 1 and start != stop:
        raise InputError(flag, f"got N = 1 from {start:g} to {stop:g}: one point needs START = STOP")
    if log and not (start > 0 and stop > 0):
        raise InputError(flag, f"got {text!r}: a log: grid needs START and STOP > 0")
    with np.errstate(all="ignore"):  # a span past the largest float: refused below
        values = np.geomspace(start, stop, n) if log else np.linspace(start, stop, n)
    if not np.all(np.isfinite(values)):
        raise InputError(flag, f"got {text!r}: its points are not all finite numbers")
    if whole:  # an integer key (sweep.n): whole points only, kept as integers
        if not np.all(values == np.round(values)):
            raise InputError(flag, f"got {text!r}: {key} holds a whole number, and these points are not all whole")
        return GridAxis(key, tuple(int(v) for v in np.round(values)))
    return GridAxis(key, tuple(float(v) for v in values))


def parse_random(design: Design, text: str) -> RandomKey:
    """``KEY=normal(MEAN,SD)`` (SD > 0) or ``KEY=uniform(LO,HI)`` (LO < HI) as a random key."""
    flag = "--random"
    key, spec = _split(text, flag)
    if _numeric_key(design, key, flag):
        raise InputError(flag, f"{key} holds a whole number: vary it with --grid, not a random draw")
    match = _DISTRIBUTION.fullmatch(spec)
    if match is None:
        raise InputError(flag, f"got {text!r}, expected KEY=normal(MEAN,SD) or KEY=uniform(LO,HI)")
    kind = match.group(1)
    a, b = _finite(match.group(2), flag, "the first parameter"), _finite(match.group(3), flag, "the second")
    if kind == "normal" and not b > 0:
        raise InputError(flag, f"got {text!r}: the standard deviation must be > 0")
    if kind == "uniform" and not a < b:
        raise InputError(flag, f"got {text!r}: uniform(LO,HI) needs LO < HI")
    if not (math.isfinite(b - a) and math.isfinite(abs(a) + 40 * abs(b))):
        raise InputError(flag, f"got {text!r}: its draws would not all be finite numbers")
    return RandomKey(key, kind, a, b)


def study_cases(
    grids: tuple[GridAxis, ...], randoms: tuple[RandomKey, ...] = (), *, samples: int = 0, seed: int = 0
) -> tuple[Case, ...]:
    """Every case: the grids' Cartesian product (the first key varying slowest), each point with
    the ``samples`` draws of the random keys (the same draws at every point)."""
    keys = [g.key for g in grids] + [r.key for r in randoms]
    duplicated = sorted({k for k in keys if keys.count(k) > 1})
    if duplicated:
        raise InputError("--grid/--random", f"{', '.join(duplicated)} varied twice: give each key once")
    if not keys:
        raise InputError("--grid/--random", "nothing to vary: give at least one --grid or --random")
    if randoms and not 1 <= samples <= MAX_SAMPLES:
        raise InputError("--samples", f"got {samples}, expected 1 to {MAX_SAMPLES} with --random")
    if not randoms and samples:
        raise InputError("--samples", "given without --random: a grid study has no samples")
    if not randoms and seed:
        raise InputError("--seed", "given without --random: a grid study draws nothing")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError("--seed", f"got {seed!r}, expected a whole number >= 0")
    points = math.prod(len(g.values) for g in grids) * (samples if randoms else 1)
    if points > MAX_CASES:
        raise InputError("--grid/--samples", f"{points} cases, expected at most {MAX_CASES}")
    rng = np.random.default_rng(seed)
    draws = [r.draw(rng, samples) for r in randoms]  # key by key: adding a key keeps the earlier draws
    out = []
    for point in itertools.product(*(g.values for g in grids)):
        fixed = tuple(zip((g.key for g in grids), point, strict=True))
        if not randoms:
            out.append(Case(fixed))
            continue
        for i in range(samples):
            out.append(Case(fixed + tuple((r.key, float(d[i])) for r, d in zip(randoms, draws, strict=True))))
    return tuple(out)


def case_id(index: int, case: Case, context: dict[str, object]) -> str:
    """The case's identity: a hash of its place in the study, its overrides (each value to the
    last bit) and ``context`` (the aselin version, the base design, the hinge, the quantities).
    The place tells apart cases whose overrides are the same (a grid from START to START)."""
    text = json.dumps(
        {"index": index, "overrides": [[k, float(v).hex()] for k, v in case.overrides], "context": context},
        sort_keys=True,
    )
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]
