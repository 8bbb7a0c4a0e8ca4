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
    """Wing plus actuator at airspeed ``speed`` [m/s], joined with ``control.interconnect``
    (:func:`aselin.models.ase.ase_lti`).

    Parameters
    ----------
    actuator
        ``"spring"``, ``"ema"``, ``"sha"`` or ``"ema-failed"``; the design's ``[hinge] actuator``
        by default.

    Returns
    -------
    StateSpace with inputs ``beta_cmd`` [rad] and ``w_gust`` [m/s]; outputs ``z_tip`` [m],
    ``theta_tip`` [rad], ``beta`` [rad], ``T_hinge`` [N m] and the actuator's own (EMA:
    ``omega_m``, ``i``, ``i_cmd``; SHA: ``x_v``); the wing's and the drive's named states.
    """
    check_design(design)
    return ase.ase_lti(design, speed, actuator, gains=drive_gains(design, actuator))
