"""The actuators' drives as models: the output node, the drive construction in every form, the
EMA's variants and energy weights, against hand values and limits."""

from __future__ import annotations

import dataclasses

import control
import numpy as np
import pytest

from aselin import DesignError
from aselin.analysis.loops import design_loops
from aselin.errors import InputError
from aselin.models.ase import ase_airspeed_model
from aselin.models.drive import actuator_drive
from aselin.models.ema import ema_drive, ema_mechanics, rigid_variant
from aselin.models.node import NODE_INPUTS, close_output_node, static_gain
from aselin.models.sha import oil_column_stiffness


def _bode(sys, column: int, f: np.ndarray) -> np.ndarray:
    return np.asarray(control.frequency_response(sys[0, column], 2 * np.pi * f).complex).ravel()


def test_massless_output_node_is_the_limit_of_a_light_one(baseline):
    """The stand-alone EMA closes its output node algebraically (no inertia). A second method:
    the same drive on a node of 1e-9 kg m^2, whose inertial torque J w^2 is 1e-8 of the drive's
    stiffness up to 100 Hz, answers both the command and the external torque alike."""
    drive = ema_drive(baseline.ema, design_loops(baseline).gains)
    massless, light = close_output_node(drive, 0.0, "ema"), close_output_node(drive, 1e-9, "ema")
    f = np.logspace(-2, 2, 9)
    for column in (0, 1):  # beta_cmd, T_ext
        np.testing.assert_allclose(_bode(massless, column, f), _bode(light, column, f), rtol=1e-6)


def test_massless_output_node_with_a_command_feedthrough():
    """A drive whose torque answers the command at once, T_act = x + k (beta_cmd - beta_act) -
    c beta_act_dot, with a lagged state x' = -a x + g beta_act_dot: every term of the algebraic
    node (the EMA has no command feedthrough) against the light node; and with g = 0 (x stays
    at rest) the first-order lag by hand, beta = (k beta_cmd + T_ext) / (c s + k)."""
    k, c, a = 2e4, 50.0, 30.0
    f = np.logspace(-1, 2, 7)
    s = 2j * np.pi * f
    for g in (0.0, 400.0):
        drive = control.ss(
            [[-a]], [[0.0, 0.0, g]], [[1.0]], [[k, -k, -c]], inputs=["beta_cmd", *NODE_INPUTS], outputs=["T_act"]
        )
        massless, light = close_output_node(drive, 0.0, "lag"), close_output_node(drive, 1e-9, "lag")
        for column in (0, 1):
            np.testing.assert_allclose(_bode(massless, column, f), _bode(light, column, f), rtol=1e-6)
        if g == 0.0:
            np.testing.assert_allclose(_bode(massless, 0, f), k / (c * s + k), rtol=1e-9)
            np.testing.assert_allclose(_bode(massless, 1, f), 1 / (c * s + k), rtol=1e-9)


@pytest.mark.parametrize("d_vel", [0.0, 0.5])
def test_a_massless_output_node_needs_damping_across_the_drive(d_vel):
    """With dT_act/dbeta_act_dot >= 0 the node's rate has no solution (or a growing one)."""
    drive = static_gain([[0.0, -1e4, d_vel]], ["beta_cmd", *NODE_INPUTS], ["T_act"], "bare")
    with pytest.raises(InputError, match="needs damping across the drive train"):
        close_output_node(drive, 0.0, "bare")


def test_rigid_variant_keeps_the_drive_train_damping_ratio(baseline):
    """1e4 times the stiffness and 100 times the damping: the locked-output drive-train mode
    (ideal current loop, no current, the rotor's viscous loss left out as it is not scaled)
    is 100 times faster with the same damping ratio."""
    ema = dataclasses.replace(baseline.ema, current_loop="ideal", current_bandwidth_hz=None, viscous_loss=0.0)
    flexible, rigid = (
        next(lam for lam in np.linalg.eigvals(ema_mechanics(e).A) if lam.imag > 0) for e in (ema, rigid_variant(ema))
    )
    assert abs(rigid) == pytest.approx(100 * abs(flexible), rel=1e-9)
    assert -rigid.real / abs(rigid) == pytest.approx(-flexible.real / abs(flexible), rel=1e-9)


def test_energy_weights_and_far_side_by_hand(baseline):
    """The drive's energy weights (mode labels) are its strain energy k_t/N^2 on the motor angle and
    the rotor's kinetic energy J_m on the motor speed; the SHA's is the oil column on y_oil. The
    far side of a hinge freeplay is the reduction's output for the EMA, (y_oil, K_q x_v / (A r))
    for the SHA and the ground for the spring."""

    ema, sha = baseline.ema, baseline.sha
    parts = actuator_drive(baseline, "ema", gains=design_loops(baseline).gains)
    labels = parts.lti.state_labels
    theta, omega = (next(i for i, x in enumerate(labels) if x.endswith(s)) for s in ("theta_m", "omega_m"))
    expected = np.zeros(len(labels))
    expected[theta] = ema.transmission_stiffness / ema.reduction**2
    expected[omega] = ema.rotor_inertia
    np.testing.assert_array_equal(parts.energy_weights, expected)
    far = parts.far_side
    assert far[0, theta] == 1 / ema.reduction and far[1, omega] == 1 / ema.reduction
    assert np.count_nonzero(far) == 2

    failed = actuator_drive(baseline.with_values({"failure.mode": "motor-off"}), "ema-failed")  # back-driven
    labels = failed.lti.state_labels
    theta, omega = (next(i for i, x in enumerate(labels) if x.endswith(s)) for s in ("theta_m", "omega_m"))
    assert failed.energy_weights[theta] == ema.transmission_stiffness / ema.reduction**2
    assert failed.energy_weights[omega] == ema.rotor_inertia
    assert np.count_nonzero(failed.energy_weights) == 2

    parts = actuator_drive(baseline, "sha")
    labels = parts.lti.state_labels
    np.testing.assert_array_equal(parts.energy_weights, [oil_column_stiffness(sha) * (x == "y_oil") for x in labels])
    far = parts.far_side
    assert far[0, labels.index("y_oil")] == 1.0
    assert far[1, labels.index("x_v")] == pytest.approx(sha.flow_gain / (sha.piston_area * sha.horn_arm), rel=1e-15)
    assert np.count_nonzero(far) == 2
    assert not np.any(actuator_drive(baseline, "spring").far_side)


def test_an_ideal_current_loop_delivers_its_command(baseline):
    """With the current loop ideal the winding current is its command, i = i*: on the wing the
    ASE model's outputs i and i_cmd are the same row, and the bare mechanics pass i_cmd straight
    to i (the first-order loop lags it instead: i is a state there)."""
    ideal = baseline.with_values({"ema.current_loop": "ideal"})
    model = ase_airspeed_model(ideal, "ema", gains=design_loops(ideal).gains)
    i, i_cmd = model.outputs.index("i"), model.outputs.index("i_cmd")
    np.testing.assert_array_equal(model.c[i], model.c[i_cmd])
    np.testing.assert_array_equal(model.d[i], model.d[i_cmd])
    mech = ema_mechanics(ideal.ema)
    np.testing.assert_array_equal(mech.D[mech.output_labels.index("i")], [1.0, 0.0, 0.0])
    first_order = ema_mechanics(baseline.ema)
    assert "i" in first_order.state_labels and not np.any(first_order.D[first_order.output_labels.index("i")])


def test_one_drive_construction_in_every_form(baseline):
    """actuator_drive is the one construction: each form's states begin with the drive's own, its
    energy weights cover every state, and the loaded form is the stand-alone form with the
    surface inertia added at the output node (the SHA's static compliance, leakage through the
    oil column, does not depend on the load; the EMA's loaded DC gain is the command)."""
    gains = design_loops(baseline).gains
    for kind in ("ema", "sha"):
        drive = actuator_drive(baseline, kind, gains=gains)
        for form in ("stand-alone", "loaded"):
            closed = actuator_drive(baseline, kind, gains=gains, form=form)
            own = closed.lti.state_labels[: drive.lti.nstates]  # the loaded form prefixes the block name
            assert all(a.endswith(b) for a, b in zip(own, drive.lti.state_labels, strict=True))
            assert closed.energy_weights.shape == (closed.lti.nstates,)
            np.testing.assert_array_equal(closed.energy_weights[: drive.lti.nstates], drive.energy_weights)
        stand_alone = actuator_drive(baseline, kind, gains=gains, form="stand-alone").lti
        loaded = actuator_drive(baseline, kind, gains=gains, form="loaded").lti
        np.testing.assert_allclose(loaded.dcgain(), stand_alone.dcgain(), rtol=1e-6, atol=1e-12)
        assert loaded.name == f"{kind}_loaded" and stand_alone.name == kind
    spring = actuator_drive(baseline, "spring")
    assert not spring.far_side.any() and spring.lti.nstates == 0 and spring.hinge_inertia == 0.0
    sha = actuator_drive(baseline, "sha")
    assert sha.hinge_inertia == pytest.approx(baseline.sha.piston_mass * baseline.sha.horn_arm**2)


def test_drive_options_are_checked(baseline, literature):
    """The EMA's gains are an argument (the models never design them); every option that a kind
    does not have is one clear error."""
    with pytest.raises(InputError, match="gains: the EMA's drive needs its loop gains"):
        actuator_drive(baseline, "ema")
    gains = design_loops(baseline).gains
    cases = [
        ({"kind": "sha", "rigid": True}, "rigid: only the EMA"),
        ({"kind": "sha", "saturation": (1, 0)}, "saturation: only the EMA has saturations"),
        ({"kind": "ema", "saturation": (1, 0), "form": "loaded"}, "saturation: the saturations are modelled"),
        ({"kind": "ema", "form": "bench"}, "form: got 'bench'"),
        ({"kind": "ema", "contact": 1.5}, r"contact: got 1.5, expected a describing-function gain in \[0, 1\]"),
        ({"kind": "ema-failed", "contact": 0.5}, "freeplay is not modelled for the failed EMA"),
        ({"kind": "hydraulic"}, "actuator: got 'hydraulic'"),
    ]
    for options, message in cases:
        with pytest.raises(InputError, match=message):
            actuator_drive(baseline, gains=gains, **options)
    with pytest.raises(DesignError, match="ema: missing, expected a table: the ema hinge needs it"):
        actuator_drive(literature, "ema", gains=gains)
    with pytest.raises(DesignError, match="control_surface: missing"):
        actuator_drive(baseline.without_control_surface(), "spring")
