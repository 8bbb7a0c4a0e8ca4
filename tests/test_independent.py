"""Checks against a truth the code does not share: another derivation, an analytic case, a hand
value (issue 18). Each test names the quantity it would catch wrong."""

from __future__ import annotations

import csv
import io
import json
import math

import control
import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from aselin.analysis.actuators import dynamic_stiffness
from aselin.analysis.ase import ase_lti
from aselin.analysis.flutter import flutter_sweep, sweep_model
from aselin.analysis.gust import gust_response
from aselin.analysis.lco import default_speeds, lco_analysis
from aselin.analysis.loops import drive_gains
from aselin.analysis.tracking import track_modes
from aselin.models.aero import strip_coefficients
from aselin.models.airspeed import AirspeedModel
from aselin.models.ase import ase_airspeed_model
from aselin.models.ema import failed_drive

# --- aerodynamic coefficients by a discrete-vortex solution of thin-aerofoil theory ----------


def _vortex_lattice(hinge: float, alpha: float, beta: float, n_aft: int = 200) -> tuple[float, float, float]:
    """Lift, quarter-chord moment (nose up) and hinge moment (trailing edge down) coefficients of
    a thin aerofoil of unit chord at incidence ``alpha`` with a flap of ``beta`` (trailing edge
    down) hinged at ``hinge``, by the lumped-vortex method: a vortex at the quarter point and a
    collocation point at the three-quarter point of each panel, cosine-spaced panels with an
    edge on the hinge. Independent of the T functions and of Glauert's series: only flow
    tangency, the Biot-Savart law and Kutta-Joukowski. Moments are per q c^2, forces per q c."""

    def edges(a: float, b: float, n: int) -> np.ndarray:
        return a + (b - a) * (1 - np.cos(np.linspace(0.0, np.pi, n + 1))) / 2

    x = np.concatenate([edges(0.0, hinge, 4 * n_aft), edges(hinge, 1.0, n_aft)[1:]])
    length = np.diff(x)
    vortex, collocation = x[:-1] + length / 4, x[:-1] + 3 * length / 4
    slope = np.where(collocation > hinge, -beta, 0.0)  # camber line z(x), z up: the flap slopes down
    downwash = -1.0 / (2 * np.pi * (collocation[:, None] - vortex[None, :]))  # per unit circulation
    gamma = np.linalg.solve(downwash, -(alpha - slope))  # V = 1: no flow through the camber line
    q = 0.5  # rho = V = 1; lift per panel rho V Gamma
    aft = vortex > hinge
    lift = gamma.sum() / q
    moment = -(gamma * (vortex - 0.25)).sum() / q
    hinge_moment = -(gamma[aft] * (vortex[aft] - hinge)).sum() / q
    return lift, moment, hinge_moment


def _theodorsen_t(d: float) -> dict[str, float]:
    """Theodorsen's T4, T5, T10, T12 (NACA Report 496) for a hinge at d semichords aft of mid-chord."""
    r, a = math.sqrt(1 - d * d), math.acos(d)
    return {
        "T4": -a + d * r,
        "T5": -(1 - d * d) - a * a + 2 * d * r * a,
        "T10": r + a,
        "T12": r * (2 + d) - a * (2 * d + 1),
    }


@pytest.mark.parametrize("hinge", [0.6, 0.7, 0.8, 0.9])
def test_strip_coefficients_are_thin_aerofoil_theory_by_vortex_lattice(hinge):
    """a_w, a_c, b_c (the quarter-chord moment), c_w against a discrete-vortex solution; c_c is
    its circulatory part only: the seed's model omits the steady apparent-mass hinge moment
    -(T5 - T4 T10)/(2 pi) (shared/DESIGN.md §8), which the vortex lattice includes. Tolerance:
    doubling the panels moves every coefficient by less than 3e-5 relative at these hinges."""
    k = strip_coefficients(2 * np.pi, 0.4, hinge)
    lift_a, moment_a, hinge_a = _vortex_lattice(hinge, 1.0, 0.0)
    lift_b, moment_b, hinge_b = _vortex_lattice(hinge, 0.0, 1.0)
    assert k.a_w == pytest.approx(lift_a, rel=1e-9)  # exact for the lumped-vortex flat plate
    assert moment_a == pytest.approx(0.0, abs=1e-9)  # the aerodynamic centre is the quarter chord
    assert k.c_w == pytest.approx(hinge_a, rel=3e-4)
    assert k.a_c == pytest.approx(lift_b, rel=3e-4)
    assert k.b_c == pytest.approx(moment_b, rel=3e-4)
    t = _theodorsen_t(2 * hinge - 1)
    apparent_mass = -(t["T5"] - t["T4"] * t["T10"]) / (2 * np.pi)
    assert k.c_c + apparent_mass == pytest.approx(hinge_b, rel=3e-4)
    assert abs(apparent_mass) > 0.5 * abs(k.c_c)  # a difference the tolerance cannot hide


def test_hinge_moment_signs_are_physical():
    """Incidence loads the flap upward: the hinge moment pushes the trailing edge up (c_w < 0);
    a deflected flap is pushed back (c_c < 0); the flap's lift is aft of the quarter chord, a
    nose-down moment (b_c < 0)."""
    k = strip_coefficients(2 * np.pi, 0.48, 0.8)
    assert k.c_w < 0 and k.c_c < 0 and k.b_c < 0 and k.a_c > 0


# --- the damping ratio on the V-g axis ------------------------------------------------------


@pytest.mark.parametrize("zeta", [0.0, 0.02, 0.3, 0.9])
def test_damping_ratio_is_that_of_a_known_oscillator(zeta):
    """x'' + 2 zeta w x' + w^2 x = 0 with w = 10 + V rad/s: zeta and f = w sqrt(1 - zeta^2) / 2 pi
    exactly, at every speed (catches a doubled or halved damping ratio, a frequency in rad/s)."""
    a = np.zeros((3, 2, 2))
    a[0, 0, 1] = 1.0
    a[0, 1, 0], a[1, 1, 0], a[2, 1, 0] = -100.0, -20.0, -1.0  # -(10 + V)^2
    a[0, 1, 1], a[1, 1, 1] = -20.0 * zeta, -2.0 * zeta  # -2 zeta (10 + V)
    model = AirspeedModel(
        a=a,
        b=np.zeros((3, 2, 1)),
        c=np.eye(2)[:1],
        d=np.zeros((1, 1)),
        states=("x", "x_dot"),
        inputs=("u",),
        outputs=("x",),
        state_groups=("x", "x"),
        energy_weights=np.ones(2),
    )
    speeds = np.linspace(0.0, 50.0, 11)
    result = sweep_model(model, speeds)
    w = 10 + speeds
    np.testing.assert_allclose(result.damping[:, 0], zeta, atol=1e-12)
    np.testing.assert_allclose(result.frequency_hz[:, 0], w * np.sqrt(1 - zeta**2) / (2 * np.pi), rtol=1e-12)


# --- the failed EMA's short-circuit damping ---------------------------------------------------


@pytest.mark.parametrize("short", [False, True])
def test_short_circuit_damping_is_the_hand_value(baseline, short):
    """Back-driven slowly (0.01 rad/s, far below the drive-train mode), the motor-off EMA is a
    damper N^2 (b_m + K_t^2/R) at the hinge: with the baseline 300^2 (1e-4 + 0.5^2/0.5) =
    45,009 N m s/rad shorted, 9 open (catches K_t/R for K_t^2/R, a missing N^2)."""
    failure = baseline.with_values({"failure.mode": "motor-off", "failure.damper": 0.0, "failure.short_circuit": short})
    drive = failed_drive(failure.ema, failure.failure)
    w = 0.01
    position = control.frequency_response(drive[0, 1], [w]).complex.ravel()[0]
    rate = control.frequency_response(drive[0, 2], [w]).complex.ravel()[0]
    torque = position + 1j * w * rate  # T for beta_act = exp(j w t)
    ema = baseline.ema
    expected = ema.reduction**2 * (ema.viscous_loss + (ema.torque_constant**2 / ema.winding_resistance if short else 0))
    assert -torque.imag / w == pytest.approx(expected, rel=1e-5)
    assert expected == pytest.approx(45009.0 if short else 9.0)


# --- the EMA's passivity target ---------------------------------------------------------------


def test_designed_ema_does_not_lag_above_its_passivity_frequency(baseline):
    """The loop design's passivity target, arg S >= 0 above passive_above_hz (3.5 Hz), holds on
    a fine grid between the NLP's own frequencies (and S lags just below it: the target binds)."""
    f_pass = baseline.ema.targets.passive_above_hz
    f = np.concatenate([np.linspace(f_pass, 60.0, 2000), np.logspace(np.log10(60.0), 3, 200)])
    phase = dynamic_stiffness(baseline, ("ema",), f).phase_deg("ema")
    assert phase.min() >= -0.05  # [deg]
    below = dynamic_stiffness(baseline, ("ema",), np.linspace(0.5, 0.8 * f_pass, 50)).phase_deg("ema")
    assert below.min() < -1.0


# --- the sweep's fast path is the interconnected model, both ways -----------------------------


FAILURES = {  # the failed EMA's three drive forms
    "declutched": {"failure.mode": "declutched"},
    "motor-off": {"failure.mode": "motor-off", "failure.short_circuit": False},
    "motor-off, shorted": {"failure.mode": "motor-off", "failure.short_circuit": True},
}


@pytest.mark.parametrize("actuator", ["spring", "ema", "sha", *FAILURES])
@pytest.mark.parametrize("speed", [0.0, 45.0, 90.0])
def test_fast_path_is_the_interconnected_model_state_by_state(baseline, actuator, speed):
    """With the states matched by name, A, B, C, D of the block algebra equal those of
    control.interconnect; and the poles pair one to one (an assignment, not a nearest match
    that could use one pole twice)."""
    design = baseline.with_values(FAILURES.get(actuator, {}))
    actuator = "ema-failed" if actuator in FAILURES else actuator
    sys = ase_lti(design, speed, actuator)
    model = ase_airspeed_model(design, actuator, gains=drive_gains(design, actuator))
    if actuator == "ema-failed":  # no loop is left: the surface command acts on nothing
        command = sys.input_labels.index("beta_cmd")
        assert not sys.B[:, command].any() and not sys.D[:, command].any()
    order = [sys.state_labels.index(name) for name in model.states]
    assert sorted(order) == list(range(sys.nstates))
    a_ss = sys.A[np.ix_(order, order)]
    scale = np.abs(a_ss).max()
    np.testing.assert_allclose(model.state_matrix(speed), a_ss, rtol=1e-12, atol=1e-12 * scale)
    np.testing.assert_allclose(model.input_matrix(speed), sys.B[order], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(model.c, sys.C[:, order], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(model.d, sys.D, rtol=1e-12, atol=1e-12)
    fast, ss = np.linalg.eigvals(model.state_matrix(speed)), sys.poles()
    distance = np.abs(fast[:, None] - ss[None, :])
    rows, cols = linear_sum_assignment(distance)
    assert np.all(distance[rows, cols] <= 1e-7 * np.maximum(np.abs(ss[cols]), 1.0))


# --- mode tracking by eigenvector, not by frequency -------------------------------------------


def test_tracking_keeps_each_mode_shape_where_frequencies_cross():
    """Three weakly coupled oscillators on their own coordinates whose frequencies cross twice:
    every tracked column keeps the same dominant coordinate at every speed (sorting by
    frequency would hand each column to another coordinate at each crossing)."""
    v = np.linspace(0.0, 10.0, 40)  # no grid point on a crossing, where the shapes mix
    w = np.stack([10 + v, 20 - v, 14 + 0 * v], axis=1)  # cross at V = 5 (1, 2), 4 (0, 2), 6 (1, 2)
    n = 3
    a = np.zeros((v.size, 2 * n, 2 * n))
    a[:, :n, n:] = np.eye(n)
    k = np.zeros((v.size, n, n))
    k[:, range(n), range(n)] = w**2
    k[:, 0, 1] = k[:, 1, 0] = k[:, 0, 2] = k[:, 2, 0] = k[:, 1, 2] = k[:, 2, 1] = 0.5  # weak coupling
    a[:, n:, :n] = -k
    a[:, n:, n:] = -0.02 * np.eye(n)
    lam, vec = np.linalg.eig(a)
    order = track_modes(lam, vec)
    shapes = np.abs(np.take_along_axis(vec[:, :n, :], order[:, None, :], axis=2))  # displacement part
    dominant = shapes.argmax(axis=1)  # (speeds, modes): the coordinate each tracked column lives on
    assert np.all(dominant == dominant[0])
    by_frequency = np.argsort(np.abs(lam.imag), axis=1)
    sorted_shapes = np.abs(np.take_along_axis(vec[:, :n, :], by_frequency[:, None, :], axis=2)).argmax(axis=1)
    assert not np.all(sorted_shapes == sorted_shapes[0])  # the case does tell the two apart


# --- results round-trip through their JSON and CSV ------------------------------------------


def test_gust_response_json_and_csv_hold_its_arrays(baseline):
    r = gust_response(baseline, 60.0, t_end=1.0)
    data = json.loads(json.dumps(r.to_json()))
    for name in ("t", "z_tip", "theta_tip", "beta"):
        np.testing.assert_allclose(data[name], getattr(r, name), rtol=0, atol=0)
    assert data["peaks"]["beta"] == r.beta[np.argmax(np.abs(r.beta))]
    rows = list(csv.DictReader(io.StringIO(r.to_csv())))
    assert len(rows) == r.t.size
    np.testing.assert_allclose([float(x["beta_rad"]) for x in rows], r.beta, rtol=1e-8, atol=1e-15)
    np.testing.assert_allclose([float(x["w_gust_m_per_s"]) for x in rows], r.w_gust, rtol=1e-8, atol=1e-12)


def test_lco_json_holds_every_cycle_and_each_linearly_unstable_speed(baseline):
    """Past the linear flutter speed there is no cycle, one null point flagged instead; points
    by increasing speed; each branch indexes the same cycles in the JSON as in the result."""
    design = baseline.with_values({"freeplay.gap_deg": 0.3})
    result = lco_analysis(design, actuator="spring", speeds=[90.0, 40.0, 60.0, 85.0])
    assert result.unstable_speeds == (85.0, 90.0)  # the spring's V_f is 82.2 m/s
    data = json.loads(json.dumps(result.to_json()))
    points = data["points"]
    assert [p["speed"] for p in points] == sorted(p["speed"] for p in points)
    assert len(points) == len(result.points) + 2
    flagged = [p for p in points if p["linearly_unstable"]]
    assert [p["speed"] for p in flagged] == [85.0, 90.0]
    for p in flagged:
        assert p["amplitude_ratio"] is p["amplitude_deg"] is p["frequency_hz"] is p["stable"] is None
    for branch, indices in zip(result.branches, data["branches"], strict=True):
        for i, j in zip(branch, indices, strict=True):
            held, written = result.points[i], points[j]
            assert written["speed"] == held.speed and written["amplitude_ratio"] == held.amplitude_ratio
            assert written["stable"] == held.stable and written["linearly_unstable"] is False


def test_lco_default_speeds_run_to_a_tenth_past_linear_flutter(baseline):
    """60 speeds from the sweep's lowest (at least 1 m/s) to 1.1 V_f, or to the sweep's top."""
    design = baseline.with_values({"sweep.v_min": 0.0, "sweep.v_max": 200.0})
    np.testing.assert_allclose(default_speeds(design, 80.0), np.linspace(1.0, 88.0, 60), rtol=1e-15)
    np.testing.assert_allclose(default_speeds(design, 190.0), np.linspace(1.0, 200.0, 60), rtol=1e-15)
    np.testing.assert_allclose(default_speeds(design, None), np.linspace(1.0, 200.0, 60), rtol=1e-15)
    later = design.with_values({"sweep.v_min": 20.0})
    assert default_speeds(later, 80.0)[0] == 20.0


def test_freeplay_nonlinearity_is_the_unit_dead_zone_by_default():
    """FreeplayNonlinearity(gap) is the dead zone of half-width gap/2 with unit stiffness beyond it:
    its output is x - delta sign(x) outside the gap, its describing function N(A/delta); with no
    gap it is the unit spring itself."""
    from aselin.models.freeplay import FreeplayNonlinearity

    gap = np.radians(0.4)
    f = FreeplayNonlinearity(gap)
    delta = gap / 2
    assert f(3 * delta) == pytest.approx(2 * delta) and f(-3 * delta) == pytest.approx(-2 * delta)
    assert f(0.5 * delta) == 0.0
    # N(2) = 1 - (2/pi)(asin(1/2) + (1/2) sqrt(3/4)) by hand
    assert f.describing_function(2 * delta) == pytest.approx(1 - (2 / np.pi) * (np.pi / 6 + np.sqrt(3) / 4), rel=1e-12)
    assert FreeplayNonlinearity(0.0).describing_function(1.0) == 1.0
    assert FreeplayNonlinearity(0.0, 3.0).describing_function(1.0) == 3.0


@pytest.mark.parametrize("gj", [1.0, 30.0, 2e6, 1e10])
@pytest.mark.parametrize("hinge", [0.6, 0.8, 0.95])
def test_reversal_speed_is_the_hand_solution_over_stiffness_and_hinge(literature, gj, hinge):
    """From a very soft wing (reversal below 1 m/s, rho V^2 < 1) to a very stiff one."""
    from aselin.analysis.static import reversal_speed

    from .conftest import reversal_speed_by_hand

    design = literature.with_values({"wing.GJ": gj, "control_surface.hinge": hinge})
    assert reversal_speed(design) == pytest.approx(reversal_speed_by_hand(design), rel=1e-9)


@pytest.mark.parametrize(("elastic_axis", "hinge"), [(0.1, 0.6), (0.1, 0.8), (0.1, 0.9), (0.2, 0.6)])
def test_reversal_exists_exactly_where_the_hand_solution_is_real(literature, elastic_axis, hinge):
    """V^2 = a_c GJ / (rho c^2 s^2 (a_c b_w / 6 - a_w b_c / 8)): with the elastic axis at 10 %
    chord and the hinge at 60-80 % the bracket is negative, the lift never reverses (None);
    at 90 %, or with the axis at 20 %, it does, at the hand value."""
    from aselin.analysis.static import reversal_speed

    from .conftest import reversal_speed_by_hand

    design = literature.with_values({"wing.elastic_axis": elastic_axis, "control_surface.hinge": hinge})
    k = strip_coefficients(design.aero.lift_slope, elastic_axis, hinge)
    if k.a_c * k.b_w / 6 - k.a_w * k.b_c / 8 < 0:
        assert reversal_speed(design) is None
    else:
        assert reversal_speed(design) == pytest.approx(reversal_speed_by_hand(design), rel=1e-9)


def test_the_flutter_sweep_reports_the_reversal_speed_by_hand(literature):
    from .conftest import reversal_speed_by_hand

    assert flutter_sweep(literature).reversal_speed == pytest.approx(reversal_speed_by_hand(literature), rel=1e-9)


def test_a_sweep_that_starts_past_an_instability_reports_it_at_its_first_speed(binary):
    """The binary wing flutters at 82.85 m/s and diverges at sqrt(6 GJ/(rho c^2 s^2 e a_w)) =
    173.57 m/s: swept from 100 m/s the flutter speed is 100 m/s (already unstable there) and the
    divergence is still located; swept from 180 m/s both are 180 m/s."""
    from aselin.analysis.flutter import flutter_sweep

    from .conftest import binary_divergence_speed

    analytic = binary_divergence_speed(binary)
    mid = flutter_sweep(binary, np.linspace(100.0, 200.0, 101))
    assert mid.unstable_at_v_min and mid.flutter_speed == 100.0
    assert mid.divergence_speed == pytest.approx(analytic, rel=1e-8)
    past = flutter_sweep(binary, np.linspace(180.0, 200.0, 21))
    assert past.unstable_at_v_min and past.divergence_speed == 180.0
    before = flutter_sweep(binary, np.linspace(0.0, 60.0, 61))
    assert not before.unstable_at_v_min and before.flutter_speed is None and before.divergence_speed is None


def test_a_sweep_is_titled_by_its_design_unless_told(binary):
    from aselin.analysis.flutter import flutter_sweep

    assert flutter_sweep(binary).title == binary.name == "binary"
    assert flutter_sweep(binary, title="mine").title == "mine"


@pytest.mark.parametrize("gain", [0.0, 1.0, -0.1, 1.5, float("nan")])
def test_gain_amplitude_has_no_amplitude_outside_the_open_unit_interval(gain):
    """N = 0 is every amplitude inside the gap and N = 1 none (an infinite one): no A/delta to give."""
    from aselin.errors import InputError
    from aselin.models.freeplay import gain_amplitude

    with pytest.raises(InputError):
        gain_amplitude(gain)


@pytest.mark.parametrize("gap", [-0.01, float("nan"), float("inf")])
def test_freeplay_nonlinearity_refuses_a_gap_that_is_not_one(gap):
    from aselin.errors import InputError
    from aselin.models.freeplay import FreeplayNonlinearity

    with pytest.raises(InputError):
        FreeplayNonlinearity(gap)
