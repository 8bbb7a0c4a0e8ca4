"""Electro-mechanical actuator (seed ch. 3, shared/DESIGN.md §2).

PMSM of torque constant K_t and rotor inertia J_m with viscous loss b_m; a reduction N
(motor radians per output radian); a drive train of stiffness k_t and damping c_t between
the reduction's output and the actuator output node (the first mechanical mode); current
loop ideal or first order; PI speed loop on the motor speed; P position loop on the output
position (the sensor sits on the output, before any hinge freeplay).

  J_m w_m' = K_t i - b_m w_m - T_act / N,   T_act = k_t (th_m/N - b) + c_t (w_m/N - b')
  i* = Kp (w* - w_m) + Ki int(w* - w_m),    w* = N Kpp (beta_cmd - beta_act)
"""

from __future__ import annotations

import dataclasses

import control
import numpy as np

from aselin.design import Ema, EmaGains
from aselin.models.actuator import NODE_INPUTS, static_gain

__all__ = ["ema_drive", "ema_mechanics", "rigid_variant"]

# The transmission made this much stiffer stands for "without the first mechanical mode":
# the mode moves 100 times higher in frequency (46 Hz -> 4.6 kHz for the baseline), out of
# every band an ASE analysis looks at, while the model keeps its structure.
RIGID_FACTOR = 1e4


def rigid_variant(ema: Ema) -> Ema:
    """The same EMA with a drive train 1e4 times stiffer (same damping ratio)."""
    return dataclasses.replace(
        ema,
        transmission_stiffness=ema.transmission_stiffness * RIGID_FACTOR,
        transmission_damping=ema.transmission_damping * np.sqrt(RIGID_FACTOR),
    )


def ema_mechanics(ema: Ema) -> control.StateSpace:
    """Current loop, motor, reduction and drive train; no speed or position control.

    Inputs ``i_cmd`` [A], ``beta_act`` [rad], ``beta_act_dot`` [rad/s]; outputs ``T_act``
    [N m], ``omega_m`` [rad/s], ``i`` [A]; states ``theta_m`` [rad], ``omega_m`` [rad/s] and,
    with a first-order current loop, ``i`` [A].
    """
    kt, jm, bm, n = ema.torque_constant, ema.rotor_inertia, ema.viscous_loss, ema.reduction
    k, c = ema.transmission_stiffness, ema.transmission_damping
    first_order = ema.current_loop == "first-order"
    states = ["theta_m", "omega_m"] + (["i"] if first_order else [])
    ns = len(states)
    a = np.zeros((ns, ns))
    b = np.zeros((ns, 3))  # i_cmd, beta_act, beta_act_dot
    # T_act = k/N th_m + c/N w_m - k b - c b'
    t_row = np.zeros(ns)
    t_row[0], t_row[1] = k / n, c / n
    t_in = np.array([0.0, -k, -c])
    a[0, 1] = 1.0
    a[1] = -t_row / (n * jm)
    a[1, 1] -= bm / jm
    b[1] = -t_in / (n * jm)
    if first_order:
        wi = 2 * np.pi * ema.current_bandwidth_hz
        a[1, 2] = kt / jm
        a[2, 2] = -wi
        b[2, 0] = wi
        current = np.eye(ns)[2]
        current_in = np.zeros(3)
    else:
        b[1, 0] = kt / jm
        current = np.zeros(ns)
        current_in = np.array([1.0, 0.0, 0.0])
    c_mat = np.vstack([t_row, np.eye(ns)[1], current])
    d_mat = np.vstack([t_in, np.zeros(3), current_in])
    return control.ss(
        a,
        b,
        c_mat,
        d_mat,
        inputs=["i_cmd", *NODE_INPUTS],
        outputs=["T_act", "omega_m", "i"],
        states=states,
        name="ema_mechanics",
    )


def speed_controller(gains: EmaGains) -> control.StateSpace:
    """PI on the motor speed error ``e_omega`` [rad/s] -> ``i_cmd`` [A]; state its integral."""
    return control.ss(
        [[0.0]],
        [[1.0]],
        [[gains.speed_ki]],
        [[gains.speed_kp]],
        inputs="e_omega",
        outputs="i_cmd",
        states="speed_integral",
        name="speed_pi",
    )


def ema_drive(ema: Ema, gains: EmaGains) -> control.StateSpace:
    """The EMA with its loops closed, in drive (impedance) form.

    Inputs ``beta_cmd``, ``beta_act``, ``beta_act_dot``; outputs ``T_act``, ``omega_m``,
    ``i``, ``i_cmd``.
    """
    blocks = [
        ema_mechanics(ema),
        speed_controller(gains),
        static_gain(ema.reduction * gains.position_kp, "e_beta", "omega_cmd", "position_p"),
        control.summing_junction(inputs=["beta_cmd", "-beta_act"], output="e_beta", name="position_error"),
        control.summing_junction(inputs=["omega_cmd", "-omega_m"], output="e_omega", name="speed_error"),
    ]
    return control.interconnect(
        blocks,
        inplist=["beta_cmd", *NODE_INPUTS],
        outlist=["T_act", "omega_m", "i", "i_cmd"],
        inputs=["beta_cmd", *NODE_INPUTS],
        outputs=["T_act", "omega_m", "i", "i_cmd"],
        name="ema",
        check_unused=False,
    )
