"""The assumed-modes wing of Wright & Cooper with an optional full-span control surface.

A q'' + rho V B q' + (rho V^2 C + E) q = rho V g w_gust + e_beta T_hinge  (shared/DESIGN.md §1)

with q = (q_b, q_t, beta): tip bending deflection on the elastic axis [m, positive down],
tip twist [rad, nose up] and control rotation [rad, trailing edge down]. The binary
bending–torsion model drops the beta row and column.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from aselin.design import Design, DesignError, check_design
from aselin.errors import AIRSPEED
from aselin.models.aero import strip_coefficients
from aselin.models.airspeed import AirspeedModel

__all__ = ["WingMatrices", "surface_inertia", "wing_airspeed_model", "wing_lti", "wing_matrices"]

COORDINATES = ("q_b", "q_t", "q_beta")
COORDINATE_LABELS = {"q_b": "bending", "q_t": "torsion", "q_beta": "control"}
OUTPUTS = ("z_tip", "theta_tip", "beta")  # the coordinates themselves, at the tip


@dataclass(frozen=True)
class WingMatrices:
    """Second-order matrices of the wing, per generalised coordinate."""

    coordinates: tuple[str, ...]
    mass: np.ndarray  # A [kg, kg m, kg m^2]: generalised inertia
    aero_damping: np.ndarray  # B: multiplies rho V
    aero_stiffness: np.ndarray  # C: multiplies rho V^2
    stiffness: np.ndarray  # E: structural stiffness (hinge spring k_beta s included if asked)
    gust: np.ndarray  # g: generalised gust force per (rho V w_gust)
    lift: np.ndarray  # total static lift per (1/2 rho V^2) and per unit coordinate [m^2/unit]
    rho: float  # air density [kg/m^3]

    @property
    def n(self) -> int:
        return len(self.coordinates)

    @property
    def has_control(self) -> bool:
        return "q_beta" in self.coordinates

    def damping_matrix(self, speed: float) -> np.ndarray:
        """D(V) = rho V B [N m s per unit coordinate]."""
        return self.rho * speed * self.aero_damping

    def stiffness_matrix(self, speed: float) -> np.ndarray:
        """K(V) = rho V^2 C + E."""
        return self.rho * speed**2 * self.aero_stiffness + self.stiffness


def wing_matrices(design: Design, *, hinge_spring: bool = True, hinge_inertia: float = 0.0) -> WingMatrices:
    """The matrices of DESIGN.md §1 for a design.

    Parameters
    ----------
    hinge_spring
        Keep the literature hinge spring k_beta s in E. An actuator model sets this to
        ``False`` and supplies the hinge torque through ``T_hinge`` instead.
    hinge_inertia
        Inertia [kg m^2] that turns with the surface besides its own, such as an actuator's
        piston and rod on the horn arm; added to A_beta_beta.
    """
    w, aero, cs = design.wing, design.aero, design.control_surface
    s, c, m = w.semi_span, w.chord, w.mass_per_area
    xf = w.elastic_axis * c
    k = strip_coefficients(aero.lift_slope, w.elastic_axis, None if cs is None else cs.hinge)
    mtd = aero.Mthetadot

    mass = np.array(
        [
            [m * s * c / 5, m * s / 4 * (c**2 / 2 - xf * c)],
            [m * s / 4 * (c**2 / 2 - xf * c), m * s / 3 * (c**3 / 3 - xf * c**2 + xf**2 * c)],
        ]
    )
    damping = np.array([[c * s * k.a_w / 10, 0.0], [-(c**2) * s * k.b_w / 8, -(c**3) * s * mtd / 24]])
    aero_stiffness = np.array([[0.0, c * s * k.a_w / 8], [0.0, -(c**2) * s * k.b_w / 6]])
    stiffness = np.diag([4 * w.EI / s**3, w.GJ / s])
    gust = np.array([-c * s * k.a_w / 6, c**2 * s * k.b_w / 4])
    lift = np.array([0.0, c * s * k.a_w / 2])
    coordinates = COORDINATES[:2]

    if cs is not None:
        xh = cs.hinge * c
        a_bb = m * s / 3 * ((c**2 - xh**2) / 2 - xh * (c - xh))
        a_tb = m * s / 2 * ((c**3 - xh**3) / 3 - (xf + xh) * (c**2 - xh**2) / 2 + xf * xh * (c - xh))
        a_ββ = m * s * (c - xh) ** 3 / 3 + hinge_inertia
        mass = np.block([[mass, np.array([[a_bb], [a_tb]])], [np.array([[a_bb, a_tb, a_ββ]])]])
        damping = np.pad(damping, ((0, 1), (0, 1)))
        damping[2, 0] = -(c**2) * s * k.c_w / 6
        damping[2, 2] = -(c**3) * s * aero.Mbetadot / 8
        aero_stiffness = np.array(
            [
                [0.0, c * s * k.a_w / 8, c * s * k.a_c / 6],
                [0.0, -(c**2) * s * k.b_w / 6, -(c**2) * s * k.b_c / 4],
                [0.0, -(c**2) * s * k.c_w / 4, -(c**2) * s * k.c_c / 2],
            ]
        )
        k_beta = cs.stiffness_per_span * s if hinge_spring else 0.0
        stiffness = np.diag([4 * w.EI / s**3, w.GJ / s, k_beta])
        gust = np.append(gust, c**2 * s * k.c_w / 2)
        lift = np.append(lift, c * s * k.a_c)
        coordinates = COORDINATES

    if not aero.aerodynamic_damping:
        damping = np.zeros_like(damping)

    return WingMatrices(
        coordinates=coordinates,
        mass=mass,
        aero_damping=damping,
        aero_stiffness=aero_stiffness,
        stiffness=stiffness,
        gust=gust,
        lift=lift,
        rho=aero.rho,
    )


def surface_inertia(design: Design) -> float:
    """A_beta_beta [kg m^2]: the control surface about its hinge, the actuator's bench load."""
    if design.control_surface is None:
        raise DesignError("control_surface", "missing, expected a table: the actuator's load is the surface")
    return float(wing_matrices(design).mass[2, 2])


def _state_names(coordinates: tuple[str, ...]) -> list[str]:
    return [*coordinates, *(f"{q}_dot" for q in coordinates)]


def _io_names(wm: WingMatrices, rate_output: bool) -> tuple[list[str], list[str]]:
    inputs = ["w_gust", "T_hinge"] if wm.has_control else ["w_gust"]
    return inputs, list(OUTPUTS[: wm.n]) + (["beta_dot"] if rate_output else [])


def _output_matrix(n: int, rate_output: bool) -> np.ndarray:
    c = np.hstack([np.eye(n), np.zeros((n, n))])
    if rate_output:
        c = np.vstack([c, np.eye(2 * n)[n + 2]])
    return c


def wing_lti(
    design: Design,
    speed: float,
    *,
    hinge_spring: bool = True,
    hinge_inertia: float = 0.0,
    rate_output: bool = False,
) -> control.StateSpace:
    """The wing at airspeed ``speed`` [m/s] as a named python-control ``StateSpace``.

    Inputs ``w_gust`` [m/s] (vertical gust velocity, positive up) and, with a control
    surface, ``T_hinge`` [N m] (torque on the surface, trailing edge down); outputs
    ``z_tip`` [m], ``theta_tip`` [rad] and ``beta`` [rad] (and ``beta_dot`` [rad/s] with
    ``rate_output``, which an actuator's drive needs); states the coordinates and their rates.
    ``hinge_spring`` and ``hinge_inertia`` are those of :func:`wing_matrices`.
    """
    check_design(design)
    speed = AIRSPEED.validate("speed", speed)
    wm = wing_matrices(design, hinge_spring=hinge_spring, hinge_inertia=hinge_inertia)
    n = wm.n
    m_inv = np.linalg.inv(wm.mass)
    a = np.block(
        [
            [np.zeros((n, n)), np.eye(n)],
            [-m_inv @ wm.stiffness_matrix(speed), -m_inv @ wm.damping_matrix(speed)],
        ]
    )
    forces = [wm.rho * speed * wm.gust]
    if wm.has_control:
        forces.append(np.eye(n)[:, 2])
    b = np.vstack([np.zeros((n, len(forces))), m_inv @ np.column_stack(forces)])
    c = _output_matrix(n, rate_output)
    inputs, outputs = _io_names(wm, rate_output)
    return control.ss(
        a,
        b,
        c,
        np.zeros((c.shape[0], len(forces))),
        inputs=inputs,
        outputs=outputs,
        states=_state_names(wm.coordinates),
        name="wing",
    )


def wing_airspeed_model(
    design: Design, *, hinge_spring: bool = True, hinge_inertia: float = 0.0, rate_output: bool = False
) -> AirspeedModel:
    """The fast path: the coefficients of A(V) = A0 + V A1 + V^2 A2 of :func:`wing_lti`."""
    wm = wing_matrices(design, hinge_spring=hinge_spring, hinge_inertia=hinge_inertia)
    n = wm.n
    m_inv = np.linalg.inv(wm.mass)
    z = np.zeros((n, n))
    a = np.stack(
        [
            np.block([[z, np.eye(n)], [-m_inv @ wm.stiffness, z]]),
            np.block([[z, z], [z, -wm.rho * m_inv @ wm.aero_damping]]),
            np.block([[z, z], [-wm.rho * m_inv @ wm.aero_stiffness, z]]),
        ]
    )
    inputs, outputs = _io_names(wm, rate_output)
    b = np.zeros((3, 2 * n, len(inputs)))
    b[1, n:, 0] = wm.rho * m_inv @ wm.gust
    if wm.has_control:
        b[0, n:, 1] = m_inv[:, 2]
    groups = tuple(COORDINATE_LABELS[q] for q in wm.coordinates) * 2
    weights = np.concatenate([np.diag(wm.stiffness), np.diag(wm.mass)])
    c = _output_matrix(n, rate_output)
    return AirspeedModel(
        a=a,
        b=b,
        c=c,
        d=np.zeros((c.shape[0], len(inputs))),
        states=tuple(_state_names(wm.coordinates)),
        inputs=tuple(inputs),
        outputs=tuple(outputs),
        state_groups=groups,
        energy_weights=weights,
    )
