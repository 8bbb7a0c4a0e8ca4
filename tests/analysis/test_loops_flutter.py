"""Issue 16: the loops designed for flutter. The flutter requirement's exact derivatives against
central differences, the constrained design checked by the independent tracked sweep and by
python-control, and an infeasible requirement refused with the best achievable flutter speed."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from aselin import DesignError
from aselin.analysis.flutter import flutter_sweep
from aselin.analysis.loops import design_loops
from aselin.cli import main
from aselin.synthesis.flutter_constraint import _matrices, damping_on_grid, flutter_constraint
from aselin.synthesis.loops import _meets, with_given_gains

from ..conftest import DESIGNS

BASELINE = DESIGNS / "baseline.toml"


def _x(design, top: float) -> np.ndarray:
    g = design_loops(design).gains
    return np.array([np.log(g.speed_kp), np.log(g.speed_ki), np.log(g.position_kp), top])


def test_the_state_matrix_is_affine_in_each_gain(baseline):
    """Why one central difference per gain is an exact dA/dp: the second difference of A in each
    gain, at steps of +-30 %, vanishes to round-off (the loop law has no gain times itself)."""
    p = np.exp(_x(baseline, 80.0)[:3])
    a = _matrices(baseline, p)
    for j in range(3):
        up, down = p.copy(), p.copy()
        up[j] *= 1.3
        down[j] *= 0.7
        assert np.abs(_matrices(baseline, up) + _matrices(baseline, down) - 2 * a).max() < 1e-12 * np.abs(a).max()


@pytest.mark.parametrize("aero", ["quasi-steady", "theodorsen"])
def test_the_flutter_constraints_derivatives_are_its_central_differences(baseline, aero):
    """The callback's Jacobian (left and right eigenvectors) against central differences of its
    values, on every grid speed, for the three log gains and the top speed (Theodorsen: with the
    wake's lag states in the model)."""
    design = baseline.with_values({"aero.model": aero})
    x = _x(design, 80.0 if aero == "quasi-steady" else 110.0)
    exact = damping_on_grid(design, x).jacobian
    fd = np.empty_like(exact)
    # A step of 1e-4: the differences' truncation error is O(h^2) = 1e-8 relative, while the
    # eigenvalues' round-off (near-coalescent pairs amplify it) is divided by h: at 1e-6 it reached
    # 6e-4 relative at 33 m/s with numpy 2.4's LAPACK, where 1e-4 and 1e-5 agree with the exact
    # values to 3e-6.
    for j in range(4):
        h = np.zeros(4)
        h[j] = 1e-4 * (1.0 if j < 3 else x[3])
        up = damping_on_grid(design, x + h, derivatives=False).zeta
        down = damping_on_grid(design, x - h, derivatives=False).zeta
        fd[:, j] = (up - down) / (2 * h[j])
    np.testing.assert_allclose(exact, fd, rtol=1e-4, atol=1e-6 * np.abs(exact).max())
    assert np.abs(exact).max() > 1e-3  # the damping does depend on the gains and the speed
    # The same Jacobian reaches IPOPT through CasADi's own differentiation of the callback.
    f = flutter_constraint(design)
    z = ca.MX.sym("x", 4)
    np.testing.assert_array_equal(np.array(ca.Function("j", [z], [ca.jacobian(f(z), z)])(x)), exact)


def test_the_callback_of_any_grid_is_that_grids_damping_and_jacobian(baseline):
    """The CasADi function of a 9-point grid (not the NLP's GRID_POINTS) gives that grid's zeta_min
    and, through CasADi's differentiation, its exact Jacobian: the grid size reaches both callbacks."""
    x = _x(baseline, 80.0)
    grid = damping_on_grid(baseline, x, points=9)
    f = flutter_constraint(baseline, points=9)
    z = ca.MX.sym("x", 4)
    np.testing.assert_array_equal(np.array(f(x)).ravel(), grid.zeta)
    np.testing.assert_array_equal(np.array(ca.Function("j", [z], [ca.jacobian(f(z), z)])(x)), grid.jacobian)
    assert grid.zeta.shape == (9,) and grid.speeds[-1] == 80.0


def test_the_requirement_is_the_emas_whatever_actuator_the_hinge_flies(baseline):
    """The EMA's loops are designed for flutter on the EMA-held wing even where the design's
    hinge.actuator is another (a study of the SHA hinge with the EMA's targets): the same grid."""
    x = _x(baseline, 80.0)
    sha = baseline.with_values({"hinge.actuator": "sha"})
    np.testing.assert_array_equal(
        damping_on_grid(sha, x, derivatives=False).zeta, damping_on_grid(baseline, x, derivatives=False).zeta
    )


def test_the_least_damping_grid_is_the_sweeps(baseline):
    """Independent of the NLP: zeta_min on the grid changes sign where the tracked sweep of the
    same gains finds flutter (baseline EMA, 77.53 m/s)."""
    design = baseline
    flutter = flutter_sweep(design, actuator="ema").flutter_speed
    # A top of 2.01 V_f keeps grid points off V_f itself, where zeta_min is round-off either side of 0.
    grid = damping_on_grid(design, _x(design, 2.01 * flutter), points=401, derivatives=False)
    i = np.argmax(grid.zeta < 0)
    assert i > 0
    v0, v1, z0, z1 = grid.speeds[i - 1], grid.speeds[i], grid.zeta[i - 1], grid.zeta[i]
    crossing = v0 - z0 * (v1 - v0) / (z1 - z0)  # zeta_min is smooth across flutter: linear between grid points
    assert crossing == pytest.approx(flutter, abs=0.01)


def test_a_flutter_requirement_is_met_on_the_independent_sweep(baseline):
    """min_flutter_speed = 79 m/s (the plain design flutters at 77.5): the designed gains' flutter
    speed by the ordinary tracked sweep is at or above it, the bandwidths within 2 % of their
    targets and the margins above their floors in python-control; the integral gain pays."""
    plain = design_loops(baseline)
    r = design_loops(baseline.with_values({"ema.targets.min_flutter_speed": 79.0}))
    t, a = r.targets, r.achieved
    assert plain.achieved.flutter_speed < 79.0 <= a.flutter_speed < 79.5
    given = with_given_gains(baseline, r.gains)
    swept = flutter_sweep(given, actuator="ema")
    assert swept.flutter_speed == pytest.approx(a.flutter_speed, rel=1e-9)
    assert a.speed_bandwidth_hz == pytest.approx(t.speed_bandwidth_hz, rel=0.02)
    assert a.position_bandwidth_hz == pytest.approx(t.position_bandwidth_hz, rel=0.02)
    assert min(a.speed_phase_margin_deg, a.position_phase_margin_deg) >= 0.98 * t.phase_margin_deg
    assert a.speed_max_sensitivity <= 1.02 * t.max_sensitivity
    assert r.gains.speed_ki < plain.gains.speed_ki


@pytest.mark.slow
def test_a_damping_requirement_holds_on_the_independent_sweep(baseline):
    """min_damping = 0.005 up to 70 m/s (the plain gains damp the bending mode only 0.001 at rest):
    every oscillatory root of the tracked sweep of the designed gains, 400 speeds from 0 to 70 m/s,
    is damped at least 0.005."""
    required = {"ema.targets.min_flutter_speed": 70.0, "ema.targets.min_damping": 0.005}
    r = design_loops(baseline.with_values(required))
    given = with_given_gains(baseline, r.gains)
    sweep = flutter_sweep(given, np.linspace(0.0, 70.0, 400), actuator="ema")
    assert np.nanmin(np.where(sweep.modes.imag != 0, sweep.damping, np.nan)) >= 0.005
    plain = flutter_sweep(baseline, np.linspace(0.0, 70.0, 400), actuator="ema")
    assert np.nanmin(np.where(plain.modes.imag != 0, plain.damping, np.nan)) < 0.002


def test_a_met_requirement_leaves_the_plain_design(baseline):
    """70 m/s is met by the plain gains (77.53): kept as they are. Whether they meet it is read on
    401 speeds, so a requirement just above their flutter speed (77.6 m/s, between two speeds of a
    1 m/s grid) is not taken as met, one just below (77.4) is."""
    plain = design_loops(baseline)
    r = design_loops(baseline.with_values({"ema.targets.min_flutter_speed": 70.0}))
    assert r.gains == plain.gains and r.achieved.flutter_speed == plain.achieved.flutter_speed
    z = _x(baseline, 0.0)[:3]
    assert _meets(baseline, z, 77.4, 0.0) and not _meets(baseline, z, 77.6, 0.0)  # 77.53 +- 0.1 %


def test_an_infeasible_requirement_exits_2_with_the_best_achievable(baseline, capsys):
    """82.2 m/s (the spring's flutter speed) cannot be met at 3 Hz: one line naming the key,
    the targets held and the best achievable (79.9 m/s, with the speed loop's integral gone)."""
    args = ["loops", str(BASELINE), "--set", "ema.targets.min_flutter_speed=82.2"]
    assert main(args) == 2
    # one line, besides the progress lines a loaded machine's slow solve prints after 10 s
    err = "\n".join(line for line in capsys.readouterr().err.splitlines() if "still running" not in line)
    assert err.count("\n") == 0 and "ema.targets.min_flutter_speed: got 82.2, cannot be met" in err
    best = float(err.split("achievable is about ")[1].split(" m/s")[0])
    assert 77.5 < best < 82.2
    feasible = design_loops(baseline.with_values({"ema.targets.min_flutter_speed": best - 0.1}))
    assert feasible.achieved.flutter_speed >= best - 0.1


def test_min_damping_needs_a_min_flutter_speed():
    from aselin import load_design

    with pytest.raises(DesignError, match=r"min_damping: got 0\.01, expected it with min_flutter_speed"):
        load_design(BASELINE, overrides={"ema.targets.min_damping": 0.01})
