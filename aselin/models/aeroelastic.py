"""Second-order aeroelastic models in state space, shared by the strip wing and the typical section.

    (A + rho A_a) q'' + (C_s + rho V B) q' + (E + rho V^2 C) q = rho V g w_gust + e_beta T_hinge + F_circ

A is the structural inertia, C_s the structural damping, E the stiffness; A_a, B and C the
aerodynamic mass, damping and stiffness. The thesis's quasi-steady strip model has A_a = 0 and no
F_circ. Theodorsen's model splits the aerodynamic force into its non-circulatory part (in A_a, B,
C) and its circulatory part, which acts through the lift-deficiency function on the downwash:

    F_circ = rho V b sum_g f_g C[Q_g],   Q_g = r_g . q' + V t_g . q,

one downwash Q_g per independent spanwise shape g (:class:`Circulation`). In the time domain C is
Wagner's indicial function in R.T. Jones' two-lag form, C[Q] = (1 - sum A_i) Q + sum A_i b_i (V/b)
z_i with z_i' = -b_i (V/b) z_i + Q: two lag states per shape (docs/reference.md), and the
gust's lift grows through Küssner's function the same way. Every term stays a polynomial of
degree two in V, so the model is an :class:`~aselin.models.airspeed.AirspeedModel` like the
quasi-steady one, with the lag states after the coordinates and their rates.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import control
import numpy as np

from aselin.models.airspeed import AirspeedModel
from aselin.models.theodorsen import KUSSNER_JONES, WAGNER_JONES

__all__ = ["LAG_GROUP", "AeroelasticMatrices", "Circulation", "airspeed_model", "state_space"]

LAG_GROUP = "aerodynamic lag"  # the state group of the lag states: their roots are never a flutter mode


@dataclass(frozen=True)
class Circulation:
    """Theodorsen's circulatory force on the generalised coordinates, one downwash per shape g."""

    semichord: float  # b [m]
    forces: np.ndarray  # (g, n): generalised force per (rho V b) and per unit effective downwash Q_g
    rates: np.ndarray  # (g, n): r_g, Q_g's terms in q'
    angles: np.ndarray  # (g, n): t_g, Q_g's terms in q, per V
    gust: np.ndarray  # (n,): generalised force per (rho V b) and per unit gust velocity (uniform gust)
    names: tuple[str, ...] = ()  # (g,): each downwash's name, for its lag states' (default: q, or the coordinates')

    def frozen(self, lift_deficiency: float) -> tuple[np.ndarray, np.ndarray]:
        """(B, C) of the circulatory force for a constant C(k) = ``lift_deficiency``, moved to the
        left-hand side: per rho V and per rho V^2."""
        scale = self.semichord * lift_deficiency
        return -scale * self.forces.T @ self.rates, -scale * self.forces.T @ self.angles


@dataclass(frozen=True)
class AeroelasticMatrices:
    """Second-order matrices per generalised coordinate (see the module docstring)."""

    coordinates: tuple[str, ...]
    mass: np.ndarray  # A: structural inertia
    stiffness: np.ndarray  # E: structural stiffness (the hinge spring included if asked)
    structural_damping: np.ndarray  # C_s
    aero_mass: np.ndarray  # A_a: multiplies rho (Theodorsen's apparent mass; zero quasi-steady)
    aero_damping: np.ndarray  # B: multiplies rho V
    aero_stiffness: np.ndarray  # C: multiplies rho V^2
    gust: np.ndarray  # g: generalised gust force per (rho V w_gust), lift at once
    lift: np.ndarray  # total steady lift per (1/2 rho V^2) and per unit coordinate [m^2/unit]
    rho: float  # air density [kg/m^3]
    has_control: bool  # the last coordinate is the control rotation beta
    circulation: Circulation | None = None  # Theodorsen's circulatory part, not in B and C
    outputs: tuple[str, ...] = ()  # the outputs' names (default: the coordinates')
    recovery: np.ndarray | None = None  # (m, n): the outputs per unit coordinate (default: the coordinates)

    @property
    def n(self) -> int:
        return len(self.coordinates)

    @property
    def output_names(self) -> tuple[str, ...]:
        return self.outputs or self.coordinates

    @property
    def output_matrix(self) -> np.ndarray:
        return np.eye(self.n) if self.recovery is None else self.recovery

    def frozen(self, lift_deficiency: float = 1.0) -> AeroelasticMatrices:
        """The circulatory part folded into B and C at a constant C(k) (1: the steady limit, for the
        static analyses; the p-k method's two ends 0 and 1). The quasi-steady model is returned
        as it is: it has no C(k)."""
        if self.circulation is None:
            return self
        damping, stiffness = self.circulation.frozen(lift_deficiency)
        return dataclasses.replace(
            self,
            aero_damping=self.aero_damping + damping,
            aero_stiffness=self.aero_stiffness + stiffness,
            circulation=None,
        )

    def total_mass(self) -> np.ndarray:
        """A + rho A_a [kg, kg m, kg m^2]."""
        return self.mass + self.rho * self.aero_mass

    def damping_matrix(self, speed: float) -> np.ndarray:
        """C_s + rho V B [N m s per unit coordinate]."""
        return self.structural_damping + self.rho * speed * self.aero_damping

    def stiffness_matrix(self, speed: float) -> np.ndarray:
        """E + rho V^2 C."""
        return self.stiffness + self.rho * speed**2 * self.aero_stiffness


def _state_names(m: AeroelasticMatrices, lags, gust_lags) -> list[str]:
    names = [*m.coordinates, *(f"{q}_dot" for q in m.coordinates)]
    if m.circulation is not None:
        groups = m.circulation.forces.shape[0]
        shapes = m.circulation.names or tuple(m.coordinates[g] if groups > 1 else "q" for g in range(groups))
        names += [f"wagner{i + 1}_{shapes[g]}" for i in range(len(lags)) for g in range(groups)]
        names += [f"kussner{i + 1}" for i in range(len(gust_lags))]
    return names


def _output_matrix(m: AeroelasticMatrices, n_states: int, rate_output: bool) -> np.ndarray:
    """The outputs' rows of C: the structure's recovery on the coordinates, then beta's rate."""
    c = np.zeros((m.output_matrix.shape[0], n_states))
    c[:, : m.n] = m.output_matrix
    if rate_output:
        c = np.vstack([c, np.eye(n_states)[2 * m.n - 1]])
    return c


def _io_names(m: AeroelasticMatrices, rate_output: bool) -> tuple[list[str], list[str]]:
    inputs = ["w_gust", "T_hinge"] if m.has_control else ["w_gust"]
    return inputs, list(m.output_names) + (["beta_dot"] if rate_output else [])


def state_space(m: AeroelasticMatrices, speed: float, *, rate_output: bool, name: str) -> control.StateSpace:
    """The model at airspeed ``speed`` [m/s] as a named ``StateSpace``: the quasi-steady model by its
    second-order form directly, Theodorsen's through its airspeed polynomial."""
    inputs, output_names = _io_names(m, rate_output)
    if m.circulation is not None:
        poly = airspeed_model(m, rate_output=rate_output, groups=tuple(m.coordinates))
        a, b = poly.state_matrix(speed), poly.input_matrix(speed)
        states = list(poly.states)
    else:
        n = m.n
        m_inv = np.linalg.inv(m.total_mass())
        a = np.block(
            [
                [np.zeros((n, n)), np.eye(n)],
                [-m_inv @ m.stiffness_matrix(speed), -m_inv @ m.damping_matrix(speed)],
            ]
        )
        forces = [m.rho * speed * m.gust] + ([np.eye(n)[:, -1]] if m.has_control else [])
        b = np.vstack([np.zeros((n, len(forces))), m_inv @ np.column_stack(forces)])
        states = _state_names(m, (), ())
    c = _output_matrix(m, a.shape[0], rate_output)
    d = np.zeros((c.shape[0], len(inputs)))
    return control.ss(a, b, c, d, inputs=inputs, outputs=output_names, states=states, name=name)


def airspeed_model(
    m: AeroelasticMatrices,
    *,
    rate_output: bool,
    groups: tuple[str, ...],
    lags: tuple[tuple[float, float], ...] = WAGNER_JONES,
    gust_lags: tuple[tuple[float, float], ...] = KUSSNER_JONES,
) -> AirspeedModel:
    """The coefficients of A(V) = A0 + V A1 + V^2 A2 and B(V): states q, q' and, with Theodorsen's
    circulation, its lag states (``lags`` for the motion, ``gust_lags`` for the gust, each
    (A_i, b_i) of 1 - sum A_i e^(-b_i s)). ``groups`` names each coordinate's mode group."""
    circulation = m.circulation
    direct = 1.0 - sum(amplitude for amplitude, _ in lags)
    f = m.frozen(direct)  # with Theodorsen: the non-circulatory force and C's direct part
    n = m.n
    shapes = 0 if circulation is None else circulation.forces.shape[0]
    n_lag = 0 if circulation is None else shapes * len(lags) + len(gust_lags)
    ns = 2 * n + n_lag
    m_inv = np.linalg.inv(f.total_mass())
    rows = slice(n, 2 * n)
    a = np.zeros((3, ns, ns))
    a[0, :n, rows] = np.eye(n)
    a[0, rows, :n] = -m_inv @ f.stiffness
    a[0, rows, rows] = -m_inv @ f.structural_damping
    a[1, rows, rows] = -f.rho * m_inv @ f.aero_damping
    a[2, rows, :n] = -f.rho * m_inv @ f.aero_stiffness
    inputs, output_names = _io_names(m, rate_output)
    b = np.zeros((3, ns, len(inputs)))
    if m.has_control:
        b[0, rows, 1] = m_inv[:, -1]
    weights = np.concatenate([np.diag(m.stiffness), np.diag(m.mass), np.full(n_lag, np.diag(m.stiffness).max())])
    if circulation is None:
        b[1, rows, 0] = m.rho * m_inv @ m.gust
    else:
        semichord = circulation.semichord
        for i, (amplitude, rate) in enumerate(lags):
            for g in range(shapes):
                k = 2 * n + i * shapes + g
                a[2, rows, k] = m.rho * amplitude * rate * m_inv @ circulation.forces[g]
                a[0, k, rows] = circulation.rates[g]
                a[1, k, :n] = circulation.angles[g]
                a[1, k, k] = -rate / semichord
        gust_direct = 1.0 - sum(amplitude for amplitude, _ in gust_lags)
        b[1, rows, 0] = m.rho * semichord * gust_direct * m_inv @ circulation.gust
        for i, (amplitude, rate) in enumerate(gust_lags):
            k = 2 * n + shapes * len(lags) + i
            a[2, rows, k] = m.rho * amplitude * rate * m_inv @ circulation.gust
            a[1, k, k] = -rate / semichord
            b[0, k, 0] = 1.0
    c = _output_matrix(m, ns, rate_output)
    return AirspeedModel(
        a=a,
        b=b,
        c=c,
        d=np.zeros((c.shape[0], len(inputs))),
        states=tuple(_state_names(m, lags, gust_lags) if circulation is not None else _state_names(m, (), ())),
        inputs=tuple(inputs),
        outputs=tuple(output_names),
        state_groups=(*groups, *groups, *([LAG_GROUP] * n_lag)),
        energy_weights=weights,
    )
