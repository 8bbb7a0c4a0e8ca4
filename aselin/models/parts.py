"""The two parts every aeroelastic model is built from, and how they are joined.

A **structural part** (:class:`StructuralPart`) gives the generalised mass, damping and stiffness
of its coordinates q and each coordinate's motion at the aerodynamic stations (:class:`Strips`):
the plunge h [m, positive down], the twist alpha [rad, nose up] and the control rotation beta
[rad, trailing edge down] that a unit q_r makes at each station. When it has a control surface,
its last coordinate is the surface's rotation beta itself: the hinge (its spring, or an actuator)
acts on that coordinate alone. Its outputs are named and recovered from the coordinates by its
own matrix (the coordinates themselves when it gives none): the reference deflection and twist
that every response records (a wing's tip, a section's elastic axis), any more, then beta.

An **aerodynamic part** (:class:`AerodynamicPart`) turns the stations' motion into generalised
forces: an apparent mass, damping and stiffness (per rho, rho V and rho V^2), the gust's force, the
steady lift, and optionally a circulatory force through the lift-deficiency function, whose lag
states :func:`aselin.models.aeroelastic.airspeed_model` adds. :func:`join` makes the two into the
second-order :class:`~aselin.models.aeroelastic.AeroelasticMatrices` that every analysis's model
is built from.

Any structure that gives its modes at stations (the thesis's assumed modes, a typical section, a
beam's finite-element modes, a ground vibration test's) and any aerodynamics that gives forces at
stations (strip theory, quasi-steady or Theodorsen's; a panel method) combine without touching
an analysis.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from aselin.models.aeroelastic import AeroelasticMatrices, Circulation

__all__ = ["AeroForces", "AerodynamicPart", "Strips", "StructuralPart", "gauss_strips", "join"]

DOFS = ("h", "alpha", "beta")  # a station's three motions, in the order of Strips.shapes


@dataclass(frozen=True)
class Strips:
    """Aerodynamic stations along the span, each a strip of a section's own geometry, and what
    every generalised coordinate does there. A typical section is one strip of unit width.

    Integrals over the span are the sums sum_j width_j f(y_j): a quadrature the structural part
    chooses (Gauss-Legendre points make the assumed modes' polynomial integrals exact)."""

    y: np.ndarray  # (s,) spanwise position [m] from the root
    width: np.ndarray  # (s,) quadrature weight, the strip's width [m] (1 for a section, per metre of span)
    semichord: np.ndarray  # (s,) b [m]
    elastic_axis: np.ndarray  # (s,) a: the elastic axis aft of mid-chord [semichords]
    hinge: np.ndarray  # (s,) c: the hinge aft of mid-chord [semichords]; 1 where the strip has no surface
    shapes: np.ndarray  # (s, 3, n): (h [m], alpha [rad], beta [rad]) per unit of each coordinate

    def __post_init__(self) -> None:
        s = self.y.shape[0]
        for name in ("width", "semichord", "elastic_axis", "hinge"):
            if getattr(self, name).shape != (s,):
                raise ValueError(f"Strips.{name}: shape {getattr(self, name).shape}, expected ({s},)")
        if self.shapes.ndim != 3 or self.shapes.shape[:2] != (s, 3):
            raise ValueError(f"Strips.shapes: shape {self.shapes.shape}, expected ({s}, 3, n)")

    @property
    def n(self) -> int:
        return self.shapes.shape[2]

    def integrate(self, section: np.ndarray) -> np.ndarray:
        """sum_j width_j Phi_j^T S_j Phi_j (n, n) for a section matrix S_j, (3, 3) or (s, 3, 3)."""
        s = np.broadcast_to(section, (self.y.size, 3, 3))
        return np.einsum("j,jar,jab,jbs->rs", self.width, self.shapes, s, self.shapes)

    def load(self, section: np.ndarray) -> np.ndarray:
        """sum_j width_j Phi_j^T f_j (n,) for a section force vector f_j, (3,) or (s, 3)."""
        f = np.broadcast_to(section, (self.y.size, 3))
        return np.einsum("j,jar,ja->r", self.width, self.shapes, f)


def gauss_strips(
    semi_span: float, points: int, shapes, *, semichord: float, elastic_axis: float, hinge: float
) -> Strips:
    """Strips at the ``points`` Gauss-Legendre points of (0, ``semi_span``) [m], exact for every
    spanwise integral of a polynomial of degree up to 2 ``points`` - 1; ``shapes(eta)`` gives the
    (s, 3, n) motions at the fractions eta = y / semi_span; uniform section geometry."""
    xi, w = np.polynomial.legendre.leggauss(points)
    eta = (xi + 1.0) / 2.0
    full = np.ones(points)
    return Strips(
        y=semi_span * eta,
        width=semi_span * w / 2.0,
        semichord=semichord * full,
        elastic_axis=elastic_axis * full,
        hinge=hinge * full,
        shapes=shapes(eta),
    )


@dataclass(frozen=True)
class StructuralPart:
    """Generalised coordinates of a structure, their matrices, and their motion at the strips."""

    name: str  # what the structure is, for tables
    coordinates: tuple[str, ...]  # the coordinates' names (state names)
    groups: tuple[str, ...]  # each coordinate's mode group ("bending", "torsion", "control", ...)
    outputs: tuple[str, ...]  # the model's outputs: the reference deflection [m] and twist [rad], any more, then beta
    mass: np.ndarray  # (n, n) generalised inertia [kg, kg m, kg m^2 per unit coordinate]
    damping: np.ndarray  # (n, n) structural damping C_s
    stiffness: np.ndarray  # (n, n) stiffness E, the hinge spring on the surface's rotation included
    has_control: bool  # the last coordinate is the control surface's rotation beta
    strips: Strips
    # (m, n): each output per unit of each coordinate (a beam's tip deflection and twist summed
    # over its modes); None: the outputs are the coordinates themselves
    recovery: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = len(self.coordinates)
        for name in ("mass", "damping", "stiffness"):
            if getattr(self, name).shape != (n, n):
                raise ValueError(f"StructuralPart.{name}: shape {getattr(self, name).shape}, expected ({n}, {n})")
        if len(self.groups) != n or self.strips.n != n:
            raise ValueError(f"StructuralPart: groups and strips must each cover the {n} coordinates")
        self._check_outputs()
        # The hinge (its spring, an actuator's torque and inertia) acts on the last coordinate alone:
        # only that coordinate may turn the surface, and it must.
        beta = np.abs(self.strips.shapes[:, 2, :]).max(axis=0)
        if np.any(beta[:-1] if self.has_control else beta) or (self.has_control and not beta[-1]):
            raise ValueError(
                "StructuralPart: with a control surface only the last coordinate may rotate it (beta), "
                "and it must; without one no coordinate may"
            )

    def _check_outputs(self) -> None:
        n, m = self.n, len(self.outputs)
        if self.recovery is None and m != n:
            raise ValueError(f"StructuralPart: {m} outputs of {n} coordinates need a recovery matrix")
        if self.recovery is not None and self.recovery.shape != (m, n):
            raise ValueError(f"StructuralPart.recovery: shape {self.recovery.shape}, expected ({m}, {n})")
        # every response records the first two outputs (a wing's tip, a section's elastic axis) and beta
        if m < 2 + self.has_control or (self.has_control and self.outputs[-1] != "beta"):
            raise ValueError(
                "StructuralPart: the outputs are the reference deflection and twist, any more, then beta "
                "(with a control surface)"
            )
        if self.has_control and not np.array_equal(self.output_matrix[-1], np.eye(n)[-1]):
            raise ValueError("StructuralPart: the output beta must be the last coordinate")

    @property
    def n(self) -> int:
        return len(self.coordinates)

    @property
    def output_matrix(self) -> np.ndarray:
        """(m, n): the outputs per unit of each coordinate."""
        return np.eye(self.n) if self.recovery is None else self.recovery

    def held(self, *, hinge_spring: bool = True, hinge_inertia: float = 0.0) -> StructuralPart:
        """The part as an actuator sees it: without the hinge spring (the actuator supplies the
        hinge torque instead) and with ``hinge_inertia`` [kg m^2] more turning with the surface
        (an actuator's piston and rod on the horn arm)."""
        if not self.has_control or (hinge_spring and hinge_inertia == 0.0):
            return self
        mass, stiffness = self.mass.copy(), self.stiffness.copy()
        mass[-1, -1] += hinge_inertia
        if not hinge_spring:
            stiffness[-1, -1] = 0.0
        return dataclasses.replace(self, mass=mass, stiffness=stiffness)


@dataclass(frozen=True)
class AeroForces:
    """An aerodynamic part's generalised forces on a structure's coordinates (moved to the left-
    hand side of the equations of motion, as in :class:`~aselin.models.aeroelastic.AeroelasticMatrices`)."""

    mass: np.ndarray  # A_a, per rho
    damping: np.ndarray  # B, per rho V
    stiffness: np.ndarray  # C, per rho V^2
    gust: np.ndarray  # g, per rho V w_gust (the lift at once; Theodorsen's is through Küssner's function)
    lift: np.ndarray  # steady lift per (1/2 rho V^2) and per unit coordinate [m^2/unit]
    circulation: Circulation | None = None  # the force through the lift-deficiency function, if any


class AerodynamicPart(Protocol):
    """Forces on a structural part's strips."""

    def forces(self, structure: StructuralPart) -> AeroForces: ...


def join(structure: StructuralPart, aerodynamics: AerodynamicPart, rho: float) -> AeroelasticMatrices:
    """The second-order aeroelastic matrices of a structure in air of density ``rho`` [kg/m^3]."""
    f = aerodynamics.forces(structure)
    return AeroelasticMatrices(
        coordinates=structure.coordinates,
        mass=structure.mass,
        stiffness=structure.stiffness,
        structural_damping=structure.damping,
        aero_mass=f.mass,
        aero_damping=f.damping,
        aero_stiffness=f.stiffness,
        gust=f.gust,
        lift=f.lift,
        rho=rho,
        has_control=structure.has_control,
        circulation=f.circulation,
        outputs=structure.outputs,
        recovery=structure.output_matrix,
    )
