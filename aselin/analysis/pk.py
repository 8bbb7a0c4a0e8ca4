"""The p-k method: Theodorsen's forces with C(k) evaluated at each root's own reduced frequency,
iterated to agreement (``aselin flutter --method pk``, the frequency-domain check of the lag states).

With C(k) frozen at a value C, Theodorsen's model has no lag states and its state matrix is affine
in C: A(V, C) = P(V) + C Q(V), P the model at C = 0 and P + Q the model at C = 1 (the circulatory
force is linear in C and never touches the inertia). At each airspeed V each root p = sigma + i
omega is iterated: k = |omega| b / V, C = C(k), p <- the eigenvalue of A(V, C) nearest p, until it
stops moving; each speed starts from the roots of the one before. With the exact C(k) (Hankel
functions) this is the classical p-k method (Hassig, J. Aircraft 8, 1971); with the lag states' own
approximation of C(k) it solves the same aerodynamics as the state-space sweep another way, so the
two must agree to the iteration's tolerance wherever the roots are lightly damped (the p-k method
puts C at the real frequency, the state-space model at the complex root: the two differ by the
damping's effect on C, a second-order quantity at a crossing).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from aselin.analysis.flutter import flutter, speed_grid
from aselin.analysis.static import reversal_speed
from aselin.analysis.sweep import (
    RTOL,
    TRACKING_POINTS,
    Crossing,
    FlutterResult,
    UnmatchedCrossing,
    _validated_speeds,
    sweep_model,
)
from aselin.assembly import AseSystem, assemble
from aselin.design import Design, DesignError, check_design, hinge_kind
from aselin.errors import InputError
from aselin.models.airspeed import AirspeedModel
from aselin.models.roots import neutral_band
from aselin.models.theodorsen import theodorsen_function

__all__ = ["pk", "pk_sweep"]

TOLERANCE = 1e-11  # change of a root, relative to the matrix's spectral radius, at which its iteration stops
MAX_ITERATIONS = 200
HEAVILY_DAMPED = 0.3  # damping ratio above which a root's p-k iteration may be left unconverged
REAL_ROOT = 1e-10  # |Im p| / rho(A) below which a root is real (round-off of a complex-held matrix)
# |Re p| / |p| at most, of the root where a crossing is found: a sign change whose root is further
# from the axis is a jump between modes (the baseline's crossings, root-found to 1e-12 in speed: 2e-16 to 5e-14)
ON_AXIS = 1e-6
# A p-k crossing and a state-space one are the same when of the same kind and within 10 % in speed
# and in frequency: the two methods differ by the damping's effect on C(k) (the published sections:
# 0.2 to 0.7 % in speed; strip wings of the literature family: up to 4.3 % in speed, 5 % in frequency)
SAME_CROSSING = 0.1

LiftDeficiency = Callable[[ArrayLike], np.ndarray]


class _Pk:
    """The p-k iteration of one design at any airspeed."""

    def __init__(self, system: AseSystem, lift_deficiency: LiftDeficiency) -> None:
        # The model with C(k) frozen at 0 and at 1.
        self.p, one = system.variant(lift_deficiency=0.0), system.variant(lift_deficiency=1.0)
        self.q = AirspeedModel(
            a=one.a - self.p.a, b=one.b - self.p.b, c=one.c, d=one.d, states=one.states, inputs=one.inputs,
            outputs=one.outputs, state_groups=one.state_groups, energy_weights=one.energy_weights,
        )  # fmt: skip
        self.steady = one
        self.b = system.semichord
        self.lift_deficiency = lift_deficiency

    def matrices(self, speed: float, c: np.ndarray) -> np.ndarray:
        """A(V, C) for each C of ``c``: shape (len(c), n, n)."""
        return self.p.state_matrix(speed)[None] + c[:, None, None] * self.q.state_matrix(speed)[None]

    def _evaluate(self, speed: float, omega: np.ndarray, near: np.ndarray) -> tuple[np.ndarray, float]:
        """The eigenvalue of A(V, C(omega b / V)) nearest ``near`` for each mode, and rho(A)."""
        c = np.asarray(self.lift_deficiency(omega * self.b / speed), dtype=complex)
        return _nearest(np.linalg.eigvals(self.matrices(speed, c)), near)

    def roots(self, speed: float, guesses: np.ndarray, omega: np.ndarray | None = None) -> tuple[np.ndarray, float]:
        """Each guess's converged root at ``speed`` [m/s], and the spectral radius of A there;
        ``omega``: each root's first frequency [rad/s] (default: its guess's).

        The agreement omega = Im p(omega) is solved by the secant method on omega (a plain fixed-point
        iteration crawls for heavily damped roots of low frequency)."""
        p = np.array(guesses, dtype=complex)
        if speed == 0:  # no circulation at rest: C does not matter
            return self._at_rest(p)
        omega0 = np.abs(p.imag) if omega is None else np.asarray(omega, dtype=float)
        p, radius = self._evaluate(speed, omega0, p)
        residual0 = np.abs(p.imag) - omega0
        omega = np.abs(p.imag)
        for _ in range(MAX_ITERATIONS):
            p, radius = self._evaluate(speed, omega, p)
            residual = np.abs(p.imag) - omega
            if np.all(np.abs(residual) <= TOLERANCE * radius):
                return p, radius
            slope = residual - residual0
            step = np.where(slope != 0, residual * (omega - omega0) / np.where(slope != 0, slope, 1.0), -residual)
            omega0, residual0 = omega, residual
            omega = np.maximum(omega - step, 0.0)
        # A heavily damped root may have no p-k solution at all (omega = Im p has none, or the
        # iteration cycles): the method is not meant for it and no crossing can be near it.
        open_ = np.abs(residual) > TOLERANCE * radius
        zeta = -p.real / np.maximum(np.abs(p), np.finfo(float).tiny)
        if np.all(zeta[open_] > HEAVILY_DAMPED):
            return p, radius
        raise DesignError(
            "sweep",
            f"the p-k iteration did not converge at {speed:g} m/s, expected a root with ω = Im p there: a lower "
            "sweep.v_max, or --method state-space",
        )

    def _at_rest(self, near: np.ndarray) -> tuple[np.ndarray, float]:
        lam = np.linalg.eigvals(self.p.state_matrix(0.0))
        return _nearest(np.broadcast_to(lam, (near.size, lam.size)), near)

    def start(self, speed: float) -> np.ndarray:
        """The modes at the first speed: the steady model's roots in the upper half-plane or real."""
        lam = _real_axis(np.linalg.eigvals(self.steady.state_matrix(speed)))
        lam = lam[lam.imag >= 0]
        return lam[np.argsort(lam.imag, kind="stable")]


def _real_axis(lam: np.ndarray) -> np.ndarray:
    """Roots whose imaginary part is round-off (a real root of a matrix held as complex) put on
    the real axis."""
    scale = np.abs(lam).max(axis=-1, keepdims=True)
    return np.where(np.abs(lam.imag) <= REAL_ROOT * scale, lam.real + 0j, lam)


def _nearest(lam: np.ndarray, near: np.ndarray) -> tuple[np.ndarray, float]:
    """For each mode j, the root of its own matrix ``lam[j]`` nearest its estimate ``near[j]``, in
    its estimate's half-plane (a mode below the axis is the conjugate partner of a pair that two
    real roots formed: its roots are the conjugates, those of A(V, conj C)); and the largest
    |lambda|. Two modes never settle on one root: where two real roots merge into a pair, the
    second takes the conjugate; elsewhere the later mode takes its next-nearest root."""
    lam = _real_axis(lam)
    radius = float(np.abs(lam).max())
    lower = near.imag < 0
    candidates = np.where(lower[:, None], np.conj(lam), lam)
    wrong_half = np.where(lower[:, None], candidates.imag > 0, candidates.imag < 0)
    distance = np.where(wrong_half, np.inf, np.abs(candidates - near[:, None]))
    order = np.argsort(distance, axis=1)
    chosen = candidates[np.arange(near.size), order[:, 0]]
    tie = REAL_ROOT * max(radius, np.finfo(float).tiny)
    for j in range(1, near.size):
        for rank in range(order.shape[1]):
            value = candidates[j, order[j, rank]]
            taken = [i for i in range(j) if abs(chosen[i] - value) <= 1e3 * tie]
            if not taken:
                chosen[j] = value
                break
            if value.imag != 0 and near[j].imag == 0:  # two real roots merged into a pair
                chosen[j] = np.conj(value)
                break
    return chosen, radius


def _theodorsen_only(design: Design) -> None:
    if design.aero.model != "theodorsen":
        raise DesignError(
            "aero.model",
            f"got '{design.aero.model}', expected 'theodorsen': the p-k method solves Theodorsen's aerodynamics "
            "(set it with --set aero.model='\"theodorsen\"')",
        )


def pk(
    system: AseSystem,
    speeds: ArrayLike | None = None,
    *,
    lift_deficiency: LiftDeficiency = theodorsen_function,
    title: str | None = None,
) -> FlutterResult:
    """The p-k flutter sweep of an assembled system with Theodorsen's aerodynamics over ``speeds``
    [m/s] (default: its design's ``[sweep]`` grid): the same result (and JSON) as
    :func:`aselin.analysis.flutter.flutter`, each crossing root-found in airspeed.

    ``lift_deficiency`` is C(k) (default: the exact Theodorsen function); divergence is the
    steady model's (C(0) = 1), the same in both methods.

    Examples
    --------
    >>> import aselin
    >>> system = aselin.assemble(aselin.load_design("designs/conner.toml"))
    >>> f"{aselin.pk(system, [5.0, 10.0, 20.0, 30.0]).flutter_speed:.2f} m/s"
    '24.02 m/s'
    """
    if not isinstance(system, AseSystem):
        raise InputError("system", f"got {type(system).__name__}, expected an AseSystem (aselin.assemble)")
    design = system.design
    _theodorsen_only(design)
    v = _validated_speeds(speed_grid(design) if speeds is None else speeds)
    fine = np.union1d(v, np.linspace(v[0], v[-1], TRACKING_POINTS)) if v.size < TRACKING_POINTS else v
    pk = _Pk(system, lift_deficiency)
    guesses = pk.start(float(v[0]))
    rows, radii = [], []
    for k, speed in enumerate(fine):  # each root followed from the one before, on at least TRACKING_POINTS speeds
        omega = None
        if k >= 2:  # the frequencies extrapolated from the last two speeds: the secant starts nearer
            step = (speed - fine[k - 1]) / (fine[k - 1] - fine[k - 2])
            last, before = np.abs(rows[-1].imag), np.abs(rows[-2].imag)
            omega = np.maximum(last + step * (last - before), 0.0)
        guesses, radius = pk.roots(float(speed), guesses, omega)
        rows.append(guesses)
        radii.append(radius)
    lam, radii = np.array(rows), np.array(radii)
    unstable = lam.real > neutral_band(lam, radii[:, None])
    crossings = []
    for k, p in zip(*np.nonzero(unstable[1:] != unstable[:-1]), strict=True):
        if lam[k, p].imag == 0 or lam[k + 1, p].imag == 0:
            continue  # a real root through zero: divergence, from the steady model below
        speed, root = _locate(pk, float(fine[k]), float(fine[k + 1]), lam[k], p, radius=float(radii[k]))
        crossings.append(
            Crossing(speed, abs(root.imag) / (2 * np.pi), int(p), "onset" if unstable[k + 1, p] else "recovery")
        )
    crossings.sort(key=lambda c: c.speed)
    steady = sweep_model(pk.steady, fine)
    vectors = np.linalg.eig(pk.matrices(float(v[0]), np.ones(1))[0])
    labels = _labels(pk.steady, vectors, lam[0])
    state_space = flutter(system, v).crossings
    return FlutterResult(
        speed=v,
        eigenvalues=lam[np.searchsorted(fine, v)],
        n_modes=lam.shape[1],
        mode_labels=labels,
        crossings=tuple(crossings),
        divergence_speed=steady.divergence_speed,
        reversal_speed=reversal_speed(design),
        title=design.name if title is None else title,
        unstable_at_start=tuple(int(p) for p in np.flatnonzero(unstable[0])),
        unmatched_crossings=unmatched_crossings(tuple(crossings), state_space),
    )


def pk_sweep(
    design: Design,
    speeds: ArrayLike | None = None,
    *,
    actuator: str | None = None,
    lift_deficiency: LiftDeficiency = theodorsen_function,
    title: str | None = None,
) -> FlutterResult:
    """:func:`pk` of the design with ``actuator`` holding its surface (the design's by default),
    assembled: the same result (and JSON) as :func:`aselin.analysis.flutter.flutter_sweep`.

    Examples
    --------
    >>> import aselin
    >>> result = aselin.pk_sweep(aselin.load_design("designs/conner.toml"))
    >>> f"{result.flutter_speed:.2f} m/s at {result.flutter_frequency_hz:.2f} Hz"
    '24.02 m/s at 6.06 Hz'
    """
    check_design(design)
    hinge_kind(design, actuator)
    _theodorsen_only(design)  # before the assembly, which may design the EMA's gains
    return pk(assemble(design, actuator), speeds, lift_deficiency=lift_deficiency, title=title)


def unmatched_crossings(pk: tuple[Crossing, ...], state_space: tuple[Crossing, ...]) -> tuple[UnmatchedCrossing, ...]:
    """The crossings of either sweep with no counterpart in the other (same kind, within
    :data:`SAME_CROSSING` in speed and in frequency), each matched at most once, by speed."""

    def same(a: Crossing, b: Crossing) -> bool:
        return (
            a.kind == b.kind
            and abs(a.speed - b.speed) <= SAME_CROSSING * max(a.speed, b.speed)
            and abs(a.frequency_hz - b.frequency_hz) <= SAME_CROSSING * max(a.frequency_hz, b.frequency_hz)
        )

    left = list(state_space)
    lost = []
    for c in pk:
        match = min((s for s in left if same(c, s)), key=lambda s: abs(s.speed - c.speed), default=None)
        if match is None:
            lost.append(UnmatchedCrossing("pk", c.speed, c.frequency_hz, c.kind))
        else:
            left.remove(match)
    lost += [UnmatchedCrossing("state-space", s.speed, s.frequency_hz, s.kind) for s in left]
    return tuple(sorted(lost, key=lambda u: u.speed))


def _labels(model: AirspeedModel, eig: tuple[np.ndarray, np.ndarray], modes: np.ndarray) -> tuple[str, ...]:
    """Each mode's dominant coordinate group at the first speed."""
    lam, vec = eig
    columns = [int(np.argmin(np.abs(lam - p))) for p in modes]
    energy = model.group_energy(vec[:, columns])
    groups = list(energy)
    shares = np.array([energy[g] for g in groups])
    return tuple(groups[i] for i in shares.argmax(axis=0))


def _past_band(p: complex, radius: float) -> float:
    """How far the root ``p`` (of a matrix of spectral radius ``radius``) is right of the neutral
    band's edge: > 0 where the sweep flags it unstable."""
    return p.real - float(neutral_band(np.array(p), radius))


def _locate(pk: _Pk, v0: float, v1: float, start: np.ndarray, mode: int, *, radius: float) -> tuple[float, complex]:
    """The speed in [v0, v1] where the p-k root of ``mode`` (from its roots ``start`` at v0, of a
    matrix of spectral radius ``radius``) crosses the axis, or, where a root within the neutral
    band makes no sign change, leaves or enters the band (as the sweep's stability flags say);
    and the root there (on the axis to round-off). Where one step from v0 finds no such change
    (followed in one step the root is another mode's), the interval is halved; a change that is a
    jump to another mode's root, not a crossing, is refused (DesignError)."""

    def edge(speed: float) -> tuple[complex, float]:  # the root, and its real part past the band's edge
        lam, rho = pk.roots(speed, start) if speed > v0 else (start, radius)
        p = complex(lam[mode])
        return p, _past_band(p, rho)

    def on_axis(p: complex) -> bool:
        return abs(p.real) <= ON_AXIS * abs(p)

    speed = None
    # Re p through zero, as the state-space sweep finds it; else (a root within the band at an
    # end) through the band's edge; else no change over the step
    for change in (lambda s: edge(s)[0].real, lambda s: edge(s)[1]):
        try:
            speed = float(brentq(change, v0, v1, xtol=1e-12, rtol=RTOL))
            break
        except ValueError:
            continue
    if speed is not None and on_axis(found := edge(speed)[0]):
        return speed, found
    if v1 - v0 <= 1e-9 * max(v1, 1.0):
        raise DesignError(
            "sweep",
            f"the p-k root of mode {mode} jumps to another mode's near {v1:g} m/s instead of crossing the axis: "
            "a finer sweep (sweep.n), or --method state-space",
        )
    middle = 0.5 * (v0 + v1)
    left, rho = pk.roots(middle, start)
    if (edge(v0)[1] > 0) == (_past_band(complex(left[mode]), rho) > 0):
        return _locate(pk, middle, v1, left, mode, radius=rho)
    return _locate(pk, v0, middle, start, mode, radius=radius)
