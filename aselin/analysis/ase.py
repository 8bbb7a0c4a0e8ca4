"""The aeroservoelastic model of a design, its EMA's loop gains designed.

:mod:`aselin.models.ase` builds the model for given gains; here the gains come from the design:
designed from ``[ema.targets]`` or given in ``[ema.gains]`` (:func:`aselin.analysis.loops.drive_gains`).
"""

from __future__ import annotations

import control

from aselin.analysis.loops import drive_gains
from aselin.design import Design, check_design
from aselin.models import ase

__all__ = ["ase_lti"]


def ase_lti(design: Design, speed: float, actuator: str | None = None) -> control.StateSpace:
    """Wing plus actuator at airspeed ``speed`` [m/s] (``actuator``: the design's ``[hinge]
    actuator`` by default), with the EMA's gains designed or given: :func:`aselin.models.ase.ase_lti`,
    which documents the signals."""
    check_design(design)
    return ase.ase_lti(design, speed, actuator, gains=drive_gains(design, actuator))
