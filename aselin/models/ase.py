"""The aeroservoelastic model: the wing with its control surface held by an actuator.

The wing block (no hinge spring; inputs ``w_gust``, ``T_hinge``; outputs ``z_tip``,
``theta_tip``, ``beta``, ``beta_dot``) and the actuator's drive block (inputs ``beta_cmd``,
``beta_act``, ``beta_act_dot``; output ``T_act``) are joined with ``control.interconnect``:
the actuator output is the surface (beta_act = beta) and its torque is the hinge torque
(T_hinge = T_act). The literature spring is a drive too, T_act = -k_beta s beta_act.

The fast path, :func:`ase_airspeed_model`, builds the same system by block algebra on the
airspeed-polynomial coefficients, without python-control; it is what the assembly stage
(:func:`aselin.assemble`) and every analysis use, and :func:`interconnected_lti` checks it.
"""

from __future__ import annotations

import control
import numpy as np

from aselin.design import Design, EmaGains, check_design
from aselin.models.airspeed import AirspeedModel
from aselin.models.drive import Drive, Saturation, actuator_drive
from aselin.models.node import NODE_INPUTS
from aselin.models.structure import structure_airspeed_model, structure_lti, structure_outputs

__all__ = ["ase_airspeed_model", "interconnected_lti"]


def _drive_outputs(drive: Drive) -> list[str]:
    """The drive's outputs as the ASE model names them (T_act is the hinge torque)."""
    return ["T_hinge" if name == "T_act" else name for name in drive.lti.output_labels]


def interconnected_lti(
    design: Design, speed: float, actuator: str | None = None, *, gains: EmaGains | None = None
) -> control.StateSpace:
    """Wing plus actuator at airspeed ``speed`` [m/s], joined with ``control.interconnect``: the
    independent construction that the block algebra of :func:`ase_airspeed_model` (and so
    :meth:`aselin.assembly.AseSystem.lti`) is checked against.

    Parameters
    ----------
    actuator
        ``"spring"``, ``"ema"``, ``"sha"`` or ``"ema-failed"``; the design's ``[hinge] actuator``
        by default.
    gains
        The EMA's loop gains (default: the design's ``[ema.gains]``); :func:`aselin.assemble`
        designs them from ``[ema.targets]``.

    Returns
    -------
    StateSpace with inputs ``beta_cmd`` [rad] and ``w_gust`` [m/s]; outputs ``z_tip`` [m],
    ``theta_tip`` [rad], ``beta`` [rad], ``T_hinge`` [N m] and the actuator's own (EMA:
    ``omega_m``, ``i``, ``i_cmd``; SHA: ``x_v``); the wing's and the drive's named states.
    """
    check_design(design)
    parts = actuator_drive(design, actuator, gains=gains)
    wing = structure_lti(design, speed, hinge_spring=False, hinge_inertia=parts.hinge_inertia, rate_output=True)
    drive = parts.lti
    d = drive.name
    coordinates = structure_outputs(design)
    outputs = [*coordinates, *_drive_outputs(parts)]
    return control.interconnect(
        [wing, drive],
        connections=[
            [f"{d}.beta_act", "wing.beta"],
            [f"{d}.beta_act_dot", "wing.beta_dot"],
            ["wing.T_hinge", f"{d}.T_act"],
        ],
        inplist=[f"{d}.beta_cmd", "wing.w_gust"],
        inputs=["beta_cmd", "w_gust"],
        outlist=[*(f"wing.{o}" for o in coordinates), *(f"{d}.{o}" for o in drive.output_labels)],
        outputs=outputs,
        name=f"ase_{parts.kind}",
    )


def ase_airspeed_model(
    design: Design,
    actuator: str | None = None,
    *,
    gains: EmaGains | None = None,
    contact: float = 1.0,
    offset_input: bool = False,
    saturation: Saturation | None = None,
    lift_deficiency: float | None = None,
) -> AirspeedModel:
    """The fast path of :func:`interconnected_lti`: A(V), B(V) quadratic in V, by block algebra.

    x = (x_wing, x_drive); with (beta, beta') = S x_wing and T_hinge = C_d x_d + D_n S x_w
    + D_c beta_cmd:
        A(V) = [[A_w(V) + b_T D_n S, b_T C_d], [B_n S, A_d]],  B(V) = [[b_T D_c, b_g(V)], [B_c, 0]].

    Parameters
    ----------
    gains
        The EMA's loop gains, as for :func:`interconnected_lti`.
    contact
        Describing-function gain N in [0, 1] of a hinge freeplay (1: no freeplay, the linear
        model; 0: the gap always open). The drive then sees the surface through the freeplay,
        (beta_act, beta_act') = N S x_w + (1 - N) S_m x_d, S_m the far side of the gap (the
        reduction's output for the EMA, the ground for the spring), so its torque is N times
        the drive train's (:func:`aselin.models.node.through_freeplay`).
    offset_input
        Add a third input ``beta_offset`` [rad] added to the drive's view of beta_act: the
        +-delta of a closed gap, for the piecewise-linear time simulation.
    saturation
        EMA only: the region of its saturations (:func:`aselin.models.drive.actuator_drive`); the
        drive's extra input ``limit_bias`` becomes the model's last input.
    lift_deficiency
        Theodorsen's aerodynamics with C(k) frozen at this value, without lag states (the p-k
        method's model, :mod:`aselin.analysis.pk`).
    """
    parts = actuator_drive(design, actuator, gains=gains, saturation=saturation, contact=contact)
    wing = structure_airspeed_model(
        design,
        hinge_spring=False,
        hinge_inertia=parts.hinge_inertia,
        rate_output=True,
        lift_deficiency=lift_deficiency,
    )
    return _couple(wing, parts, offset_input)


def _couple(wing: AirspeedModel, parts: Drive, offset_input: bool) -> AirspeedModel:
    """The wing and the drive joined on the surface, by the block algebra of :func:`ase_airspeed_model`."""
    drive = parts.lti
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
    extras = drive.input_labels[node.stop :]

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
    coordinates = tuple(o for o in wing.outputs if o != "beta_dot")  # the structure's outputs, however many
    nc = len(coordinates)
    wing_rows = [wing.outputs.index(o) for o in coordinates]
    c = np.vstack([np.hstack([wing.c[wing_rows], np.zeros((nc, nd))]), np.hstack([d_node @ select, cd])])
    d = np.zeros((c.shape[0], n_in))
    d[nc:, 0] = d_cmd
    if offset_input:
        d[nc:, 2] = d_node[:, 0]
    d[nc:, first:] = d_extra
    weights = wing.energy_weights.copy()
    if parts.kind == "spring":  # the spring's strain energy sits on the surface rotation
        weights[int(np.argmax(select[0]))] += -dd[0, 1]  # on the surface's rotation; already N times the spring
    return AirspeedModel(
        a=a,
        b=b,
        c=c,
        d=d,
        # Named as control.interconnect names them: "<block>_<state>".
        states=(*(f"wing_{x}" for x in wing.states), *(f"{drive.name}_{x}" for x in drive.state_labels)),
        inputs=inputs,
        outputs=(*coordinates, *_drive_outputs(parts)),
        state_groups=(*wing.state_groups, *(["actuator"] * nd)),
        energy_weights=np.concatenate([weights, parts.energy_weights]),
    )
