"""The assembly stage: a design's aeroservoelastic system, built once, for every analysis.

:func:`assemble` resolves what holds the control surface (the design's ``[hinge] actuator`` or
the one asked for), designs the EMA's loop gains once (or takes ``[ema.gains]``), builds the
actuator's drive and couples it with the structure and its aerodynamics into one airspeed
polynomial A(V) = A0 + V A1 + V^2 A2 (:mod:`aselin.models.ase`). The result,
:class:`AseSystem`, is what the analyses take: the flutter sweep and the p-k method, the
describing function (:meth:`AseSystem.with_contact`), the gust response, the time simulation. No
analysis designs gains; the loop design itself (:mod:`aselin.synthesis.loops`) is the only
module that does, and this is the only module that asks it to.

The designed gains are memoised in the process and on disk (:mod:`aselin.synthesis.loops`), keyed
on everything the loop design reads, so a second ``aselin flutter --actuator ema`` runs no IPOPT
solve.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import ArrayLike

from aselin.design import ACTUATOR_NAMES, AERO_MODEL_NAMES, Design, EmaGains, check_design, hinge_kind, missing_table
from aselin.errors import AIRSPEED, Bound, InputError, check_flag, check_speeds
from aselin.models.airspeed import AirspeedModel
from aselin.models.ase import ase_airspeed_model
from aselin.models.drive import Drive, DriveForm, Saturation, actuator_drive
from aselin.models.ema import HELD
from aselin.models.structure import structural_part, structure_airspeed_model
from aselin.synthesis.loops import LoopDesign, designed_loops

__all__ = ["HINGE_NAMES", "AseSystem", "ase_lti", "assemble"]

# What holds the surface: the design's display names (one per kind), and "wing" without a surface.
HINGE_NAMES = {**ACTUATOR_NAMES, "wing": "no control surface"}
CONTACT = Bound(0.0, 1.0)  # a describing-function gain N: 0 the gap always open, 1 no freeplay
LIFT_DEFICIENCY = Bound(0.0, 1.0)  # a frozen Theodorsen C(k): the p-k method's two ends 0 and 1, |C(k)| <= 1


def _contact(value: object) -> float:
    """A describing-function gain in [0, 1] as a float (-0.0 as 0.0), else :class:`InputError`."""
    if CONTACT.check(value) is not None:
        raise InputError("contact", f"got {value!r}, expected a describing-function gain in [0, 1]")
    return float(value) + 0.0  # type: ignore[arg-type]


def _held(value: object) -> bool:
    """One saturation's region: -1, 0 or 1 (an integer, not a bool)."""
    return isinstance(value, int | np.integer) and not isinstance(value, bool) and value in HELD


def _speeds(speed: object) -> float | np.ndarray:
    """An airspeed [m/s] (a number, numpy's too, or a 0-d array), or a 1-D array of them, each
    in AIRSPEED's range, else :class:`InputError`."""
    if np.ndim(speed) == 0:
        return AIRSPEED.validate("speed", speed.item() if isinstance(speed, np.ndarray) else speed)
    return check_speeds("speed", speed, bound=AIRSPEED)


@dataclass(frozen=True)
class AseSystem:
    """A design's wing, its control surface and what holds it, assembled: x' = A(V) x + B(V) u.

    States: the structure's coordinates and their rates, the aerodynamic lag states (Theodorsen's
    model) and the actuator's own; inputs ``beta_cmd`` [rad] and ``w_gust`` [m/s] (``w_gust``
    only without a surface); outputs the structure's coordinates (the wing's ``z_tip`` [m],
    ``theta_tip`` [rad]; the section's ``h`` [m], ``alpha`` [rad]), ``beta`` [rad] and, with a
    surface, the hinge torque ``T_hinge`` [N m] and the actuator's own signals.

    Examples
    --------
    >>> import aselin
    >>> system = aselin.assemble(aselin.load_design("designs/baseline.toml"), "spring")
    >>> system.hinge, system.n_states
    ('spring', 6)
    >>> f"{system.clearance_speed:.2f} m/s"
    '74.75 m/s'
    """

    design: Design
    hinge: str  # a key of HINGE_NAMES
    gains: EmaGains | None  # the EMA's loop gains (designed or given); None for every other hinge
    loops: LoopDesign | None  # how the EMA's gains came about (the NLP, or "given"); None otherwise
    model: AirspeedModel  # the coupled model's A(V), B(V), C, D and named signals
    contact: float = 1.0  # describing-function gain N of a hinge freeplay (1: the linear hinge)

    @property
    def has_control_surface(self) -> bool:
        return self.hinge != "wing"

    @property
    def actuator(self) -> str | None:
        """What holds the surface ('spring', 'ema', 'sha', 'ema-failed'); None without a surface."""
        return None if self.hinge == "wing" else self.hinge

    @property
    def n_states(self) -> int:
        return self.model.n_states

    @property
    def aero_model(self) -> str:
        """The design's ``[aero] model``: 'quasi-steady' or 'theodorsen'."""
        return self.design.aero.model

    @property
    def semichord(self) -> float:
        """b [m], the reference length of the reduced frequency k = omega b / V: the strips'
        (one semichord for all of them, as Theodorsen's lag states take)."""
        return float(structural_part(self.design).strips.semichord[0])

    @property
    def clearance_speed(self) -> float | None:
        """1.15 V_D [m/s] (None without ``[envelope]``): the speed to be free of flutter up to."""
        return self.design.clearance_speed

    @property
    def description(self) -> str:
        """What the model is, for titles and tables: the design, the hinge, the aerodynamics."""
        structure = structural_part(self.design).name  # the part names itself
        return f"{self.design.name}: {structure}, {HINGE_NAMES[self.hinge]}, {AERO_MODEL_NAMES[self.aero_model]}"

    def state_matrix(self, speed: ArrayLike) -> np.ndarray:
        """A(V) [1/s] at airspeed ``speed`` [m/s] in [0, 340]; a speed array of shape (n,) gives a
        stack of shape (n, n_states, n_states)."""
        return self.model.state_matrix(_speeds(speed))

    def input_matrix(self, speed: ArrayLike) -> np.ndarray:
        """B(V), stacked like :meth:`state_matrix`."""
        return self.model.input_matrix(_speeds(speed))

    def lti(self, speed: float) -> control.StateSpace:
        """The system at airspeed ``speed`` [m/s] as a python-control ``StateSpace`` with named
        inputs, outputs and states (those of the class docstring)."""
        if np.ndim(speed) != 0:
            raise InputError("speed", f"got {speed!r}, expected one airspeed [m/s] (state_matrix takes an array)")
        speed = _speeds(speed)
        m = self.model
        return control.ss(
            m.state_matrix(speed),
            m.input_matrix(speed),
            m.c,
            m.d,
            inputs=list(m.inputs),
            outputs=list(m.outputs),
            states=list(m.states),
            name=f"ase_{self.hinge}",
        )

    def variant(
        self,
        *,
        contact: float | None = None,
        offset_input: bool = False,
        saturation: Saturation | None = None,
        lift_deficiency: float | None = None,
    ) -> AirspeedModel:
        """The same parts and gains as another model: at a describing-function gain ``contact``
        (default the system's own), with the closed gap's offset as an input, in a region of the
        EMA's saturations, or with Theodorsen's C(k) frozen at ``lift_deficiency`` (the p-k
        method's model, no lag states; in [0, 1]). :func:`aselin.models.ase.ase_airspeed_model`
        documents each."""
        contact = self.contact if contact is None else _contact(contact)
        offset_input = check_flag("offset_input", offset_input)
        if lift_deficiency is not None:
            lift_deficiency = LIFT_DEFICIENCY.validate("lift_deficiency", lift_deficiency)
        if saturation is not None and (
            not isinstance(saturation, tuple) or len(saturation) != 2 or not all(_held(s) for s in saturation)
        ):
            raise InputError("saturation", f"got {saturation!r}, expected a region (speed, current), each -1, 0 or 1")
        if self.hinge == "wing":
            if contact != 1.0 or offset_input or saturation is not None:
                raise missing_table(self.design, "control_surface", "no surface, so no hinge freeplay or actuator")
            return structure_airspeed_model(self.design, lift_deficiency=lift_deficiency)
        return ase_airspeed_model(
            self.design,
            self.hinge,
            gains=self.gains,
            contact=contact,
            offset_input=offset_input,
            saturation=saturation,
            lift_deficiency=lift_deficiency,
        )

    def drive(self, form: DriveForm = "drive", *, rigid: bool = False, contact: float | None = None) -> Drive:
        """What holds the surface, with the system's gains, in one of its forms: ``"drive"`` (as it
        acts on the wing), ``"stand-alone"`` or ``"loaded"`` (on the bench); ``rigid`` and
        ``contact`` as for :func:`aselin.models.drive.actuator_drive`."""
        if self.hinge == "wing":
            raise missing_table(self.design, "control_surface", "an actuator needs a surface to hold")
        contact = self.contact if contact is None else _contact(contact)
        rigid = check_flag("rigid", rigid)
        return actuator_drive(self.design, self.hinge, gains=self.gains, rigid=rigid, contact=contact, form=form)

    def with_contact(self, gain: float) -> AseSystem:
        """The system with its drive seen through a hinge freeplay of describing-function gain
        ``gain`` = N in [0, 1] (1: no freeplay; 0: the gap always open)."""
        gain = _contact(gain)
        return dataclasses.replace(self, model=self.variant(contact=gain), contact=gain)


def assemble(design: Design, actuator: str | None = None, *, cache: bool = True) -> AseSystem:
    """The aeroservoelastic system of ``design`` with ``actuator`` holding its surface.

    Parameters
    ----------
    design
        A loaded design (:func:`aselin.load_design`).
    actuator
        ``"spring"``, ``"ema"``, ``"sha"`` or ``"ema-failed"``; the design's ``[hinge] actuator``
        by default (the spring without ``[hinge]``). Must be None for a wing without a surface.
    cache
        Reuse the EMA's gains designed before, in this process or on disk (False: design them
        again and store nothing; the console script's ``--no-cache``).

    Returns
    -------
    AseSystem
        The EMA's loop gains designed once (from ``[ema.targets]``) or given (``[ema.gains]``).

    Examples
    --------
    >>> import aselin
    >>> design = aselin.load_design("designs/baseline.toml")
    >>> sha = aselin.assemble(design, "sha")
    >>> sha.lti(50.0).input_labels
    ['beta_cmd', 'w_gust']
    """
    check_design(design)
    cache = check_flag("cache", cache)
    kind = hinge_kind(design, actuator)
    if not design.has_control_surface and actuator is not None:
        raise missing_table(design, "control_surface", f"no surface for the {actuator} to hold")
    return _assembled(design, kind) if cache else _assembly(design, kind, cache=False)


@functools.lru_cache(maxsize=64)
def _assembled(design: Design, kind: str) -> AseSystem:
    """The system of ``design`` with the hinge ``kind``, built once in a process: a design is frozen,
    and the EMA's gains are the memo's (:func:`aselin.synthesis.loops.designed_loops`)."""
    return _assembly(design, kind, cache=True)


def _assembly(design: Design, kind: str, *, cache: bool) -> AseSystem:
    if not design.has_control_surface:
        return AseSystem(design, "wing", None, None, structure_airspeed_model(design))
    loops = designed_loops(design, cache=cache) if kind == "ema" else None
    gains = None if loops is None else loops.gains
    return AseSystem(design, kind, gains, loops, ase_airspeed_model(design, kind, gains=gains))


def ase_lti(design: Design, speed: float, actuator: str | None = None) -> control.StateSpace:
    """The design's system at airspeed ``speed`` [m/s] as a named python-control ``StateSpace``:
    ``assemble(design, actuator).lti(speed)`` (:class:`AseSystem` documents the signals).

    Examples
    --------
    >>> import aselin
    >>> ase = aselin.ase_lti(aselin.load_design("designs/baseline.toml"), 70.0, "sha")
    >>> ase.input_labels
    ['beta_cmd', 'w_gust']
    >>> ase.output_labels
    ['z_tip', 'theta_tip', 'beta', 'T_hinge', 'x_v']
    >>> bool(ase.poles().real.max() < 0)  # 70 m/s is below the SHA's flutter speed, 81.16 m/s
    True
    """
    return assemble(design, actuator).lti(speed)
