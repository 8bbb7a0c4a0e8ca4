"""Design of the EMA's speed and position loops with CasADi, verified with python-control.

The loaded actuator (docs/reference.md): the EMA driving the control-surface inertia on
the bench. Its plant G(jw) from the current command to the motor speed and to the output
position is C (jwI - A)^-1 B, written once on an array namespace so that the same
expressions run on NumPy floats (verification, finite differences) and on CasADi symbols
(the NLP): complex numbers are (re, im) pairs and the resolvent is a real block solve, so
CasADi needs neither complex numbers nor symbolic eigenvalues.

NLP, in the logarithms of the gains and of two crossover frequencies:
  |T_s(j w_bs)|^2 = 1/2,  |T_p(j w_bp)|^2 = 1/2                 closed-loop bandwidths
  |L(j w_c)|^2 = 1,  Re L(j w_c) >= -cos(PM)                    phase-margin floor, each loop
  |1 + L(j w_k)|^2 >= 1/Ms^2 on a frequency grid                 sensitivity peak, each loop,
                                                                  first mechanical mode included
  |T(j w_k)|^2 >= 1/2 on the grid below each bandwidth           the bandwidth is the first crossing
  maximise the speed-loop integral gain (stiffness against slow hinge moments).
Every achieved figure is then measured independently on python-control models.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import hashlib
import json
import math
import os
import signal
import tempfile
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import casadi as ca
import control
import numpy as np
import scipy.linalg

from aselin import __version__
from aselin.design import (
    Design,
    DesignError,
    Ema,
    EmaGains,
    EmaTargets,
    check_design,
    missing_table,
)
from aselin.errors import NO_CACHE_ENV, SPEED_OF_SOUND, InputError, check_flag
from aselin.models.drive import actuator_drive
from aselin.models.ema import ema_mechanics, speed_controller
from aselin.models.node import attach_inertia
from aselin.models.structure import structure_airspeed_model, surface_inertia
from aselin.results import JsonResult
from aselin.synthesis.flutter_constraint import GRID_POINTS, damping_on_grid, flutter_constraint
from aselin.synthesis.margins import LoopMargins, loop_margins

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "CasadiOps",
    "LoopDesign",
    "LoopFigures",
    "LoopProblem",
    "NumpyOps",
    "designed_loops",
    "loop_models",
    "set_disk_cache",
    "with_given_gains",
]

GRID = np.logspace(-1, 4, 300)  # [rad/s] where the sensitivity peak is enforced and measured
IPOPT_OPTIONS = {
    "ipopt.print_level": 0,
    "print_time": False,
    "ipopt.sb": "yes",
    "ipopt.tol": 1e-9,
    "ipopt.max_iter": 150,
    # NaN at a trial point only makes IPOPT backtrack; the result is measured again anyway
    "show_eval_warnings": False,
}
# IPOPT iterations of each start of a probe of the best achievable speed bandwidth: the feasible
# probes of the baseline's infeasible 60 Hz converge in 13-26 from the scaled neighbour, the
# infeasible ones take 100-150 to IPOPT's verdict
PROBE_ITERATIONS = 60


# --- the equations, once, on floats or CasADi symbols ---------------------------------


@dataclass(frozen=True)
class Cx:
    """A complex number as a (re, im) pair of floats, arrays or CasADi expressions."""

    re: Any
    im: Any

    def __add__(self, other: Cx | float) -> Cx:
        other = _cx(other)
        return Cx(self.re + other.re, self.im + other.im)

    __radd__ = __add__

    def __mul__(self, other: Cx | float) -> Cx:
        other = _cx(other)
        return Cx(self.re * other.re - self.im * other.im, self.re * other.im + self.im * other.re)

    __rmul__ = __mul__

    def __truediv__(self, other: Cx) -> Cx:
        den = other.abs2()
        return Cx((self.re * other.re + self.im * other.im) / den, (self.im * other.re - self.re * other.im) / den)

    def abs2(self) -> Any:
        return self.re * self.re + self.im * self.im


def _cx(value: Cx | float) -> Cx:
    return value if isinstance(value, Cx) else Cx(value, 0.0)


class NumpyOps:
    """The array operations of the loop equations on NumPy floats (verification, finite differences)."""

    solve = staticmethod(np.linalg.solve)
    block = staticmethod(np.block)


class CasadiOps:
    """The same operations on CasADi symbols (the NLP)."""

    solve = staticmethod(ca.solve)

    @staticmethod
    def block(rows: list[list[Any]]) -> Any:
        return ca.blockcat(rows)


def plant_response(plant: control.StateSpace, w: Any, xp: Any = NumpyOps) -> tuple[tuple[Cx, Cx], tuple[Cx, Cx]]:
    """((omega_m/i_cmd, omega_m/T_ext), (beta_act/i_cmd, beta_act/T_ext)) at s = jw, by the real
    block solve of (jwI - A) X = B.

    The plant is balanced first (its states span 1 to 1e7 in scale); a numeric frequency is
    solved by LAPACK whatever the namespace, so only a symbolic one goes through CasADi.
    """
    a, b, c = _balanced(plant)
    if isinstance(w, int | float | np.floating):
        xp = NumpyOps
    n = a.shape[0]
    eye = np.eye(n)
    m = xp.block([[-a, -w * eye], [w * eye, -a]])
    x = xp.solve(m, np.vstack([b, np.zeros_like(b)]))
    re, im = c @ x[:n, :], c @ x[n:, :]
    return tuple(tuple(Cx(re[i, j], im[i, j]) for j in range(2)) for i in range(2))


def _balanced(plant: control.StateSpace) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(D^-1 A D, D^-1 B, C D) with D from LAPACK's balancing of A (a similarity: same response)."""
    a, b, c = np.asarray(plant.A), np.asarray(plant.B), np.asarray(plant.C)
    _, (scale, _) = scipy.linalg.matrix_balance(a, permute=False, separate=True)
    return a * (1.0 / scale)[:, None] * scale[None, :], b / scale[:, None], c * scale[None, :]


@dataclass(frozen=True)
class Loops:
    """The two open loops, the closed loops and the loaded compliance at one frequency."""

    speed_open: Cx
    speed_closed: Cx
    position_open: Cx
    position_closed: Cx
    compliance: Cx  # beta_act/T_ext of the loaded EMA, loops closed [rad/(N m)]


def loops_at(plant: control.StateSpace, n: float, gains: tuple[Any, Any, Any], w: Any, xp: Any = NumpyOps) -> Loops:
    """L_s = C_s G_wi, T_s = L_s/(1+L_s); L_p = N Kpp G_bi C_s/(1 + L_s), T_p = L_p/(1+L_p);
    with i = C_s (-N Kpp beta - omega_m), the compliance beta/T_ext = G_bT + G_bi i/T_ext where
    i/T_ext = -C_s (N Kpp G_bT + G_wT) / (1 + L_s + N Kpp C_s G_bi).

    ``gains`` = (Kp, Ki, Kpp), floats or CasADi expressions.
    """
    kp, ki, kpp = gains
    (g_wi, g_wt), (g_bi, g_bt) = plant_response(plant, w, xp)
    c_s = Cx(kp, -ki / w)  # Kp + Ki/(jw)
    l_s = c_s * g_wi
    t_s = l_s / (1.0 + l_s)
    l_p = (n * kpp) * (g_bi * c_s) / (1.0 + l_s)
    t_p = l_p / (1.0 + l_p)
    current = -1.0 * (c_s * ((n * kpp) * g_bt + g_wt)) / (1.0 + l_s + (n * kpp) * (c_s * g_bi))
    return Loops(l_s, t_s, l_p, t_p, g_bt + g_bi * current)


# --- results ----------------------------------------------------------------------------


@dataclass(frozen=True)
class LoopFigures(JsonResult):
    """What a loop design achieves (its JSON: every figure, by its field name)."""

    speed_bandwidth_hz: float  # [Hz], -3 dB of the speed closed loop
    position_bandwidth_hz: float  # [Hz], -3 dB of the position closed loop
    speed_phase_margin_deg: float  # [deg]
    position_phase_margin_deg: float  # [deg]
    closed_loop_min_damping: float  # [-], least damped pole of the loaded actuator
    speed_max_sensitivity: float  # [-], peak |1/(1+L_s)|
    # [m/s], the EMA on the wing: achieved, by the tracked sweep at FLUTTER_SWEEP_POINTS speeds
    # of the design's [sweep] range (None: none there); predicted, the NLP's with a requirement
    flutter_speed: float | None = None
    # Every 0 dB crossing with its phase margin and every -180 deg crossing with its gain margin
    # (the phase margins above are the least of them); measured only (None: the NLP's prediction)
    speed_margins: LoopMargins | None = None
    position_margins: LoopMargins | None = None


@dataclass(frozen=True)
class LoopDesign(JsonResult):
    """Gains, the targets they were designed for, and the figures python-control measures."""

    gains: EmaGains
    targets: EmaTargets | None  # None when the design file gives the gains
    achieved: LoopFigures  # measured on python-control models
    predicted: LoopFigures | None  # as the NLP saw them (None without design)
    solver_status: str  # IPOPT's return status, or "given" for gains from the design file
    iterations: int
    # The NLP's solution: log Kp, log Ki, log Kpp, log of the two crossovers [rad/s] and, with a
    # flutter requirement or for the fastest loops, V_f [m/s] (None for given gains): a warm start
    solution: tuple[float, ...] | None = None
    # the python-control models ``achieved`` was measured on (what .plot() draws); not compared,
    # not in the JSON (None: a LoopDesign built by hand)
    models: LoopModels | None = field(default=None, compare=False, repr=False)

    JSON = ("gains", "targets", "achieved", "solver")  # the JSON contract of ``aselin loops --json``

    @property
    def solver(self) -> dict[str, object]:
        """IPOPT's return status and iteration count ('given', 0 for given gains)."""
        return {"status": self.solver_status, "iterations": self.iterations}

    def plot(self, ax=None, **kwargs) -> Figure:
        """Bode of the speed loop (left) and the position loop (right) of ``models``, margins marked,
        on a new 2 x 2 grid or on ``ax`` (2 x 2 axes: magnitude above phase); returns the Figure."""
        from aselin.plots.actuators import plot_loop_design

        return plot_loop_design(self, axes=ax, **kwargs)[0]


# --- python-control models and the independent measurements ----------------------------


@dataclass(frozen=True)
class LoopModels:
    """python-control models of the loaded EMA's loops for given gains."""

    plant: control.StateSpace  # i_cmd -> (omega_m, beta_act), loaded, no control
    speed_open: control.StateSpace  # e_omega -> omega_m
    speed_closed: control.StateSpace  # omega_cmd -> omega_m
    position_open: control.StateSpace  # e_beta -> beta_act, speed loop closed
    position_closed: control.StateSpace  # beta_cmd -> beta_act
    loaded: control.StateSpace  # beta_cmd, T_ext -> beta_act, with the load inertia

    def __reduce__(self):
        """Pickled as each model's matrices and signal names (a python-control StateSpace holds
        lambdas, which pickle refuses): a LoopDesign holding them crosses to worker processes."""
        parts = [getattr(self, f.name) for f in dataclasses.fields(self)]
        return _loop_models, tuple(
            (m.A, m.B, m.C, m.D, m.input_labels, m.output_labels, m.state_labels, m.name) for m in parts
        )


def _loop_models(*parts: tuple) -> LoopModels:
    """The LoopModels of the matrices and signal names ``LoopModels.__reduce__`` pickled."""
    return LoopModels(*(control.ss(*m[:4], inputs=m[4], outputs=m[5], states=m[6], name=m[7]) for m in parts))


def bench_plant(ema: Ema, load_inertia: float) -> control.StateSpace:
    """The uncontrolled loaded EMA: (i_cmd, T_ext) -> (omega_m, beta_act)."""
    return attach_inertia(ema_mechanics(ema), load_inertia, ["i_cmd", "T_ext"], ["omega_m", "beta_act"], "bench_plant")


def without_unobservable_rest(sys: control.StateSpace, rtol: float = 1e-9) -> control.StateSpace:
    """``sys`` without its unobservable modes at rest (A v = 0 and C v = 0).

    The speed loop does not see the motor and the surface turning together; that rigid-body
    rotation is an unobservable pole at s = 0 that would otherwise stay in its closed loop.
    With x = Q z + N w, N spanning null([A; C]) and Q its orthonormal complement, A N = 0
    and C N = 0 make z' = Q^T A Q z + Q^T B u, y = C Q z exact.
    """
    a, b, c, d = sys.A, sys.B, sys.C, sys.D
    null = scipy.linalg.null_space(np.vstack([a, c]), rcond=rtol)
    if null.shape[1] == 0:
        return sys
    q = scipy.linalg.null_space(null.T)
    return control.ss(q.T @ a @ q, q.T @ b, c @ q, d, inputs=sys.input_labels, outputs=sys.output_labels, name=sys.name)


def loop_models(design: Design, gains: EmaGains) -> LoopModels:
    """The loops of the design's EMA with ``gains``, on the surface inertia as bench load."""
    ema = design.ema
    plant = bench_plant(ema, surface_inertia(design))
    pi = speed_controller(gains)
    speed_open = without_unobservable_rest(control.series(pi, plant[0, 0]))
    speed_closed = control.feedback(speed_open, 1)
    with_speed_loop = control.interconnect(
        [plant, pi, control.summing_junction(inputs=["omega_cmd", "-omega_m"], output="e_omega")],
        inplist=["omega_cmd"],
        outlist=["beta_act"],
        inputs=["omega_cmd"],
        outputs=["beta_act"],
        check_unused=False,
    )
    position_open = ema.reduction * gains.position_kp * with_speed_loop
    position_closed = control.feedback(position_open, 1)
    loaded = actuator_drive(design, "ema", gains=gains, form="loaded").lti
    return LoopModels(plant, speed_open, speed_closed, position_open, position_closed, loaded)


def _min_damping(sys: control.StateSpace) -> float:
    poles = sys.poles()
    poles = poles[np.abs(poles) > 1e-9]
    return float(np.min(-poles.real / np.abs(poles)))


def _bandwidth_hz(closed: control.StateSpace) -> float:
    """python-control's -3 dB bandwidth [Hz] (nan when it finds none: measure() refuses it)."""
    try:
        return float(control.bandwidth(closed)) / (2 * np.pi)
    except ValueError:  # its bracket finds no -3 dB crossing: a loop with no usable bandwidth
        return float("nan")


# the figures that are numbers (the crossovers aside): each must be finite
_NUMBERS = tuple(f.name for f in dataclasses.fields(LoopFigures) if not f.name.endswith("_margins"))


def measure(models: LoopModels, *, designed: bool = False) -> LoopFigures:
    """Every figure measured on the python-control models (poles, bandwidth, margin); ``designed``:
    the gains were designed for the design's ``[ema.targets]`` (what an error names), not given."""
    _, pm_s, _, _ = control.margin(models.speed_open)
    _, pm_p, _, _ = control.margin(models.position_open)
    sens = control.frequency_response(control.feedback(1, models.speed_open), GRID)
    figures = LoopFigures(
        speed_bandwidth_hz=_bandwidth_hz(models.speed_closed),
        position_bandwidth_hz=_bandwidth_hz(models.position_closed),
        speed_phase_margin_deg=float(pm_s),
        position_phase_margin_deg=float(pm_p),
        closed_loop_min_damping=_min_damping(models.loaded),
        speed_max_sensitivity=float(np.max(np.abs(sens.complex))),
        speed_margins=loop_margins(models.speed_open),
        position_margins=loop_margins(models.position_open),
    )
    numbers = {name: getattr(figures, name) for name in _NUMBERS}
    bad = [name for name, value in numbers.items() if value is not None and not np.isfinite(value)]
    if bad and designed:
        raise DesignError(
            "ema.targets",
            f"the gains designed for them make loops with no finite {', '.join(bad)} (measured on the linear "
            "models): expected targets, and an EMA ([ema]), whose speed and position loops have a -3 dB bandwidth "
            "and a phase margin",
        )
    if bad:
        raise DesignError(
            "ema.gains",
            f"the loops these gains make have no finite {', '.join(bad)}: expected gains that give the speed "
            "and position loops a -3 dB bandwidth and a phase margin",
        )
    return figures


# --- the NLP ----------------------------------------------------------------------------


@dataclass(frozen=True)
class LoopProblem:
    """The NLP's functions of z = log(Kp, Ki, Kpp, w_cs, w_cp) and of the speed-loop
    bandwidth w_bs [rad/s], a parameter so that one solver serves every bandwidth tried."""

    plant: control.StateSpace
    n: float
    targets: EmaTargets
    stiffness_scale: float  # [N m/rad], to scale the compliance constraints

    def constraints(self, z: Any, wbs: Any, xp: Any) -> tuple[list[Any], list[Any]]:
        """(equalities == 0, inequalities >= 0)."""
        casadi = xp is CasadiOps
        exp = ca.exp if casadi else np.exp
        kp, ki, kpp, wcs, wcp = (exp(z[i]) for i in range(5))
        gains = (kp, ki, kpp)
        t = self.targets
        wbp = 2 * np.pi * t.position_bandwidth_hz
        cos_pm = float(np.cos(np.radians(t.phase_margin_deg)))
        at_bs = loops_at(self.plant, self.n, gains, wbs, xp)
        at_bp = loops_at(self.plant, self.n, gains, wbp, xp)
        at_cs = loops_at(self.plant, self.n, gains, wcs, xp)
        at_cp = loops_at(self.plant, self.n, gains, wcp, xp)
        eq = [
            at_bs.speed_closed.abs2() - 0.5,
            at_bp.position_closed.abs2() - 0.5,
            at_cs.speed_open.abs2() - 1.0,
            at_cp.position_open.abs2() - 1.0,
        ]
        ineq = [at_cs.speed_open.re + cos_pm, at_cp.position_open.re + cos_pm]
        # The passivity edge itself, besides the grid points above it.
        ineq.append(
            -self.stiffness_scale * loops_at(self.plant, self.n, gains, 2 * np.pi * t.passive_above_hz).compliance.im
        )
        floor = 1.0 / t.max_sensitivity**2
        below = ca.if_else if casadi else (lambda c, a, b: a if c else b)
        for w in GRID:
            at = loops_at(self.plant, self.n, gains, float(w), xp)
            ineq.append((1.0 + at.speed_open).abs2() - floor)
            ineq.append((1.0 + at.position_open).abs2() - floor)
            # The bandwidth is the *first* -3 dB crossing: no dip below it at lower frequencies
            # (the drive-train antiresonance would otherwise pass for the bandwidth).
            ineq.append(below(w < 0.98 * wbs, at.speed_closed.abs2() - 0.5, 1.0))
            if w < 0.98 * wbp:
                ineq.append(at.position_closed.abs2() - 0.5)
            # Passive above the wing's modes: Im S >= 0, i.e. Im(beta/T) <= 0 (the load
            # inertia only adds a real -J w^2 to 1/S). Scaled by the drive-train stiffness.
            if w >= 2 * np.pi * t.passive_above_hz:
                ineq.append(-self.stiffness_scale * at.compliance.im)
        return eq, ineq

    def starts(self, ema: Ema, load_inertia: float, wbs: float) -> list[np.ndarray]:
        """Rigid-body first guesses: speed loop K_t Kp / J_tot = w_bs, the PI zero a factor 2-8
        below it, crossovers near the bandwidths. The NLP is not convex; IPOPT may call a start
        locally infeasible, so a target is declared infeasible only if every start fails."""
        j_tot = ema.rotor_inertia + load_inertia / ema.reduction**2
        wbp = 2 * np.pi * self.targets.position_bandwidth_hz
        kp = wbs * j_tot / ema.torque_constant
        return [
            np.log([kp * gain, kp * gain * wbs / ratio, wbp, wbs / 1.3, wbp / 1.3])
            for ratio in (4.0, 2.0, 8.0)
            for gain in (1.0, 0.6)
        ]


@dataclass(frozen=True)
class _Solver:
    problem: LoopProblem
    nlp: Any  # casadi.Function
    n_eq: int
    n_ineq: int
    callback: Any = None  # the flutter requirement's casadi.Callback, kept alive with its NLP


@functools.lru_cache(maxsize=8)
def _expressions(problem: LoopProblem) -> tuple[Any, Any, list, list]:
    """The loop constraints in CasADi's symbols, (z, w_bs, equalities, inequalities): built once a
    problem (most of an NLP's set-up, about 1.5 s), shared by its NLPs."""
    z = ca.SX.sym("z", 5)
    wbs = ca.SX.sym("w_bs")
    eq, ineq = problem.constraints(z, wbs, CasadiOps)
    return z, wbs, eq, ineq


@functools.lru_cache(maxsize=8)
def _solver(problem: LoopProblem, max_iter: int | None = None) -> _Solver:
    """The plain NLP (IPOPT_OPTIONS; ``max_iter``: its iteration cap instead)."""
    z, wbs, eq, ineq = _expressions(problem)
    options = IPOPT_OPTIONS if max_iter is None else {**IPOPT_OPTIONS, "ipopt.max_iter": max_iter}
    nlp = ca.nlpsol("loops", "ipopt", {"x": z, "p": wbs, "f": -z[1], "g": ca.vertcat(*eq, *ineq)}, options)
    return _Solver(problem, nlp, len(eq), len(ineq))


@functools.lru_cache(maxsize=16)
def _flutter_solver(problem: LoopProblem, bench: _Bench, objective: str) -> _Solver:
    """The NLP with the flutter requirement: x = (z, V_f), the loop constraints and, last, the
    least damping ratio on the speed grid from 0 to V_f (:mod:`aselin.synthesis.flutter_constraint`);
    ``objective`` "ki" (the plain design's, V_f fixed by its bounds) or "speed" (the largest V_f)."""
    z, wbs, eq, ineq = _expressions(problem)
    loops = ca.Function("loop_constraints", [z, wbs], [ca.vertcat(*eq, *ineq)])
    damping = flutter_constraint(bench.design)
    x = ca.MX.sym("x", 6)
    p = ca.MX.sym("w_bs")
    g = ca.vertcat(loops(x[:5], p), damping(ca.vertcat(x[:3], x[5])))
    f = -x[1] if objective == "ki" else -x[5] / 100.0
    # The damping callback has exact first derivatives only: the Hessian by L-BFGS.
    options = {**IPOPT_OPTIONS, "ipopt.hessian_approximation": "limited-memory", "ipopt.max_iter": 300}
    nlp = ca.nlpsol(f"loops_flutter_{objective}", "ipopt", {"x": x, "p": p, "f": f, "g": g}, options)
    return _Solver(problem, nlp, len(eq), len(ineq) + GRID_POINTS, damping)


@contextlib.contextmanager
def _interrupt_afterwards():
    """Ctrl-C during an IPOPT solve: let the solve finish, then deliver it to the handler that was
    there before (Python's raises KeyboardInterrupt; the console script's also remembers it). CasADi
    would catch it, stop the solve and report a failure, which reads as an infeasible target."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda number, _frame: caught.append(number))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        if callable(previous):
            previous(signal.SIGINT, None)
        raise KeyboardInterrupt


def _solve(
    problem: LoopProblem,
    ema: Ema,
    load_inertia: float,
    speed_bandwidth_hz: float,
    starts: list | None = None,
    *,
    max_iter: int | None = None,
) -> tuple[np.ndarray, str, int, bool]:
    """The NLP from each first guess in turn (``starts``, default :meth:`LoopProblem.starts`; each
    at most ``max_iter`` iterations, default IPOPT_OPTIONS'): the first success, or the last failure."""
    solver = _solver(problem, max_iter)
    wbs = 2 * np.pi * speed_bandwidth_hz
    wbp = 2 * np.pi * problem.targets.position_bandwidth_hz
    lbg = np.zeros(solver.n_eq + solver.n_ineq)
    ubg = np.concatenate([np.zeros(solver.n_eq), np.full(solver.n_ineq, np.inf)])
    # Crossovers kept near their bandwidths so that each is the loop's gain crossover.
    lbx = np.array([-np.inf, -np.inf, -np.inf, np.log(0.3 * wbs), np.log(0.3 * wbp)])
    ubx = np.array([np.inf, np.inf, np.inf, np.log(1.5 * wbs), np.log(1.5 * wbp)])
    iterations = 0
    for x0 in problem.starts(ema, load_inertia, wbs) if starts is None else starts:
        with _interrupt_afterwards():
            sol = solver.nlp(x0=x0, p=wbs, lbg=lbg, ubg=ubg, lbx=lbx, ubx=ubx)
        stats = solver.nlp.stats()
        iterations += int(stats["iter_count"])
        if stats["success"]:
            break
    return np.array(sol["x"]).ravel(), str(stats["return_status"]), iterations, bool(stats["success"])


def _best_speed_bandwidth(problem: LoopProblem, ema: Ema, load_inertia: float) -> float | None:
    """Largest speed-loop bandwidth [Hz] the other targets allow, by bisection in log f between
    a feasible bandwidth and the infeasible target (None if none above the position loop's).

    Each probe starts first from the last feasible design, its speed loop scaled to the probe's
    bandwidth (K_p by the ratio, K_i by its square, the crossover by the ratio), then from the
    first of the rigid-body guesses: two starts instead of all six make an infeasible probe (each
    start run to IPOPT's verdict) about 3 times cheaper; each start is given PROBE_ITERATIONS (a
    feasible probe converges in 13-30 from the scaled design, an infeasible one runs to the cap).
    A feasible probe that both miss lowers the estimate. The answer is then solved again as the
    design itself is (every first guess), and lowered by 2 % steps until that succeeds (ten at
    most, then the first bandwidth): a target set to it is met."""
    first, high = 1.5 * problem.targets.position_bandwidth_hz, problem.targets.speed_bandwidth_hz
    if first >= high:
        return None
    z, _, _, ok = _solve(problem, ema, load_inertia, first)
    if not ok:
        return None
    low = first
    for _ in range(7):  # 2 % on the bandwidth for a factor-of-ten bracket
        mid = float(np.sqrt(low * high))
        r = np.log(mid / low)
        starts = [z + np.array([r, 2 * r, 0.0, r, 0.0]), problem.starts(ema, load_inertia, 2 * np.pi * mid)[0]]
        found, _, _, ok = _solve(problem, ema, load_inertia, mid, starts=starts, max_iter=PROBE_ITERATIONS)
        low, high, z = (mid, high, found) if ok else (low, mid, z)
    for _ in range(10):  # at most 20 % lower; else the first, which every first guess met
        if low <= first:
            return first
        if _solve(problem, ema, load_inertia, low)[3]:
            return low
        low /= 1.02
    return first


def _rounded_down(x: float, step: float) -> float:
    """``x`` rounded down to a multiple of ``step`` (a best achievable value quoted to the user
    stays achievable)."""
    k = math.floor(x / step * (1 + 1e-12))  # 32.04 / 0.1 is 320.39999...

    def multiple(k: int) -> float:  # to 12 digits: 3 * 0.1 is 0.30000000000000004
        return float(f"{k * step:.12g}")

    return multiple(k) if multiple(k) <= x else multiple(k - 1)


def _three_digits(x: float) -> float:
    """``x`` > 0 rounded down to 3 significant digits."""
    return _rounded_down(x, 10.0 ** (math.floor(math.log10(x)) - 2))


@dataclass(frozen=True)
class _Bench:
    """What the loop design reads of a design: its EMA and the surface inertia it drives and, with
    a flutter requirement (or for the fastest loops), the EMA-on-wing model. ``key`` is the hash of
    all of it as numbers (the EMA's tables by value, the wing model's A(V) coefficients) with
    aselin's version: design variants that differ elsewhere (a gap, a damper, the report's
    sections) share one design of the loops, and any change to what the loops read, a design key
    added later included, makes another."""

    ema: Ema
    load_inertia: float  # [kg m^2]
    design: Design = field(compare=False, hash=False)  # the design it was read from
    key: str = ""  # sha256 of what the loop design reads (the class docstring)
    start: tuple[float, ...] | None = None  # the fastest loops' warm start (fastest_loops)


def _bench(design: Design, fastest: bool = False, start: np.ndarray | None = None) -> _Bench:
    """The bench of ``design``'s loop design (``fastest``: for :func:`fastest_loops`, which always
    reads the EMA-on-wing model; ``start``: its NLP's first guess, part of the key, so that a design
    reached from a warm start is never passed off as one from the cold start)."""
    targets = design.ema.targets
    wing = fastest or (targets is not None and targets.min_flutter_speed is not None)
    load = surface_inertia(design)
    first = None if start is None else [float(v) for v in start]
    digest = hashlib.sha256(f"{__version__}|{_code_digest()}|{design.ema!r}|{load!r}|{fastest}|{first}".encode())
    if wing:
        model = structure_airspeed_model(design, hinge_spring=False, rate_output=True)
        for array in (model.a, model.b, model.c):
            digest.update(np.ascontiguousarray(array, dtype=float).tobytes())
    return _Bench(design.ema, load, design, digest.hexdigest(), None if start is None else tuple(first))


@functools.cache
def _code_digest() -> str:
    """sha256 of aselin's own source: a design stored by other code (a development checkout
    between commits of one version) is not reused."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


# --- memoised designs: in the process, and on disk under the user's cache directory --------

MEMORY_SIZE = 64  # loop designs kept in the process
CACHE_ENV = "ASELIN_CACHE_DIR"  # where the designs are kept on disk (default: the user's cache directory)
_memory: dict[str, LoopDesign] = {}


def set_disk_cache(enabled: bool) -> None:
    """Read and write designed gains on disk (True, the default) or not (the console script's
    ``--no-cache``), in this process and those it starts (the report's and a study's workers: the
    switch is the environment variable ``ASELIN_NO_CACHE``). The process's own memo is kept either way."""
    os.environ[NO_CACHE_ENV] = "0" if enabled else "1"


def _disk_enabled() -> bool:
    return os.environ.get(NO_CACHE_ENV, "0") != "1"


def cache_directory() -> Path:
    """Where designed gains are kept: ``$ASELIN_CACHE_DIR`` (an absolute path; ``~`` expanded),
    else the user's cache directory. A relative one is refused: it would put a cache folder
    wherever the command happens to run (a stray space or ``~`` in a shell's quotes made one)."""
    root = os.environ.get(CACHE_ENV)
    if root:
        path = Path(root).expanduser()
        if not path.is_absolute():
            raise InputError(CACHE_ENV, f"got {root!r}, expected an absolute path to a folder (or unset it)")
        return path
    import platformdirs

    return Path(platformdirs.user_cache_dir("aselin")) / "loop-gains"


RECORD_BYTES = 4096  # a stored outcome is about 200 bytes: a larger file is no record (and is not read whole)
RECORD_TOLERANCE = 1e-4  # IPOPT's default constr_viol_tol: a stored solution meets the NLP's constraints to this


def _stored(key: str) -> dict | None:
    """The NLP's outcome stored for ``key``, or None (none, unreadable, too large, or not of the
    layout :func:`_outcome` writes: five finite floats z, a finite flutter speed or null)."""
    try:
        with open(cache_directory() / f"{key}.json", "rb") as f:
            text = f.read(RECORD_BYTES + 1)
        record = json.loads(text) if len(text) <= RECORD_BYTES else None
    except (OSError, ValueError):
        return None
    fields = {"z": list, "flutter": (float, type(None)), "status": str, "iterations": int}
    if not isinstance(record, dict) or not all(isinstance(record.get(k), t) for k, t in fields.items()):
        return None
    z, flutter = record["z"], record["flutter"]
    ok = len(z) == 5 and all(isinstance(v, float) and math.isfinite(v) for v in z)
    ok = ok and (flutter is None or math.isfinite(flutter)) and not isinstance(record["iterations"], bool)
    return record if ok else None


def _trusted(bench: _Bench, record: dict, fastest: bool) -> bool:
    """Whether a stored outcome is one the NLP could have returned on ``bench``: gains inside
    :class:`~aselin.design.EmaGains`' range, the crossovers inside the NLP's bounds, every loop
    constraint met at z (to RECORD_TOLERANCE) and, with a flutter requirement or for the fastest
    loops, every mode damped as asked up to the flutter speed it holds (the plain design's, up to
    the requirement, as :func:`_meets` found it). A record edited by hand or corrupted fails, and
    the gains are designed again: never gains that miss the targets."""
    t = bench.ema.targets
    z, flutter = np.array(record["z"]), record["flutter"]
    try:
        with np.errstate(over="ignore"):  # e^800: inf, which EmaGains refuses
            EmaGains(*(float(g) for g in np.exp(z[:3])))
    except InputError:
        return False
    problem = LoopProblem(
        bench_plant(bench.ema, bench.load_inertia), bench.ema.reduction, t, bench.ema.transmission_stiffness
    )
    wbs, wbp = 2 * np.pi * t.speed_bandwidth_hz, 2 * np.pi * t.position_bandwidth_hz
    slack = np.log1p(RECORD_TOLERANCE)
    if not all(np.log(0.3 * w) - slack <= x <= np.log(1.5 * w) + slack for x, w in zip(z[3:], (wbs, wbp), strict=True)):
        return False
    with np.errstate(all="ignore"):
        eq, ineq = problem.constraints(z, wbs, NumpyOps)
    if not (
        np.all(np.abs(np.array(eq, dtype=float)) <= RECORD_TOLERANCE)
        and np.all(np.array(ineq, dtype=float) >= -RECORD_TOLERANCE)
    ):
        return False
    required = None if fastest else t.min_flutter_speed
    if flutter is None:
        return not fastest and (required is None or _meets(bench.design, z, required, t.min_damping))
    if (not fastest and required is None) or not 1.0 <= flutter <= SPEED_OF_SOUND or flutter < (required or 0.0):
        return False
    zeta = damping_on_grid(bench.design, np.append(z[:3], flutter), derivatives=False).zeta
    return bool(np.all(zeta >= t.min_damping * (1 + REQUIREMENT_MARGIN) - RECORD_TOLERANCE))


def _store(key: str, record: dict) -> None:
    """Write ``record`` atomically (a reader never sees half a file); a cache that cannot be
    written is no error, only slower."""
    folder = cache_directory()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile("w", dir=folder, suffix=".tmp", delete=False) as f:
            json.dump(record, f)
        os.replace(f.name, folder / f"{key}.json")
    except OSError:
        with contextlib.suppress(OSError, UnboundLocalError):
            os.unlink(f.name)


def _memoised(bench: _Bench, fastest: bool, cache: bool) -> LoopDesign:
    """:func:`_design`, remembered by ``bench.key``: in the process always, on disk with ``cache``."""
    cache = check_flag("cache", cache)
    found = _memory.get(bench.key)
    if found is not None:
        return found
    disk = cache and _disk_enabled() and bench.ema.targets is not None
    record = _stored(bench.key) if disk else None
    loops = None
    if record is not None and _trusted(bench, record, fastest):
        with contextlib.suppress(DesignError):  # loops the record's gains make unmeasurable: no record
            loops = _from_record(bench, record)
    if loops is None:
        loops, record = _design(bench, fastest)
        if disk and record is not None:
            _store(bench.key, record)
    if len(_memory) >= MEMORY_SIZE:
        _memory.pop(next(iter(_memory)))
    _memory[bench.key] = loops
    return loops


def _from_record(bench: _Bench, record: dict) -> LoopDesign:
    """The loop design of a stored NLP outcome, every figure measured again (python-control)."""
    ema = bench.ema
    z = np.array(record["z"])
    problem = LoopProblem(bench_plant(ema, bench.load_inertia), ema.reduction, ema.targets, ema.transmission_stiffness)
    flutter = record["flutter"]
    return _verified(bench, problem, z, flutter, status=record["status"], iterations=record["iterations"])


def _design(bench: _Bench, fastest: bool = False) -> tuple[LoopDesign, dict | None]:
    """The loop design on ``bench``: the plain NLP, then the flutter requirement if any; with
    ``fastest``, the gains of the largest flutter speed instead (the bench keyed on its wing).
    Also the NLP's outcome as a record to store (None for given gains)."""
    ema, load_inertia = bench.ema, bench.load_inertia
    targets = ema.targets
    if targets is None:
        gains = ema.gains
        models = loop_models(bench.design, gains)
        return LoopDesign(gains, None, measure(models), None, "given", 0, models=models), None
    plant = bench_plant(ema, load_inertia)
    problem = LoopProblem(plant, ema.reduction, targets, ema.transmission_stiffness)
    if fastest and bench.start is not None:  # warm: straight to the flutter NLP, from the neighbour's solution
        x, status, iterations, found = _solve_flutter(problem, bench, np.array(bench.start), None)
        if found:
            return _outcome(bench, problem, x[:5], float(x[5]), status=status, iterations=iterations)
    z, status, iterations, ok = _solve(problem, ema, load_inertia, targets.speed_bandwidth_hz)
    if not ok:
        best = _best_speed_bandwidth(problem, ema, load_inertia)
        if best is None or best < targets.speed_bandwidth_hz:
            achievable = "none above the position loop's" if best is None else f"about {_three_digits(best):.3g} Hz"
            raise DesignError(
                "ema.targets.speed_bandwidth_hz",
                f"got {targets.speed_bandwidth_hz}, cannot be met with phase margin >= {targets.phase_margin_deg} deg "
                f"and sensitivity peak <= {targets.max_sensitivity}: the best achievable is {achievable}",
            )
        raise DesignError(
            "ema.targets.position_bandwidth_hz",
            f"got {targets.position_bandwidth_hz}, cannot be met with the speed loop at "
            f"{targets.speed_bandwidth_hz} Hz and phase margin >= {targets.phase_margin_deg} deg (IPOPT: {status})",
        )
    flutter = None
    if fastest:
        x, status, more, found = _fastest(problem, bench, z)
        if not found:
            raise DesignError("ema.targets", f"no largest flutter speed found for these targets (IPOPT: {status})")
        z, flutter = x[:5], float(x[5])
        iterations += more
    elif targets.min_flutter_speed is not None:
        z, flutter, status, more = _flutter_design(problem, bench, z)
        iterations += more
    return _outcome(bench, problem, z, flutter, status=status, iterations=iterations)


def _outcome(
    bench: _Bench, problem: LoopProblem, z: np.ndarray, flutter: float | None, *, status: str, iterations: int
) -> tuple[LoopDesign, dict]:
    """The verified design of the NLP's solution, and the record that stores it."""
    record = {"z": [float(v) for v in z[:5]], "flutter": flutter, "status": status, "iterations": iterations}
    return _verified(bench, problem, z[:5], flutter, status=status, iterations=iterations), record


def _verified(
    bench: _Bench, problem: LoopProblem, z: np.ndarray, flutter: float | None, *, status: str, iterations: int
) -> LoopDesign:
    """The gains of the NLP's solution ``z``, every figure measured on python-control models."""
    kp, ki, kpp = np.exp(z[:3])
    gains = EmaGains(speed_kp=float(kp), speed_ki=float(ki), position_kp=float(kpp))
    models = loop_models(bench.design, gains)
    achieved = measure(models, designed=True)
    predicted = dataclasses.replace(_predicted(problem, z), flutter_speed=flutter)
    solution = (*map(float, z[:5]), *(() if flutter is None else (float(flutter),)))
    return LoopDesign(gains, bench.ema.targets, achieved, predicted, status, iterations, solution, models)


def _grid_flutter_speed(design: Design, z: np.ndarray, min_damping: float = 0.0) -> float:
    """The lowest speed [m/s] of a 1 m/s grid up to 340 m/s at which the gains' least damping
    ratio falls below ``min_damping`` (340 if none): a first guess for the NLP."""
    grid = damping_on_grid(design, np.append(z[:3], SPEED_OF_SOUND), points=int(SPEED_OF_SOUND) + 1, derivatives=False)
    below = np.flatnonzero(grid.zeta < min_damping)
    return float(grid.speeds[below[0]]) if below.size else SPEED_OF_SOUND


REQUIREMENT_MARGIN = 1e-3  # the flutter requirement is solved this much above min_flutter_speed (and min_damping)
GAIN_FLOOR = 1e-8  # each gain's lower bound in the flutter NLP (and 1/GAIN_FLOOR its upper): inside EmaGains' range
GAIN_BOUNDS = (np.log(GAIN_FLOOR), -np.log(GAIN_FLOOR))  # of log Kp, log Ki, log Kpp


def _meets(design: Design, z: np.ndarray, speed: float, min_damping: float) -> bool:
    """The gains of ``z`` keep every mode damped >= ``min_damping`` at 401 speeds from 0 to
    ``speed`` [m/s], both with the requirement's margin (0.25 % of ``speed`` apart: a flutter speed
    just short of the requirement is not passed over)."""
    top = speed * (1 + REQUIREMENT_MARGIN)
    grid = damping_on_grid(design, np.append(z[:3], top), points=401, derivatives=False)
    return bool(np.all(grid.zeta >= min_damping * (1 + REQUIREMENT_MARGIN)))


def _solve_flutter(
    problem: LoopProblem, bench: _Bench, x0: np.ndarray, speed: float | None
) -> tuple[np.ndarray, str, int, bool]:
    """The flutter-constrained NLP from x0 = (z, V_f): with ``speed`` [m/s], the plain
    objective with V_f = speed; without, the largest V_f."""
    t = problem.targets
    solver = _flutter_solver(problem, bench, "ki" if speed is not None else "speed")
    wbs = 2 * np.pi * t.speed_bandwidth_hz
    wbp = 2 * np.pi * t.position_bandwidth_hz
    damping = t.min_damping * (1 + REQUIREMENT_MARGIN)  # as the speed: so that the sweep finds it met, not 1e-9 short
    lbg = np.concatenate([np.zeros(solver.n_eq + solver.n_ineq - GRID_POINTS), np.full(GRID_POINTS, damping)])
    ubg = np.concatenate([np.zeros(solver.n_eq), np.full(solver.n_ineq, np.inf)])
    top = (speed, speed) if speed is not None else (1.0, SPEED_OF_SOUND)
    low, high = GAIN_BOUNDS
    lbx = np.array([low, low, low, np.log(0.3 * wbs), np.log(0.3 * wbp), top[0]])
    ubx = np.array([high, high, high, np.log(1.5 * wbs), np.log(1.5 * wbp), top[1]])
    x0 = np.clip(np.asarray(x0, dtype=float), lbx, ubx)
    with _interrupt_afterwards():
        sol = solver.nlp(x0=x0, p=wbs, lbg=lbg, ubg=ubg, lbx=lbx, ubx=ubx)
    stats = solver.nlp.stats()
    return np.array(sol["x"]).ravel(), str(stats["return_status"]), int(stats["iter_count"]), bool(stats["success"])


def _fastest(problem: LoopProblem, bench: _Bench, z: np.ndarray) -> tuple[np.ndarray, str, int, bool]:
    """The largest flutter speed the targets allow: the NLP from the plain solution ``z``, at just
    under the speed at which its own least damping ratio falls below the requirement's."""
    guess = _grid_flutter_speed(bench.design, z, problem.targets.min_damping)
    return _solve_flutter(problem, bench, np.append(z, 0.98 * guess), None)


def _flutter_design(problem: LoopProblem, bench: _Bench, z: np.ndarray) -> tuple[np.ndarray, float | None, str, int]:
    """The plain solution ``z`` made to meet the flutter requirement: (z, V_f the NLP held, status,
    iterations). The plain design when it meets it already (V_f None); else the largest flutter speed the other targets
    allow is found first (infeasible: it is in the error), and the plain objective is then solved
    with the requirement, started there."""
    t = problem.targets
    required = t.min_flutter_speed
    if _meets(bench.design, z, required, t.min_damping):
        return z, None, "plain design meets the flutter requirement", 0
    best, status, iterations, found = _fastest(problem, bench, z)
    if not found or best[5] < required:
        damped = f", every mode damped >= {t.min_damping}" if t.min_damping > 0 else ""
        best_text = (
            f"the best flutter speed achievable is about {_rounded_down(best[5], 0.1):.1f} m/s"
            if found
            else f"no gains were found that meet them with every mode so damped (IPOPT: {status})"
        )
        raise DesignError(
            "ema.targets.min_flutter_speed",
            f"got {required}, cannot be met{damped} with the other targets held (speed loop {t.speed_bandwidth_hz} "
            f"Hz, position loop {t.position_bandwidth_hz} Hz, phase margin >= {t.phase_margin_deg} deg, sensitivity "
            f"peak <= {t.max_sensitivity}, passive above {t.passive_above_hz} Hz): {best_text}",
        )
    # Solved 0.1 % above the requirement (within what the fastest design allows), so that the
    # sweep between the grid's speeds finds the flutter speed at or above it, not 1e-7 below.
    target = min(required * (1 + REQUIREMENT_MARGIN), float(best[5]))
    x, status, more, ok = _solve_flutter(problem, bench, np.append(best[:5], target), target)
    if not ok:  # the fastest design meets the requirement: keep it rather than fail
        return best[:5], float(best[5]), f"{status}; the fastest design kept", iterations + more
    return x[:5], target, status, iterations + more


def _predicted(problem: LoopProblem, z: np.ndarray) -> LoopFigures:
    """The figures at the NLP's solution, read off its own expressions."""
    kp, ki, kpp, wcs, wcp = np.exp(z)
    t = problem.targets
    at_cs = loops_at(problem.plant, problem.n, (kp, ki, kpp), wcs)
    at_cp = loops_at(problem.plant, problem.n, (kp, ki, kpp), wcp)
    sens = [1.0 / np.sqrt((1.0 + loops_at(problem.plant, problem.n, (kp, ki, kpp), w).speed_open).abs2()) for w in GRID]
    return LoopFigures(
        speed_bandwidth_hz=t.speed_bandwidth_hz,
        position_bandwidth_hz=t.position_bandwidth_hz,
        speed_phase_margin_deg=float(np.degrees(np.arccos(-at_cs.speed_open.re))),
        position_phase_margin_deg=float(np.degrees(np.arccos(-at_cp.position_open.re))),
        closed_loop_min_damping=float("nan"),
        speed_max_sensitivity=float(max(sens)),
    )


def designed_loops(
    design: Design, *, fastest: bool = False, cache: bool = True, start: LoopDesign | None = None
) -> LoopDesign:
    """The EMA's gains, designed from ``[ema.targets]`` (or given in ``[ema.gains]``) and verified
    on python-control models, without the EMA-on-wing flutter sweep: what the assembly stage
    (:func:`aselin.assembly.assemble`) builds the EMA's drive with. ``fastest``: the gains
    of the largest flutter speed instead (:func:`fastest_loops`, ``start`` its warm start).
    ``cache``: reuse a design stored on disk (and store this one)."""
    design = _checked(design)
    if fastest and design.ema.targets is None:
        raise missing_table(design, "ema.targets", "the gains are given, not designed")
    return _memoised(_bench(design, fastest, _warm_start(design, start) if fastest else None), fastest, cache)


def _warm_start(design: Design, start: LoopDesign | None) -> np.ndarray | None:
    """The fastest loops' first guess from a neighbour's (``start``, designed for another position
    bandwidth): its solution with the position loop's gain and crossover scaled by the bandwidths'
    ratio (the rigid-body loop: K_pp and the crossover both go as the bandwidth)."""
    if start is None:
        return None
    if not isinstance(start, LoopDesign) or start.solution is None or len(start.solution) != 6:
        raise InputError("start", "expected the LoopDesign of another fastest_loops, whose solution holds V_f")
    x = np.array(start.solution)
    ratio = np.log(design.ema.targets.position_bandwidth_hz / start.targets.position_bandwidth_hz)
    x[[2, 4]] += ratio
    return x


def with_given_gains(design: Design, gains: EmaGains) -> Design:
    """``design`` with its EMA's ``gains`` given (``[ema.gains]``) instead of designed."""
    return dataclasses.replace(design, ema=dataclasses.replace(design.ema, targets=None, gains=gains))


def _checked(design: Design) -> Design:
    check_design(design)
    if design.ema is None:
        raise missing_table(design, "ema", "the design has no EMA")
    return design
