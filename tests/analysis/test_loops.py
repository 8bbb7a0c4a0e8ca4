"""Loop design: the CasADi solution meets its targets when python-control checks it."""

from __future__ import annotations

import dataclasses
import json
import math
from types import SimpleNamespace

import casadi as ca
import control
import hypothesis
import hypothesis.strategies as st
import numpy as np
import pytest

from aselin import DesignError, load_design
from aselin.analysis.actuators import dynamic_stiffness, loop_root_loci
from aselin.analysis.loops import design_loops
from aselin.cli import main
from aselin.models.structure import surface_inertia
from aselin.synthesis.loops import CasadiOps, LoopProblem, NumpyOps, bench_plant, loop_models
from aselin.synthesis.margins import loop_margins

from ..conftest import DESIGNS

BASELINE = DESIGNS / "baseline.toml"


def test_designed_gains_meet_their_targets_within_2_percent(baseline):
    r = design_loops(baseline)
    t, a = r.targets, r.achieved
    assert r.solver_status in {"Solve_Succeeded", "Solved_To_Acceptable_Level"}
    assert a.speed_bandwidth_hz == pytest.approx(t.speed_bandwidth_hz, rel=0.02)
    assert a.position_bandwidth_hz == pytest.approx(t.position_bandwidth_hz, rel=0.02)
    assert a.speed_phase_margin_deg >= 0.98 * t.phase_margin_deg
    assert a.position_phase_margin_deg >= 0.98 * t.phase_margin_deg
    assert a.speed_max_sensitivity <= 1.02 * t.max_sensitivity
    assert a.closed_loop_min_damping > 0  # every closed-loop pole of the loaded EMA is stable


def test_nlp_and_python_control_agree_on_the_margins(baseline):
    # Two methods for the same figure: the NLP's own expression at its crossover, and
    # python-control's margin() on the assembled StateSpace.
    r = design_loops(baseline)
    assert r.predicted.speed_phase_margin_deg == pytest.approx(r.achieved.speed_phase_margin_deg, abs=0.05)
    assert r.predicted.position_phase_margin_deg == pytest.approx(r.achieved.position_phase_margin_deg, abs=0.05)
    assert r.predicted.speed_max_sensitivity == pytest.approx(r.achieved.speed_max_sensitivity, rel=1e-3)
    assert r.solver_status == "Solve_Succeeded" and r.iterations >= 1  # IPOPT's own report


def test_casadi_gradients_match_finite_differences(baseline):
    ema, load = baseline.ema, surface_inertia(baseline)
    problem = LoopProblem(bench_plant(ema, load), ema.reduction, ema.targets, ema.transmission_stiffness)
    wbs = 2 * np.pi * ema.targets.speed_bandwidth_hz
    z0 = problem.starts(ema, load, wbs)[0] + np.array([0.1, -0.2, 0.05, 0.02, -0.03])
    z = ca.SX.sym("z", 5)
    eq, ineq = problem.constraints(z, wbs, CasadiOps)
    g = ca.vertcat(*eq, *ineq)
    jac = np.array(ca.Function("constraint_jacobian", [z], [ca.jacobian(g, z)])(z0))
    value = np.array(ca.Function("constraints", [z], [g])(z0)).ravel()

    def numeric(zz):
        e, i = problem.constraints(zz, wbs, NumpyOps)
        return np.array([*e, *i], dtype=float)

    np.testing.assert_allclose(numeric(z0), value, rtol=1e-10, atol=1e-12)  # same equations, both namespaces
    h = 1e-6
    fd = np.column_stack([(numeric(z0 + h * e) - numeric(z0 - h * e)) / (2 * h) for e in np.eye(5)])
    # Central differences carry a truncation error ~h^2 (relative) and a round-off error
    # ~eps |g| / h (absolute): allow both, no more.
    roundoff = 1e-8 * (1.0 + np.abs(value))[:, None]
    assert np.all(np.abs(jac - fd) <= 1e-5 * np.abs(jac) + roundoff)


def test_infeasible_target_names_it_and_the_best_achievable():
    """The search on the real design (30-45 s, not marked slow so that the mutation run takes it):
    the quoted best is achievable; the fake-NLP tests below check that it is the largest."""
    # A speed loop faster than the drive-train antiresonance (~35 Hz) cannot have its first -3 dB
    # crossing there with 45 deg of phase margin.
    design = load_design(BASELINE, {"ema.targets.speed_bandwidth_hz": 60.0})
    with pytest.raises(DesignError) as info:
        design_loops(design)
    message = str(info.value)
    assert info.value.key == "ema.targets.speed_bandwidth_hz"
    assert "got 60.0, cannot be met" in message
    best = float(message.rsplit("about ", 1)[1].split(" Hz", maxsplit=1)[0])
    assert 15.0 < best < 35.0
    # ... and the best achievable, as quoted, is achievable.
    achieved = design_loops(load_design(BASELINE, {"ema.targets.speed_bandwidth_hz": best})).achieved
    assert achieved.speed_bandwidth_hz == pytest.approx(best, rel=0.02)


def test_given_gains_are_checked_not_designed(baseline, tmp_path):
    designed = design_loops(baseline)
    g = designed.gains
    with pytest.raises(DesignError, match=r"ema\.targets: expected exactly one of"):
        load_design(  # targets and gains both present
            BASELINE,
            {
                "ema.gains.speed_kp": g.speed_kp,
                "ema.gains.speed_ki": g.speed_ki,
                "ema.gains.position_kp": g.position_kp,
            },
        )
    text = BASELINE.read_text().split("[ema.targets]")
    rest = text[1].split("\n[sha]")[1]
    gains_table = (
        f"[ema.gains]\nspeed_kp = {g.speed_kp!r}\nspeed_ki = {g.speed_ki!r}\nposition_kp = {g.position_kp!r}\n"
    )
    path = tmp_path / "given.toml"
    path.write_text(text[0] + gains_table + "\n[sha]" + rest)
    r = design_loops(load_design(path))
    assert r.solver_status == "given"
    assert r.targets is None and r.predicted is None
    assert r.achieved == designed.achieved


def test_first_order_current_loop_needs_its_bandwidth(tmp_path):
    text = BASELINE.read_text().replace("current_bandwidth_hz = 500.0", "")
    (tmp_path / "d.toml").write_text(text)
    with pytest.raises(DesignError, match=r"ema\.current_bandwidth_hz: missing"):
        load_design(tmp_path / "d.toml")


def test_ideal_current_loop_designs_too(baseline):
    r = design_loops(baseline.with_values({"ema.current_loop": "ideal"}))
    assert r.achieved.speed_bandwidth_hz == pytest.approx(15.0, rel=0.02)


def test_loop_design_json_holds_its_gains_targets_and_figures(baseline):
    r = design_loops(baseline)
    data = json.loads(json.dumps(r.to_json()))
    assert data["gains"] == {
        "speed_kp": r.gains.speed_kp,
        "speed_ki": r.gains.speed_ki,
        "position_kp": r.gains.position_kp,
    }
    t = baseline.ema.targets
    assert data["targets"] == {
        "speed_bandwidth_hz": t.speed_bandwidth_hz,
        "position_bandwidth_hz": t.position_bandwidth_hz,
        "phase_margin_deg": t.phase_margin_deg,
        "max_sensitivity": t.max_sensitivity,
        "passive_above_hz": t.passive_above_hz,  # every target, since issue 12
        "min_flutter_speed": None,  # the flutter requirement, since issue 16: none here
        "min_damping": 0.0,
    }
    assert data["achieved"] == r.achieved.to_json()
    assert data["achieved"]["speed_bandwidth_hz"] == r.achieved.speed_bandwidth_hz
    assert data["solver"] == {"status": r.solver_status, "iterations": r.iterations}
    given = dataclasses.replace(r, targets=None, predicted=None, solver_status="given", iterations=0)
    assert given.to_json()["targets"] is None


def test_loops_json_contract(capsys):
    assert main(["loops", str(BASELINE), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"gains", "targets", "achieved", "solver"}
    assert set(out["gains"]) == {"speed_kp", "speed_ki", "position_kp"}
    assert set(out["achieved"]) == {
        "speed_bandwidth_hz",
        "position_bandwidth_hz",
        "speed_phase_margin_deg",
        "position_phase_margin_deg",
        "closed_loop_min_damping",
        "speed_max_sensitivity",  # the sensitivity peak, which the targets bound, since issue 12
        "flutter_speed",  # of the EMA on the wing, by the tracked sweep, since issue 16
        "speed_margins",  # every crossover of each loop, since issue 31
        "position_margins",
    }
    assert set(out["achieved"]["speed_margins"]) == {"gain_crossovers", "phase_crossovers"}
    assert set(out["achieved"]["speed_margins"]["gain_crossovers"][0]) == {
        "frequency_hz",
        "phase_deg",
        "phase_margin_deg",
        "rising",
    }
    assert set(out["achieved"]["position_margins"]["phase_crossovers"][0]) == {
        "frequency_hz",
        "gain_margin",
        "gain_margin_db",
    }
    assert set(out["solver"]) == {"status", "iterations"}
    assert out["targets"]["speed_bandwidth_hz"] == 15.0


def test_loops_table_and_missing_ema(capsys):
    assert main(["loops", str(BASELINE)]) == 0
    out = capsys.readouterr().out
    assert "speed-loop bandwidth" in out
    # every crossover, as the JSON holds them (test_every_crossover_is_python_controls)
    assert out.count("speed-loop 0 dB crossing") == 3 and out.count("position-loop 0 dB crossing") == 1
    assert "phase margin -130.6 deg" in out and "gain margin 18.64 (+25.4 dB)" in out
    assert "speed-loop -180 deg crossing              none        gain margin infinite" in out
    assert main(["loops", str(DESIGNS / "literature.toml")]) == 2
    assert "ema: missing" in capsys.readouterr().err


def test_stiffness_cli(capsys):
    assert main(["stiffness", str(BASELINE), "--json", "--actuator", "ema"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"frequency_hz", "ema"}
    assert len(out["frequency_hz"]) == len(out["ema"]["magnitude"]) == len(out["ema"]["phase_deg"])
    assert main(["stiffness", str(BASELINE)]) == 0
    text = capsys.readouterr().out
    assert "ema" in text and "sha" in text


def test_least_closed_loop_damping_is_python_controls(baseline):
    """The achieved least damping ratio is that of python-control's own damp() on the loaded EMA
    (every pole counts: none sits at the origin once the position loop is closed); the NLP
    predicts no damping (nan) and meets its bandwidths exactly (they are equality constraints)."""
    r = design_loops(baseline)
    models = loop_models(baseline, r.gains)
    _, zeta, poles = control.damp(models.loaded, doprint=False)
    assert np.min(np.abs(poles)) > 1.0  # [rad/s]
    assert r.achieved.closed_loop_min_damping == pytest.approx(float(np.min(zeta)), rel=1e-12)
    assert np.isnan(r.predicted.closed_loop_min_damping)
    assert r.predicted.speed_bandwidth_hz == r.targets.speed_bandwidth_hz
    assert r.predicted.position_bandwidth_hz == r.targets.position_bandwidth_hz


def test_given_gains_without_a_bandwidth_are_refused():
    """Gains so low that the position loop never reaches -3 dB (and the speed loop has no gain
    crossover) make no usable actuator: one error naming the figures that are not finite."""
    weak = {"ema.gains.speed_kp": 1e-9, "ema.gains.speed_ki": 1e-9, "ema.gains.position_kp": 1e-9}
    with pytest.raises(
        DesignError, match=r"ema\.gains: the loops these gains make have no finite position_bandwidth_hz"
    ):
        design_loops(load_design(DESIGNS / "baseline_gains.toml", weak))


def test_designed_ema_does_not_lag_above_its_passivity_frequency(baseline):
    """The loop design's passivity target, arg S >= 0 above passive_above_hz (3.5 Hz), holds on
    a fine grid between the NLP's own frequencies (and S lags just below it: the target binds)."""
    f_pass = baseline.ema.targets.passive_above_hz
    f = np.concatenate([np.linspace(f_pass, 60.0, 2000), np.logspace(np.log10(60.0), 3, 200)])
    phase = dynamic_stiffness(baseline, ("ema",), f).phase_deg("ema")
    assert phase.min() >= -0.05  # [deg]
    below = dynamic_stiffness(baseline, ("ema",), np.linspace(0.5, 0.8 * f_pass, 50)).phase_deg("ema")
    assert below.min() < -1.0


@hypothesis.settings(max_examples=300, deadline=None)
@hypothesis.given(
    x=st.floats(min_value=1e-3, max_value=1e4, allow_nan=False),
    step=st.sampled_from([0.01, 0.1, 1.0, 10.0]),
)
def test_a_quoted_best_value_is_rounded_down_never_up(x, step):
    """The best achievable value an infeasible target quotes is never above what was achieved: x
    rounded down to a multiple of the step, within one step of it (a whole step only where x lies
    within 1e-12 below a multiple), and to three significant digits the same way."""
    from aselin.synthesis.loops import _rounded_down, _three_digits

    down = _rounded_down(x, step)
    assert x - step * (1 + 1e-9) <= down <= x
    assert down / step == pytest.approx(round(down / step), abs=1e-6)
    digits = _three_digits(x)
    unit = 10.0 ** (math.floor(math.log10(x)) - 2)
    assert x - unit * (1 + 1e-9) <= digits <= x and float(f"{digits:.3g}") == pytest.approx(digits, rel=1e-12)


def test_quoted_values_by_hand():
    """32.04 m/s to 0.1 is 32.0 (32.04 / 0.1 = 320.3999... in binary), 79.96 is 79.9, 0.5 and 0.3
    stay (3 * 0.1 = 0.30000000000000004 is no step above 0.3); 12345 Hz to three digits is 12300,
    0.0012345 is 0.00123, 7.0 stays 7.0."""
    from aselin.synthesis.loops import _rounded_down, _three_digits

    assert [_rounded_down(x, 0.1) for x in (32.04, 79.96, 0.5, 0.3)] == [32.0, 79.9, 0.5, 0.3]
    assert [_three_digits(x) for x in (12345.0, 0.0012345, 7.0)] == pytest.approx([12300.0, 0.00123, 7.0], rel=1e-12)


EDGE = 23.7  # [Hz] the fake problem's largest feasible speed bandwidth


def _fake_search(monkeypatch, *, warm: bool, resolves_failing: int = 0, target: float = 60.0, edge: float = EDGE):
    """The best-bandwidth search on a fake NLP whose targets can be met up to ``edge`` Hz and that
    converges only from a start at its solution z(f) (a hard problem for IPOPT): with ``warm``,
    from the last feasible design scaled to the probe (z is built so that the scaling is exact)
    and not from the rigid-body guess; else from the rigid-body guess at the probe's bandwidth
    and not from the last design (the first solve lands on another local solution). The re-solves
    from every first guess fail the first ``resolves_failing`` times. (result, calls)."""
    from aselin.synthesis import loops

    def z(f: float) -> np.ndarray:  # K_p by the ratio, K_i by its square, the crossover by the ratio
        return np.array([np.log(f), 2 * np.log(f), 0.3, np.log(2 * np.pi * f), 0.7])

    def starts(ema, inertia, w):
        return [z(w / (2 * np.pi)) + (10.0 if warm else 0.0), z(w / (2 * np.pi)) + 3.0]

    calls = []

    def solve(problem, ema, inertia, f, starts=None, *, max_iter=None):
        assert max_iter == (None if starts is None else loops.PROBE_ITERATIONS)  # probes are capped, designs not
        calls.append((f, starts is None))
        if starts is None:  # the first design, or a re-solve of the answer: from every first guess
            resolves = sum(1 for _, every in calls[1:] if every)  # this one's number (0: the first design)
            ok = f <= edge and (resolves == 0 or resolves > resolves_failing)
            return z(f) + (0.0 if warm else 5.0), "", 0, ok
        return z(f), "", 0, f <= edge and any(np.allclose(s, z(f), rtol=0, atol=1e-9) for s in starts)

    monkeypatch.setattr(loops, "_solve", solve)
    problem = SimpleNamespace(
        targets=SimpleNamespace(position_bandwidth_hz=2.0, speed_bandwidth_hz=target), starts=starts
    )
    return loops._best_speed_bandwidth(problem, None, 1.0), calls


@pytest.mark.parametrize("warm", [True, False])
def test_the_best_bandwidth_search_closes_on_the_edge(monkeypatch, warm):
    """From 1.5 times the position bandwidth (3 Hz) to the 60 Hz target, seven halvings of log f
    close the bracket to 20^(1/128) (2.4 %) below the edge, each probe converging from the last
    design scaled to it or (the first design elsewhere, so for the first probe) from the rigid-body
    guess at its bandwidth; the answer is solved again
    from every first guess and returned as it is."""
    best, calls = _fake_search(monkeypatch, warm=warm)
    assert calls[0] == (3.0, True) and len(calls) == 1 + 7 + 1
    assert [every for _, every in calls[1:-1]] == [False] * 7 and calls[-1] == (best, True)
    assert EDGE / 20 ** (1 / 128) < best <= EDGE


def test_an_answer_that_fails_again_is_lowered_by_2_percent_steps(monkeypatch):
    """Where the answer's re-solve fails, it is lowered by 2 % until one succeeds; after ten
    failures, the first bandwidth (which every first guess met)."""
    found, _ = _fake_search(monkeypatch, warm=True)
    best, calls = _fake_search(monkeypatch, warm=True, resolves_failing=3)
    assert best == pytest.approx(found / 1.02**3, rel=1e-12) and len(calls) == 1 + 7 + 4
    best, calls = _fake_search(monkeypatch, warm=True, resolves_failing=99)
    assert best == 3.0 and len(calls) == 1 + 7 + 10


def test_a_target_at_most_the_first_bandwidth_has_no_best_and_one_below_the_edge_is_the_first(monkeypatch):
    """A speed target at or below 1.5 times the position bandwidth leaves nothing to search (None);
    an edge just above the first bandwidth (every probe infeasible) returns the first, unsolved again."""
    assert _fake_search(monkeypatch, warm=True, target=3.0) == (None, [])
    best, calls = _fake_search(monkeypatch, warm=True, edge=3.01)
    assert best == 3.0 and len(calls) == 1 + 7


def test_every_crossover_is_python_controls(baseline):
    """Each 0 dB and -180 deg crossing of both loops, bracketed on a grid and refined by Brent's
    method on the state-space response, equals python-control's stability_margins(returnall=True),
    which finds them as the roots of polynomials in w of the transfer function: a second method.
    python-control also lists w = 0 for the speed loop: the PI integrator's pole comes out of the
    eigenvalues at ~+1e-11 1/s, so L(0) is a huge negative number there (gain margin ~1e-15); that
    is no crossing at a frequency, and the only one left out of the comparison."""
    r = design_loops(baseline)
    models = loop_models(baseline, r.gains)
    for open_loop, margins in (
        (models.speed_open, r.achieved.speed_margins),
        (models.position_open, r.achieved.position_margins),
    ):
        gm, pm, _, w180, wc, _ = control.stability_margins(open_loop, returnall=True)
        at_zero = w180 == 0.0
        assert np.all(gm[at_zero] < 1e-10)  # the integrator's rounding, nothing else
        found = margins.phase_crossovers
        np.testing.assert_allclose([c.frequency_hz for c in found], w180[~at_zero] / (2 * np.pi), rtol=1e-7)
        np.testing.assert_allclose([c.gain_margin for c in found], gm[~at_zero], rtol=1e-7)
        found = margins.gain_crossovers
        np.testing.assert_allclose([c.frequency_hz for c in found], wc / (2 * np.pi), rtol=1e-7)
        np.testing.assert_allclose([c.phase_margin_deg for c in found], pm, atol=1e-6)
    speed = r.achieved.speed_margins
    # The speed loop falls through 0 dB at 12 Hz, and its drive-train resonance stands above 0 dB
    # again between 50 and 71 Hz; it never crosses -180 deg (its phase stays above -168 deg).
    assert [c.rising for c in speed.gain_crossovers] == [False, True, False]
    assert speed.phase_crossovers == ()
    # control.margin quotes the least of them: the achieved phase margin
    assert speed.least_phase_margin_deg == pytest.approx(r.achieved.speed_phase_margin_deg, abs=1e-9)


def test_crossovers_of_a_loop_known_in_closed_form():
    """L = K/(s(s+1)(s+2)) with K = 2 (the textbook third-order loop, e.g. Ogata, Modern Control
    Engineering, root-locus and Bode chapters): arg L = -180 deg where w^2 = 2, |L| = K/6 there, a
    gain margin of 6/K = 3; |L| = 1 where x = w^2 solves x (x + 1)(x + 4) = K^2, and the phase
    margin is 90 deg - atan(w) - atan(w/2)."""
    margins = loop_margins(control.ss(control.tf([2.0], [1.0, 3.0, 2.0, 0.0])))
    (phase,) = margins.phase_crossovers
    assert phase.frequency_hz == pytest.approx(math.sqrt(2) / (2 * math.pi), rel=1e-9)
    assert phase.gain_margin == pytest.approx(3.0, rel=1e-9)
    assert phase.gain_margin_db == pytest.approx(20 * math.log10(3.0), rel=1e-9)
    x = max(r.real for r in np.roots([1.0, 5.0, 4.0, -4.0]) if abs(r.imag) < 1e-12 and r.real > 0)
    w = math.sqrt(x)
    (gain,) = margins.gain_crossovers
    assert gain.frequency_hz == pytest.approx(w / (2 * math.pi), rel=1e-9)
    assert gain.phase_margin_deg == pytest.approx(90 - math.degrees(math.atan(w) + math.atan(w / 2)), abs=1e-7)
    assert not gain.rising


@pytest.mark.parametrize(
    ("num", "den"),
    [
        ([1.0, 0.5], [1.0, 0.0, 1.0]),  # an undamped pair on the imaginary axis: L infinite at 1 rad/s
        ([1.0, 2.0], [1.0, 0.0, 4.0, 0.0]),  # an integrator, an undamped pair and a zero at |s| = 2 (on the grid)
        ([2.0], [1.0, 0.2, 1.0, 0.0]),  # a lightly damped pair: the -180 deg crossing at its peak, GM 0.1
        ([1.0], [1.0, 0.0, 0.0]),  # a double integrator: arg L = 180 deg at every frequency, |L| = 1 at 1 rad/s
    ],
)
def test_crossovers_of_loops_with_roots_on_the_imaginary_axis_are_python_controls(num, den):
    """Where L is unbounded (poles on the imaginary axis) the grid leaves those frequencies out, and
    Im L changing sign through a pole is no -180 deg crossing; python-control's polynomial roots
    are the second method (its w = 0 entries, at an integrator, left aside as above)."""
    margins = loop_margins(control.ss(control.tf(num, den)))
    gm, pm, _, w180, wc, _ = control.stability_margins(control.tf(num, den), returnall=True)
    np.testing.assert_allclose([2 * np.pi * c.frequency_hz for c in margins.gain_crossovers], wc, rtol=1e-8)
    np.testing.assert_allclose([c.phase_margin_deg for c in margins.gain_crossovers], pm, atol=1e-6)
    at = w180 > 0
    np.testing.assert_allclose([2 * np.pi * c.frequency_hz for c in margins.phase_crossovers], w180[at], rtol=1e-8)
    np.testing.assert_allclose([c.gain_margin for c in margins.phase_crossovers], gm[at], rtol=1e-8)


def test_the_position_locus_leaves_the_left_half_plane_at_its_gain_margin(baseline):
    """Two methods: the root locus's eigenvalues cross the imaginary axis at the multiple of the
    gain that the frequency response's -180 deg crossing gives, at that crossing's frequency. The
    speed loop, without a -180 deg crossing, stays in the left half-plane for every k > 0; its
    integrator at k = 0 sits on the imaginary axis (marginal), not in the right half-plane."""
    speed, position = loop_root_loci(baseline)
    (crossing,) = design_loops(baseline).achieved.position_margins.phase_crossovers
    unstable = position.unstable.any(axis=1)
    first = int(np.argmax(unstable))
    assert not unstable[:first].any() and position.gains[first - 1] < crossing.gain_margin <= position.gains[first]
    roots = position.loci[first][position.unstable[first]]
    assert np.max(np.abs(roots.imag)) / (2 * np.pi) == pytest.approx(crossing.frequency_hz, rel=0.01)
    assert not speed.unstable.any()
    assert speed.marginal[0].sum() == 1 and not speed.marginal[1:].any()
    assert abs(speed.loci[0][speed.marginal[0]][0]) < 1e-9  # at s = 0
