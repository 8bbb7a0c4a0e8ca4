"""The aeroservoelastic model: the wing with its control surface held by an actuator.

The wing block (no hinge spring; inputs ``w_gust``, ``T_hinge``; outputs ``z_tip``,
``theta_tip``, ``beta``, ``beta_dot``) and the actuator's drive block (inputs ``beta_cmd``,
``beta_act``, ``beta_act_dot``; output ``T_act``) are joined with ``control.interconnect``:
the actuator output is the surface (beta_act = beta) and its torque is the hinge torque
(T_hinge = T_act). The literature spring is a drive too, T_act = -k_beta s beta_act.

The sweep's fast path, :func:`ase_airspeed_model`, builds the same system by block algebra on
the airspeed-polynomial coefficients, without python-control, so the two can check each other.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from aselin.design import ACTUATOR_KINDS, KIND_SECTIONS, Design, DesignError, check_design
from aselin.errors import InputError
from aselin.models.actuator import NODE_INPUTS, static_gain, through_freeplay
from aselin.models.airspeed import AirspeedModel
from aselin.models.wing import OUTPUTS, wing_airspeed_model, wing_lti

__all__ = ["AseParts", "ase_airspeed_model", "ase_lti", "ase_parts"]


@dataclass(frozen=True)
class AseParts:
    """What an actuator brings to the wing."""

    actuator: str
    drive: control.StateSpace  # inputs beta_cmd, beta_act, beta_act_dot; first output T_act
    hinge_inertia: float  # [kg m^2] moving with the surface (SHA piston and rod)
    energy_weights: np.ndarray  # per drive state, for mode labels (see AirspeedModel)


def _spring_drive(design: Design) -> control.StateSpace:
    k = design.control_surface.stiffness_per_span * design.wing.semi_span
    return static_gain([[0.0, -k, 0.0]], ["beta_cmd", *NODE_INPUTS], ["T_act"], "spring")


def _weights(drive: control.StateSpace, per_suffix: dict[str, float]) -> np.ndarray:
    return np.array(
        [next((w for sfx, w in per_suffix.items() if lbl.endswith(sfx)), 0.0) for lbl in drive.state_labels]
    )


def ase_parts(design: Design, actuator: str | None = None, *, held: tuple[int, int] | None = None) -> AseParts:
    """The drive block of ``actuator`` (default: the design's ``[hinge] actuator``).

    ``held``: EMA only, the region (speed, current) of its saturations, each -1, 0 or 1
    (:func:`aselin.models.ema.saturated_drive`); the drive then has the extra input
    ``limit_bias`` and the outputs ``omega_cmd_raw``, ``i_cmd_raw``.
    """
    from aselin.analysis.loops import ema_gains
    from aselin.models.ema import ema_drive, failed_drive, saturated_drive
    from aselin.models.sha import oil_column_stiffness, piston_inertia, sha_drive

    if design.control_surface is None:
        raise DesignError("control_surface", "missing, expected a table: an actuator needs a surface to hold")
    kind = design.actuator if actuator is None else actuator
    if kind not in ACTUATOR_KINDS:
        raise InputError("actuator", f"got {kind!r}, expected one of {', '.join(ACTUATOR_KINDS)}")
    for needed in KIND_SECTIONS[kind]:
        if getattr(design, needed) is None:
            raise DesignError(needed, f"missing, expected a table: the {kind} hinge needs it")
    if held is not None and kind != "ema":
        raise InputError("held", f"only the EMA has saturations in the model, not the {kind}")
    if kind == "spring":
        return AseParts("spring", _spring_drive(design), 0.0, np.zeros(0))
    if kind == "ema-failed":
        ema = design.ema
        drive = failed_drive(ema, design.failure)
        weights = _weights(
            drive, {"theta_m": ema.transmission_stiffness / ema.reduction**2, "omega_m": ema.rotor_inertia}
        )
        return AseParts("ema-failed", drive, 0.0, weights)
    if kind == "ema":
        ema = design.ema
        gains = ema_gains(design)
        drive = ema_drive(ema, gains) if held is None else saturated_drive(ema, gains, *held)
        # Strain energy of the drive train is counted on the motor angle, kinetic on the rotor.
        weights = _weights(
            drive, {"theta_m": ema.transmission_stiffness / ema.reduction**2, "omega_m": ema.rotor_inertia}
        )
        return AseParts("ema", drive, 0.0, weights)
    sha = design.sha
    drive = sha_drive(sha)
    # The oil column's strain energy is counted on its far end, as the EMA's on the motor angle.
    weights = _weights(drive, {"y_oil": oil_column_stiffness(sha)})
    return AseParts("sha", drive, piston_inertia(sha), weights)


def _drive_outputs(parts: AseParts) -> list[str]:
    """The drive's outputs as the ASE model names them (T_act is the hinge torque)."""
    return ["T_hinge" if name == "T_act" else name for name in parts.drive.output_labels]


def ase_lti(design: Design, speed: float, actuator: str | None = None) -> control.StateSpace:
    """Wing plus actuator at airspeed ``speed`` [m/s], joined with ``control.interconnect``.

    Parameters
    ----------
    actuator
        ``"spring"``, ``"ema"`` or ``"sha"``; the design's ``[hinge] actuator`` by default.

    Returns
    -------
    StateSpace with inputs ``beta_cmd`` [rad] and ``w_gust`` [m/s]; outputs ``z_tip`` [m],
    ``theta_tip`` [rad], ``beta`` [rad], ``T_hinge`` [N m] and the actuator's own (EMA:
    ``omega_m``, ``i``, ``i_cmd``; SHA: ``x_v``); the wing's and the drive's named states.
    """
    check_design(design)
    parts = ase_parts(design, actuator)
    wing = wing_lti(design, speed, hinge_spring=False, hinge_inertia=parts.hinge_inertia, rate_output=True)
    drive = parts.drive
    d = drive.name
    outputs = [*OUTPUTS, *_drive_outputs(parts)]
    return control.interconnect(
        [wing, drive],
        connections=[
            [f"{d}.beta_act", "wing.beta"],
            [f"{d}.beta_act_dot", "wing.beta_dot"],
            ["wing.T_hinge", f"{d}.T_act"],
        ],
        inplist=[f"{d}.beta_cmd", "wing.w_gust"],
        inputs=["beta_cmd", "w_gust"],
        outlist=[*(f"wing.{o}" for o in OUTPUTS), *(f"{d}.{o}" for o in drive.output_labels)],
        outputs=outputs,
        name=f"ase_{parts.actuator}",
    )


def far_side_map(design: Design, parts: AseParts) -> np.ndarray:
    """(beta, beta') of the far side of the freeplay seen from the drive, as a map of the drive's
    states: the reduction's output (theta_m/N, omega_m/N) for the EMA; the ground (zero) for
    the spring; for the SHA the oil column's far end y_oil and, in the open gap where the
    column carries no pressure, its rate K_q x_v / (A r). The SHA's piston and rod (0.3 % of
    the baseline surface's inertia) are lumped with the surface, so the far side is massless,
    as the EMA's is."""
    labels = parts.drive.state_labels

    def index(suffix: str) -> int:
        return next(i for i, x in enumerate(labels) if x.endswith(suffix))

    out = np.zeros((2, len(labels)))
    if parts.actuator == "ema":
        n = design.ema.reduction
        out[0, index("theta_m")] = 1.0 / n
        out[1, index("omega_m")] = 1.0 / n
    elif parts.actuator == "sha":
        sha = design.sha
        out[0, index("y_oil")] = 1.0
        out[1, index("x_v")] = sha.flow_gain / (sha.piston_area * sha.horn_arm)
    return out


def ase_airspeed_model(
    design: Design,
    actuator: str | None = None,
    *,
    contact: float = 1.0,
    offset_input: bool = False,
    held: tuple[int, int] | None = None,
) -> AirspeedModel:
    """The fast path of :func:`ase_lti`: A(V), B(V) quadratic in V, by block algebra.

    x = (x_wing, x_drive); with (beta, beta') = S x_wing and T_hinge = C_d x_d + D_n S x_w
    + D_c beta_cmd:
        A(V) = [[A_w(V) + b_T D_n S, b_T C_d], [B_n S, A_d]],  B(V) = [[b_T D_c, b_g(V)], [B_c, 0]].

    Parameters
    ----------
    contact
        Describing-function gain N in [0, 1] of a hinge freeplay (1: no freeplay, the linear
        model; 0: the gap always open). The drive then sees the surface through the freeplay,
        (beta_act, beta_act') = N S x_w + (1 - N) S_m x_d, S_m the far side of the gap (the
        reduction's output for the EMA, the ground for the spring), so its torque is N times
        the drive train's (:func:`aselin.models.actuator.through_freeplay`).
    offset_input
        Add a third input ``beta_offset`` [rad] added to the drive's view of beta_act: the
        +-delta of a closed gap, for the piecewise-linear time simulation.
    held
        EMA only: the region of its saturations (:func:`ase_parts`); the drive's extra input
        ``limit_bias`` becomes the model's last input.
    """
    parts = ase_parts(design, actuator, held=held)
    if not 0.0 <= contact <= 1.0:
        raise InputError("contact", f"got {contact}, expected a describing-function gain in [0, 1]")
    if contact < 1.0 and parts.actuator == "ema-failed":
        raise InputError("actuator", "got 'ema-failed': freeplay is not modelled for the failed EMA")
    drive = through_freeplay(parts.drive, far_side_map(design, parts), contact) if contact < 1.0 else parts.drive
    wing = wing_airspeed_model(design, hinge_spring=False, hinge_inertia=parts.hinge_inertia, rate_output=True)
    ad, bd, cd, dd = (np.asarray(m, dtype=float) for m in (drive.A, drive.B, drive.C, drive.D))
    nw, nd = wing.n_states, ad.shape[0]
    i_gust, i_torque = wing.inputs.index("w_gust"), wing.inputs.index("T_hinge")
    if np.any(wing.b[1:, :, i_torque]):
        raise AssertionError("the hinge torque's input matrix must not depend on airspeed")
    b_t = wing.b[0][:, i_torque]
    select = wing.c[[wing.outputs.index("beta"), wing.outputs.index("beta_dot")]]  # (2, nw)
    node = slice(1, 1 + len(NODE_INPUTS))
    d_cmd, d_node, d_extra = dd[:, 0], dd[:, node], dd[:, node.stop :]
    b_cmd, b_node, b_extra = bd[:, 0], bd[:, node], bd[:, node.stop :]
    extras = parts.drive.input_labels[node.stop :]

    a = np.zeros((3, nw + nd, nw + nd))
    a[:, :nw, :nw] = wing.a
    a[0, :nw, :nw] += np.outer(b_t, d_node[0] @ select)
    a[0, :nw, nw:] = np.outer(b_t, cd[0])
    a[0, nw:, :nw] = b_node @ select
    a[0, nw:, nw:] = ad
    inputs = ("beta_cmd", "w_gust", *(("beta_offset",) if offset_input else ()), *extras)
    n_in = len(inputs)
    b = np.zeros((3, nw + nd, n_in))
    b[0, :nw, 0] = b_t * d_cmd[0]
    b[0, nw:, 0] = b_cmd
    b[:, :nw, 1] = wing.b[:, :, i_gust]
    if offset_input:
        b[0, :nw, 2] = b_t * d_node[0, 0]
        b[0, nw:, 2] = b_node[:, 0]
    first = n_in - len(extras)
    b[0, :nw, first:] = np.outer(b_t, d_extra[0])
    b[0, nw:, first:] = b_extra
    wing_rows = [wing.outputs.index(o) for o in OUTPUTS]
    c = np.vstack([np.hstack([wing.c[wing_rows], np.zeros((3, nd))]), np.hstack([d_node @ select, cd])])
    d = np.zeros((c.shape[0], n_in))
    d[3:, 0] = d_cmd
    if offset_input:
        d[3:, 2] = d_node[:, 0]
    d[3:, first:] = d_extra
    weights = wing.energy_weights.copy()
    if parts.actuator == "spring":  # the spring's strain energy sits on the surface rotation
        weights[wing.states.index("q_beta")] += -dd[0, 1]  # already N times the spring
    return AirspeedModel(
        a=a,
        b=b,
        c=c,
        d=d,
        # Named as control.interconnect names them: "<block>_<state>".
        states=(*(f"wing_{x}" for x in wing.states), *(f"{parts.drive.name}_{x}" for x in parts.drive.state_labels)),
        inputs=inputs,
        outputs=(*OUTPUTS, *_drive_outputs(parts)),
        state_groups=(*wing.state_groups, *(["actuator"] * nd)),
        energy_weights=np.concatenate([weights, parts.energy_weights]),
    )
