"""The flutter clearance of a design on its governing model, hinge by hinge.

A clearance rests on the model that predicts the lowest flutter speed, not on the one a design
happens to be written for. For every hinge the design has (the literature spring, the EMA, the
SHA, the EMA after its failure) this module sweeps the wing with three aerodynamic models:

* ``quasi-steady``: the thesis's strip model (quasi-steady lift, damping derivatives);
* ``theodorsen``: Theodorsen's strip aerodynamics with its circulation lag as states (the
  state-space sweep);
* ``pk``: the same aerodynamics by the p-k method with the exact C(k).

The **governing** model is the one with the lowest flutter speed (a tie goes to the one listed
first). Each hinge is then judged against three criteria:

* **speed margin**: flutter free up to 1.15 V_D (CS 25.629(b)(1); MIL-A-8870C 3.1.1 asks the
  same 15 % on equivalent airspeed), on the governing model;
* **divergence**: none below 1.15 V_D, by the steady model (the same in all three);
* **damping**: a damping coefficient g = 2 zeta of at least 0.03 in every oscillatory aeroelastic
  mode up to V_D, zeta >= ``[envelope] min_damping_ratio`` (default 0.015; MIL-A-8870C 3.1.1),
  read on the governing model's sweep from ``[envelope] damping_from_speed`` (default 0 m/s). At
  rest the modes hold only the structure's damping (``[wing] damping_ratio``): with none the
  criterion fails there, which the result says rather than hides.

The failed EMA's hinge damper is sized again on the governing aerodynamics (Theodorsen's lag
states when Theodorsen or p-k governs; p-k's roots agree with them to well under 1 % here), with
its tolerance: the flutter speed at 0.5 and 0.9 times the design's damper, and the damper where
the flutter mode changes (the cliff of the damper curve).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import brentq

from aselin.analysis.damper import FAILED, DamperResult, damper_design
from aselin.analysis.flutter import flutter_sweep, speed_grid
from aselin.analysis.pk import pk_sweep
from aselin.analysis.sweep import FlutterResult
from aselin.design import CLEARANCE_LABEL, Design, DesignError, check_design
from aselin.results import JsonResult

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "GOVERNING_ORDER",
    "MODEL_NAMES",
    "SENSITIVITY_DAMPING_RATIO",
    "ClearanceResult",
    "Criterion",
    "DamperClearance",
    "HingeClearance",
    "clearance",
    "clearance_hinges",
]

# The models in the order a tie is broken, and how the report names them.
GOVERNING_ORDER = ("quasi-steady", "theodorsen", "pk")
MODEL_NAMES = {
    "quasi-steady": "quasi-steady strip (state space)",
    "theodorsen": "Theodorsen, lag states (state space)",
    "pk": "Theodorsen, exact C(k) (p-k)",
}
SENSITIVITY_DAMPING_RATIO = 0.01  # zeta of the sensitivity case (g = 0.02), the [wing] damping_ratio it sets
TOLERANCE_FACTORS = (0.5, 0.9)  # the design damper's tolerance: the flutter speed at these multiples
SPEED_SOURCE = "CS 25.629(b)(1); MIL-A-8870C 3.1.1: flutter free to 1.15 V_D (equivalent airspeed)"
DIVERGENCE_SOURCE = "CS 25.629(b)(1): free of divergence to 1.15 V_D"
DAMPING_SOURCE = "MIL-A-8870C 3.1.1: damping coefficient g = 2 zeta >= 0.03 up to V_L (here V_D)"
PK_BRACKET_FACTOR, PK_BRACKET_STEPS = 1.25, 7  # the p-k minimum's bracket about the lag states'
# halvings of log(D) between the two grid dampers that bracket a mode change (D to 1e-6 or better)
CLIFF_BISECTIONS = 24


@dataclass(frozen=True)
class Criterion(JsonResult):
    """One requirement and what the design achieves against it."""

    name: str  # "speed margin", "divergence", "damping"
    source: str  # the specification's paragraph
    required: float  # [m/s] for the speeds, [-] for the damping ratio
    achieved: float | None  # the same unit; None: none in the swept range (flutter or divergence free)
    passes: bool
    unit: str
    note: str = ""  # what a None achieved means, or where the value was read


@dataclass(frozen=True)
class DamperClearance(JsonResult):
    """The failed EMA's hinge damper on the governing aerodynamics."""

    model: str  # the governing model it is sized on ("quasi-steady", "theodorsen" or "pk")
    design_damper: float  # [N m s/rad] the design's [failure] damper
    min_damper: float | None  # [N m s/rad] the smallest that clears 1.15 V_D; None: none in the range
    passes: bool  # design_damper >= min_damper
    flutter_speed: float | None  # [m/s] with the design's damper (None: none in the sweep)
    tolerance: dict[str, float | None]  # "0.5", "0.9": the flutter speed at that multiple of the design damper
    # where the flutter mode changes along the damper curve [N m s/rad] (None: it does not), and the modes
    # below and above it; the curve is the state-space model's (Theodorsen's lag states where p-k governs)
    cliff_damper: float | None
    cliff_modes: tuple[str, str] | None
    curve: DamperResult

    JSON = (
        "model", "design_damper", "min_damper", "passes", "flutter_speed", "tolerance", "cliff_damper", "cliff_modes",
    )  # fmt: skip


@dataclass(frozen=True)
class HingeClearance(JsonResult):
    """One hinge's flutter speeds by the three models, and its verdicts."""

    hinge: str  # "spring", "ema", "sha", "ema-failed" ("wing": a wing without a surface)
    flutter_speed: dict[str, float | None]  # by model [m/s]; None: flutter free in the sweep, or no such model
    # (a typical section has no quasi-steady one: then the model is not in ``sweeps``)
    governing_model: str
    governing_flutter_speed: float | None  # [m/s]
    margin: float | None  # governing_flutter_speed / (1.15 V_D) - 1 [-]; None: flutter free in the sweep
    min_damping_ratio: float  # the least zeta of any oscillatory mode from damping_from_speed to V_D [-]
    min_damping_speed: float  # [m/s] where it is
    min_damping_mode: str  # that mode's label
    divergence_speed: float | None  # [m/s] the lowest of the models'
    # the governing model's flutter speed [m/s] with [wing] damping_ratio = SENSITIVITY_DAMPING_RATIO (g = 0.02):
    # {"damping_ratio", "flutter_speed"}; None on a typical section (its own zeta_h, zeta_alpha)
    sensitivity: dict[str, float | None] | None
    criteria: tuple[Criterion, ...]
    sweeps: dict[str, FlutterResult]  # by model, for the figures and tables
    damper: DamperClearance | None = None  # the failed EMA only

    JSON = (
        "flutter_speed", "governing_model", "governing_flutter_speed", "margin", "min_damping_ratio",
        "min_damping_speed", "min_damping_mode", "divergence_speed", "sensitivity", "criteria", "damper", "passes",
    )  # fmt: skip

    @property
    def passes(self) -> bool:
        return all(c.passes for c in self.criteria)


@dataclass(frozen=True)
class ClearanceResult(JsonResult):
    """The clearance of every hinge of a design (``aselin clearance --json``)."""

    design: str
    required_speed: float  # 1.15 V_D [m/s]
    dive_speed: float  # V_D [m/s]
    min_damping_ratio: float  # the criterion's zeta [-]
    damping_from_speed: float  # [m/s] the damping criterion's lowest speed
    hinges: dict[str, HingeClearance]

    JSON = ("design", "required_speed", "dive_speed", "min_damping_ratio", "damping_from_speed", "hinges", "passes")

    @property
    def passes(self) -> bool:
        return all(h.passes for h in self.hinges.values())

    def plot(self, ax=None, **kwargs) -> Figure:
        """A panel per hinge, its least damping against airspeed by each aerodynamic model, on a
        new grid or on ``ax`` (an Axes a hinge); returns the Figure."""
        from aselin.plots.clearance import plot_clearance

        return plot_clearance(self, axes=ax, **kwargs)[0]


def clearance_hinges(design: Design) -> tuple[str, ...]:
    """The hinges a design has, in the report's order: the spring whenever it has a surface, the
    EMA and the SHA when it describes them, the failed EMA when it also has ``[failure]``;
    ``("wing",)`` for a wing without a surface."""
    if not design.has_control_surface:
        return ("wing",)
    if design.section is not None:
        return ("spring",)
    kinds = ["spring"]
    if design.ema is not None:
        kinds.append("ema")
    if design.sha is not None:
        kinds.append("sha")
    if design.ema is not None and design.failure is not None:
        kinds.append(FAILED)
    return tuple(kinds)


def _variant(design: Design, model: str) -> Design | None:
    """``design`` under the aerodynamics ``model`` needs ("quasi-steady" or "theodorsen", which
    the p-k method solves); None where the design cannot have it (a typical section, or no damping
    derivatives for the thesis's quasi-steady model)."""
    aero = "quasi-steady" if model == "quasi-steady" else "theodorsen"
    if design.aero.model == aero:
        return design
    if aero == "quasi-steady":
        if design.section is not None or design.aero.Mthetadot is None:
            return None
        if design.has_control_surface and design.aero.Mbetadot is None:
            return None
    return design.with_values({"aero.model": aero})


def _sweep(design: Design, model: str, actuator: str | None) -> FlutterResult | None:
    """The flutter sweep of ``design`` by ``model`` with the hinge ``actuator``: exactly what
    ``aselin flutter --set aero.model=... [--method pk] --actuator ...`` computes."""
    variant = _variant(design, model)
    if variant is None:
        return None
    if model == "pk":
        return pk_sweep(variant, actuator=actuator)
    return flutter_sweep(variant, actuator=actuator)


def _speed(result: FlutterResult | None) -> float:
    return np.inf if result is None or result.flutter_speed is None else float(result.flutter_speed)


def _least_damping(result: FlutterResult, low: float, high: float) -> tuple[float, float, str]:
    """(zeta, speed [m/s], mode label): the least damping ratio of any oscillatory mode on the
    sweep's speeds in [low, high]."""
    inside = (result.speed >= low) & (result.speed <= high)
    zeta = np.where(result.modes.imag[inside] != 0, result.damping[inside], np.inf)
    if not np.isfinite(zeta).any():
        return np.inf, float(low), "none oscillatory"
    k, p = np.unravel_index(int(np.argmin(zeta)), zeta.shape)
    return float(zeta[k, p]), float(result.speed[inside][k]), result.mode_labels[p]


def _criteria(design: Design, governing: float, divergence: float, least: float, v_max: float) -> tuple[Criterion, ...]:
    required = design.clearance_speed
    env = design.envelope

    def speed_note(speed: float, what: str) -> str:
        return f"no {what} up to the sweep's {v_max:g} m/s" if not np.isfinite(speed) else ""

    return (
        Criterion(
            "speed margin", SPEED_SOURCE, required, None if not np.isfinite(governing) else governing,
            governing >= required, "m/s", speed_note(governing, "flutter"),
        ),
        Criterion(
            "divergence", DIVERGENCE_SOURCE, required, None if not np.isfinite(divergence) else divergence,
            divergence >= required, "m/s", speed_note(divergence, "divergence"),
        ),
        Criterion(
            "damping", DAMPING_SOURCE, env.min_damping_ratio, None if not np.isfinite(least) else least,
            least >= env.min_damping_ratio, "-",
            f"the least zeta of any oscillatory mode from {env.damping_from_speed:g} m/s to V_D = "
            f"{env.dive_speed:g} m/s",
        ),
    )  # fmt: skip


def _flutter_mode(design: Design, damper: float) -> tuple[float, str | None]:
    """(flutter speed [m/s], the flutter mode's label) of the failed EMA with ``damper``."""
    r = flutter_sweep(design.with_values({"failure.damper": float(damper)}), actuator=FAILED)
    return _speed(r), None if r.flutter is None else r.mode_labels[r.flutter.mode]


def _cliff(design: Design, curve: DamperResult) -> tuple[float | None, tuple[str, str] | None]:
    """The first damper of the curve where the flutter mode changes, located by bisection in
    log(D) between the two grid dampers around it; (None, None) where it never changes."""
    modes = [_flutter_mode(design, d)[1] for d in curve.dampers]
    for i in range(len(modes) - 1):
        if modes[i] != modes[i + 1] and modes[i] is not None and modes[i + 1] is not None:
            lo, hi = float(curve.dampers[i]), float(curve.dampers[i + 1])
            lo = max(lo, hi * 1e-6)
            for _ in range(CLIFF_BISECTIONS):
                mid = float(np.sqrt(lo * hi))
                if _flutter_mode(design, mid)[1] == modes[i]:
                    lo = mid
                else:
                    hi = mid
            return float(np.sqrt(lo * hi)), (modes[i], modes[i + 1])
    return None, None


def _pk_speed(design: Design, damper: float) -> float:
    """The failed EMA's p-k flutter speed [m/s] with ``damper`` (+inf: none in the sweep)."""
    return _speed(pk_sweep(design.with_values({"failure.damper": float(damper)}), actuator=FAILED))


def _pk_minimum(design: Design, start: float, required: float) -> float | None:
    """The smallest damper whose p-k flutter speed is ``required``, root-found in log(D) from a
    bracket about ``start`` (the lag states' minimum, within a few per cent of it); None where
    no bracket is found within a factor of 4 either way."""
    lo, hi = start, start
    for _ in range(PK_BRACKET_STEPS):
        if _pk_speed(design, hi) >= required:
            break
        hi *= PK_BRACKET_FACTOR
    else:
        return None
    for _ in range(PK_BRACKET_STEPS):
        if _pk_speed(design, lo) < required:
            break
        lo /= PK_BRACKET_FACTOR
    else:
        return lo  # clears down to a quarter of the lag states' minimum: no sharper answer is asked

    def excess(log_d: float) -> float:
        return min(_pk_speed(design, float(np.exp(log_d))), 2 * required) - required

    return float(np.exp(brentq(excess, np.log(lo), np.log(hi), xtol=1e-6)))


def _damper_clearance(design: Design, governing_model: str) -> DamperClearance:
    """The failed EMA's damper sized on the governing aerodynamics: the damper curve on the state-space
    model (quasi-steady, or Theodorsen's lag states), and where p-k governs its minimum root-found
    again by p-k from the lag states' one, the flutter speeds by p-k too."""
    model = "quasi-steady" if governing_model == "quasi-steady" else "theodorsen"
    variant = _variant(design, model)
    curve = damper_design(variant)
    damper = design.failure.damper
    cliff, modes = _cliff(variant, curve)
    if governing_model == "pk":
        minimum = None if curve.min_damper is None else _pk_minimum(variant, curve.min_damper, curve.required_speed)

        def speed_at(d: float) -> float:
            return _pk_speed(variant, d)

    else:
        minimum = curve.min_damper

        def speed_at(d: float) -> float:
            return _flutter_mode(variant, d)[0]

    return DamperClearance(
        model=governing_model,
        design_damper=damper,
        min_damper=minimum,
        passes=minimum is not None and damper >= minimum,
        flutter_speed=_finite(speed_at(damper)),
        tolerance={f"{k:g}": _finite(speed_at(k * damper)) for k in TOLERANCE_FACTORS},
        cliff_damper=cliff,
        cliff_modes=modes,
        curve=curve,
    )


def _finite(speed: float) -> float | None:
    return float(speed) if np.isfinite(speed) else None


def _hinge(design: Design, hinge: str) -> HingeClearance:
    actuator = None if hinge == "wing" else hinge
    sweeps = {model: _sweep(design, model, actuator) for model in GOVERNING_ORDER}
    speeds = {model: _speed(r) for model, r in sweeps.items()}
    governing_model = min((m for m in GOVERNING_ORDER if sweeps[m] is not None), key=lambda m: speeds[m])
    governing = speeds[governing_model]
    found = {m: r for m, r in sweeps.items() if r is not None}
    divergence = min((np.inf if r.divergence_speed is None else r.divergence_speed) for r in found.values())
    env = design.envelope
    least, at, mode = _least_damping(found[governing_model], env.damping_from_speed, env.dive_speed)
    sensitivity = None
    if design.section is None:
        damped = design.with_values({"wing.damping_ratio": SENSITIVITY_DAMPING_RATIO})
        speed = _finite(_speed(_sweep(damped, governing_model, actuator)))
        sensitivity = {"damping_ratio": SENSITIVITY_DAMPING_RATIO, "flutter_speed": speed}
    v_max = float(speed_grid(design)[-1])
    return HingeClearance(
        hinge=hinge,
        flutter_speed={m: (None if r is None else _finite(speeds[m])) for m, r in sweeps.items()},
        governing_model=governing_model,
        governing_flutter_speed=_finite(governing),
        margin=None if not np.isfinite(governing) else governing / design.clearance_speed - 1.0,
        min_damping_ratio=least,
        min_damping_speed=at,
        min_damping_mode=mode,
        divergence_speed=_finite(divergence),
        sensitivity=sensitivity,
        criteria=_criteria(design, governing, divergence, least, v_max),
        sweeps=found,
        damper=_damper_clearance(design, governing_model) if hinge == FAILED else None,
    )


def clearance(design: Design) -> ClearanceResult:
    """Every hinge of ``design`` (:func:`clearance_hinges`) swept by the three models on the
    design's ``[sweep]`` grid, its governing model, margin, least damping and verdicts."""
    check_design(design)
    if design.envelope is None:
        raise DesignError("envelope", f"missing, expected a table: the clearance is judged at {CLEARANCE_LABEL}")
    top = float(speed_grid(design)[-1])
    if top < design.clearance_speed:
        raise DesignError(
            "sweep.v_max",
            f"got {top:g}, expected at least {CLEARANCE_LABEL} = {design.clearance_speed:.4g} m/s: "
            "the clearance sweeps up to it",
        )
    hinges = {hinge: _hinge(design, hinge) for hinge in clearance_hinges(design)}
    env = design.envelope
    return ClearanceResult(
        design=design.name,
        required_speed=design.clearance_speed,
        dive_speed=env.dive_speed,
        min_damping_ratio=env.min_damping_ratio,
        damping_from_speed=env.damping_from_speed,
        hinges=hinges,
    )
