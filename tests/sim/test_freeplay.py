"""The nonlinear simulation with freeplay (sim.freeplay): energy, switching, the DF against it, the EMA's limits."""

from __future__ import annotations

import json

import numpy as np
import pytest

from aselin import gust_response, load_design
from aselin.analysis.lco import (
    lco_analysis,
)
from aselin.cli import main
from aselin.models.freeplay import deadzone
from aselin.models.structure import structure_matrices
from aselin.sim.freeplay import simulate_freeplay

from ..conftest import DESIGNS


def test_simulated_cycle_scales_with_the_gap(literature):
    # No preload and no gust: the freeplay is homogeneous, the response scales with delta exactly.
    responses = []
    for gap in (0.3, 0.6):
        design = literature.with_values({"freeplay.gap_deg": gap})
        responses.append(simulate_freeplay(design, 60.0, beta0=4 * design.freeplay.half_gap, t_end=8.0))
    small, large = responses
    np.testing.assert_allclose(large.beta, 2 * small.beta, rtol=1e-7, atol=1e-12)
    assert large.lco.amplitude_ratio == pytest.approx(small.lco.amplitude_ratio, rel=1e-7)
    np.testing.assert_allclose(large.switches, small.switches, atol=1e-9)


def test_energy_is_conserved_across_switchings_at_rest_without_damping(literature):
    """V = 0 and no aerodynamics: only inertia, the wing's stiffness and the hinge spring with its
    gap. The total energy must stay constant however often the gap opens and closes."""
    design = literature.with_values({"freeplay.gap_deg": 1.0, "aero.aerodynamic_damping": False})
    delta = design.freeplay.half_gap
    r = simulate_freeplay(design, 0.0, beta0=6 * delta, t_end=6.0, dt=1e-3)
    assert r.switches.size > 40
    wm = structure_matrices(design, hinge_spring=False)
    k = design.control_surface.stiffness_per_span * design.wing.semi_span
    index = [r.state_labels.index(f"wing_{name}") for name in ("q_b", "q_t", "q_beta")]
    q = r.states[:, index].T
    q_dot = r.states[:, [r.state_labels.index(f"wing_{name}_dot") for name in ("q_b", "q_t", "q_beta")]].T
    kinetic = 0.5 * np.einsum("it,ij,jt->t", q_dot, wm.mass, q_dot)
    strain = 0.5 * np.einsum("it,ij,jt->t", q, wm.stiffness, q) + 0.5 * k * deadzone(r.beta, delta) ** 2
    energy = kinetic + strain
    assert np.ptp(energy) < 1e-9 * energy.mean()


def test_switching_instants_do_not_depend_on_the_sampling_step(literature):
    design = literature.with_values({"freeplay.gap_deg": 0.3})
    beta0 = 4 * design.freeplay.half_gap
    coarse = simulate_freeplay(design, 55.0, beta0=beta0, t_end=3.0, dt=4e-3)
    fine = simulate_freeplay(design, 55.0, beta0=beta0, t_end=3.0, dt=5e-4)
    assert coarse.switches.size == fine.switches.size > 20
    np.testing.assert_allclose(coarse.switches, fine.switches, atol=1e-9)


def test_a_vanishing_gap_gives_the_linear_gust_response(baseline):
    # The piecewise-linear machinery against python-control's linear forced_response.
    design = baseline.with_values({"freeplay.gap_deg": 1e-9})
    nonlinear = simulate_freeplay(design, 60.0, gust_amplitude=10.0, t_end=2.0, dt=2e-3)
    # forced_response interpolates the input linearly between samples: sample it 10 times finer.
    linear = gust_response(baseline, 60.0, amplitude=10.0, t_end=2.0, dt=2e-4)
    for name in ("z_tip", "beta"):
        reference = getattr(linear, name)[::10]
        np.testing.assert_allclose(getattr(nonlinear, name), reference, atol=1e-5 * np.abs(reference).max())


def _third_harmonic_ratio(amplitude_ratio: float) -> float:
    """|b3 / b1| of the freeplay torque deadzone(A sin t) by quadrature: the harmonic the
    describing function leaves out, against the one it keeps (independent of its formula)."""
    t = np.linspace(0.0, 2 * np.pi, 20001)[:-1]
    y = deadzone(amplitude_ratio * np.sin(t), 1.0)
    return abs(np.mean(y * np.sin(3 * t)) / np.mean(y * np.sin(t)))


def _harmonic(t: np.ndarray, x: np.ndarray, frequency_hz: float) -> float:
    """Amplitude of the harmonic of ``x`` at ``frequency_hz`` by least squares (with a mean)."""
    w = 2 * np.pi * frequency_hz * t
    basis = np.column_stack([np.sin(w), np.cos(w), np.ones_like(t)])
    c = np.linalg.lstsq(basis, x, rcond=None)[0]
    return float(np.hypot(c[0], c[1]))


def _fundamental(t: np.ndarray, x: np.ndarray, frequency_hz: float) -> float:
    """Amplitude of the fundamental of ``x``: its largest harmonic within 3 % of ``frequency_hz``
    (a rattling motion's zero-crossing frequency is off by up to a percent, and over a window of
    a hundred periods a harmonic taken a percent off its frequency loses most of its amplitude)."""
    return max(_harmonic(t, x, f) for f in frequency_hz * np.linspace(0.97, 1.03, 121))


@pytest.mark.parametrize(("actuator", "speed"), [("spring", 58.0), ("ema", 56.0), ("sha", 53.0)])
def test_df_excursion_past_the_gap_at_small_amplitudes(baseline, actuator, speed):
    """Mid-range speeds, A/delta of 1.1 to 1.2: the DF's excursion past the gap, A/delta - 1,
    within a factor 3 of the simulated one (measured: 0.36 to 0.48 of it, docs/reference.md).

    The tolerance is the method's, not slack: at these amplitudes the freeplay torque's third
    harmonic is 75 % or more of the fundamental the single-harmonic balance keeps (asserted
    below), so the DF is an order-of-magnitude estimate of the excursion, though its amplitude
    A/delta is within 12 %. The test fails for a wrong gap (delta for 2 delta halves or doubles
    the excess) or a cycle that the simulation does not find."""
    design = baseline.with_values({"freeplay.gap_deg": 0.3})
    delta = design.freeplay.half_gap
    df = [p for p in lco_analysis(design, actuator=actuator, speeds=[speed]).points if p.stable]
    assert len(df) == 1
    cycles = [simulate_freeplay(design, speed, actuator=actuator, beta0=r * delta, t_end=30.0).lco for r in (2, 16)]
    sim = max((c for c in cycles if c.settled), key=lambda c: c.amplitude_ratio)
    assert _third_harmonic_ratio(df[0].amplitude_ratio) > 0.75
    assert 1 / 3 < (df[0].amplitude_ratio - 1) / (sim.amplitude_ratio - 1) < 3
    assert df[0].amplitude_ratio == pytest.approx(sim.amplitude_ratio, rel=0.12)
    # The simulated cycle's period (up-crossings with hysteresis; its relative rotation has a strong
    # second harmonic for the spring): the DF's frequency climbs towards the flutter mode's with V,
    # the simulated one stays near 4.2 Hz, so by 58 m/s the spring's DF is 19 % high (measured);
    # the EMA and the SHA, whose DF branch climbs later, are within 12 % here.
    if actuator == "spring":
        assert 1.12 < df[0].frequency_hz / sim.frequency_hz < 1.3
    else:
        assert df[0].frequency_hz == pytest.approx(sim.frequency_hz, rel=0.12)


@pytest.mark.slow
@pytest.mark.parametrize("actuator", ["sha", "spring"])
def test_df_excursion_past_the_gap_near_flutter(baseline, actuator):
    """At 0.985 V_f the cycle is large (A/delta about 1.9) and the DF's excursion past the gap
    agrees with the simulation's within the third harmonic the DF leaves out, |b3/b1| = 0.38
    at that amplitude: the DF's error is of the order of what it neglects. Measured: SHA -5 %,
    spring +6 % on A/delta - 1 (the spring's motion rattles: its fundamental is taken at the
    frequency, within 3 % of the zero crossings', where it is largest).

    The simulated amplitude is that of the fundamental of Delta (what the DF's A is), over the
    last 20 s of 100 s started just outside the DF cycle; the half peak-to-peak amplitude is
    larger (2.2 and 2.7 delta), as the surface rattles in the gap at the peaks."""
    design = baseline.with_values({"freeplay.gap_deg": 0.3})
    delta = design.freeplay.half_gap
    vf = lco_analysis(design, actuator=actuator, speeds=[40.0]).linear_flutter_speed
    speed = 0.985 * vf
    df = max(
        (p for p in lco_analysis(design, actuator=actuator, speeds=[speed]).points if p.stable),
        key=lambda p: p.amplitude_ratio,
    )
    r = simulate_freeplay(design, speed, actuator=actuator, beta0=1.2 * df.amplitude_ratio * delta, t_end=100.0)
    late = r.t > 80.0
    sim = _fundamental(r.t[late], r.relative[late], r.lco.frequency_hz) / delta
    assert r.lco.frequency_hz == pytest.approx(df.frequency_hz, rel=0.02)
    tolerance = _third_harmonic_ratio(df.amplitude_ratio)
    assert 0.3 < tolerance < 0.45
    assert (df.amplitude_ratio - 1) / (sim - 1) == pytest.approx(1.0, abs=tolerance)


def test_simulate_nonlinear_cli(capsys):
    args = ["simulate", str(DESIGNS / "literature.toml"), "--speed", "60", "--nonlinear", "--beta0-deg", "0.6"]
    assert main([*args, "--set", "freeplay.gap_deg=0.3", "--t-end", "10", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"t", "z_tip", "theta_tip", "beta", "peaks", "lco", "linearly_unstable", "beyond_model"}
    assert set(out["lco"]) == {"settled", "amplitude_ratio", "amplitude_deg", "frequency_hz", "decaying"}
    assert out["linearly_unstable"] is False and out["beyond_model"] is False
    assert out["lco"]["amplitude_ratio"] > 1.0
    assert out["lco"]["amplitude_deg"] == pytest.approx(out["lco"]["amplitude_ratio"] * 0.15, rel=1e-9)
    assert main([*args]) == 2  # no gap in the design file
    assert "freeplay.gap_deg" in capsys.readouterr().err


def test_freeplay_key_on_both_shipped_designs():
    for name in ("literature", "baseline"):
        assert load_design(DESIGNS / f"{name}.toml").freeplay.gap_deg == 0.0


def test_ema_limit_use_is_measured_and_scales_with_the_gap(baseline):
    # Homogeneity again: from beta0 = 4 delta the commands scale with the gap, so their use of
    # the limits does too; the spring has no limits to report.
    uses = []
    for gap in (0.3, 0.6):
        design = baseline.with_values({"freeplay.gap_deg": gap})
        r = simulate_freeplay(design, 60.0, beta0=4 * design.freeplay.half_gap, t_end=3.0)
        uses.append(np.array(r.limit_use))
    np.testing.assert_allclose(uses[1], 2 * uses[0], rtol=1e-6)
    assert uses[0].min() > 0
    spring = simulate_freeplay(
        baseline.with_values({"freeplay.gap_deg": 0.3}), 60.0, actuator="spring", beta0=0.01, t_end=1.0
    )
    assert spring.limit_use is None and not spring.limits_reached


def test_sine_command_through_freeplay_makes_odd_harmonics(baseline):
    # The wing at rest follows a 2 Hz command through the EMA. With a vanishing gap the system
    # is linear and the 3rd harmonic is absent; with 0.3 deg it appears.
    def third_harmonic(gap):
        design = baseline.with_values({"freeplay.gap_deg": gap})
        r = simulate_freeplay(design, 0.0, command_amplitude=np.radians(0.3), command_frequency_hz=2.0, t_end=16.0)
        late = r.t >= 8.0
        from aselin.analysis.gust import amplitude_spectrum

        s = amplitude_spectrum(r.t[late], r.beta[late], unit="rad")
        at = [s.amplitude[np.argmin(np.abs(s.frequency_hz - f))] for f in (2.0, 6.0)]
        return at[1] / at[0]

    assert third_harmonic(1e-9) < 1e-3
    assert third_harmonic(0.3) > 1e-2


# --- the EMA's saturations ---------------------------------------------------------------


def _held_runs(mask: np.ndarray) -> list[slice]:
    """Index ranges where ``mask`` holds throughout."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    return [slice(a, b) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def test_speed_limit_makes_the_surface_rate_limited(baseline):
    # 1 rad at 0.5 Hz asks 3.1 rad/s of the surface; the EMA's 628 rad/s at the motor is
    # 628/300 = 2.093 rad/s at the surface. While the speed command is held at its limit the
    # surface moves at that rate (the mean slope of beta over each held run: the drive-train
    # mode rides on it) and follows a triangle, not the sine.
    design = baseline.with_values({"freeplay.gap_deg": 1e-6})
    r = simulate_freeplay(design, 0.0, command_amplitude=1.0, command_frequency_hz=0.5, t_end=4.0, dt=1e-3)
    limit = design.ema.speed_limit
    held = np.abs(r.commands[:, 1]) >= limit * (1 - 1e-12)
    runs = [s for s in _held_runs(held) if s.stop - s.start > 300]
    assert len(runs) >= 3
    for s in runs:
        inner = slice(s.start + 50, s.stop - 50)
        slope = np.polyfit(r.t[inner], r.beta[inner], 1)[0]
        assert abs(slope) == pytest.approx(limit / design.ema.reduction, rel=0.01)
    linear = simulate_freeplay(
        design, 0.0, command_amplitude=1.0, command_frequency_hz=0.5, t_end=4.0, dt=1e-3, saturate=False
    )
    rate = linear.states[:, linear.state_labels.index("wing_q_beta_dot")]
    assert np.abs(rate).max() > 1.4 * limit / design.ema.reduction
    assert not linear.saturated and r.saturated


def test_applied_commands_and_current_stay_within_the_limits(baseline):
    # The design gust at V_D through 1 deg of gap with the current limit halved: the raw demand
    # passes both limits, the applied commands and the motor current (a first-order lag of the
    # command) never do.
    design = baseline.with_values({"freeplay.gap_deg": 1.0, "ema.current_limit": 20.0})
    r = simulate_freeplay(design, 65.0, gust_amplitude=10.0, t_end=3.0)
    assert r.limits_reached and r.limit_use[0] > 1.5
    ema = design.ema
    assert np.abs(r.commands[:, 0]).max() <= ema.current_limit * (1 + 1e-12)
    assert np.abs(r.commands[:, 1]).max() <= ema.speed_limit * (1 + 1e-12)
    current = r.states[:, r.state_labels.index("ema_ema_mechanics_i")]
    assert np.abs(current).max() <= ema.current_limit * (1 + 1e-9)
    # The limited actuator gives way: the surface is blown further than by the linear loops.
    linear = simulate_freeplay(design, 65.0, gust_amplitude=10.0, t_end=3.0, saturate=False)
    assert np.abs(r.beta).max() > 1.2 * np.abs(linear.beta).max()


def test_limits_out_of_reach_change_nothing(baseline):
    design = baseline.with_values({"freeplay.gap_deg": 1.0})
    saturated = simulate_freeplay(design, 65.0, gust_amplitude=10.0, t_end=2.0)
    assert not saturated.limits_reached
    linear = simulate_freeplay(design, 65.0, gust_amplitude=10.0, t_end=2.0, saturate=False)
    np.testing.assert_array_equal(saturated.states, linear.states)


def test_limit_switching_does_not_depend_on_the_sampling_step(baseline):
    # Every limit crossing is root-found on the exact solution, like the gap edges: the states
    # at the common instants agree whatever the step.
    design = baseline.with_values({"freeplay.gap_deg": 1.0, "ema.current_limit": 20.0})
    coarse = simulate_freeplay(design, 65.0, gust_amplitude=10.0, t_end=2.0, dt=4e-3)
    fine = simulate_freeplay(design, 65.0, gust_amplitude=10.0, t_end=2.0, dt=5e-4)
    assert coarse.limits_reached
    assert coarse.switches.size == fine.switches.size > 40
    np.testing.assert_allclose(coarse.switches, fine.switches, atol=1e-9)
    scale = np.abs(fine.states).max(axis=0)
    np.testing.assert_allclose(coarse.states / scale, fine.states[::8] / scale, atol=1e-8)


def test_the_sections_flap_freeplay_settles_on_the_describing_functions_cycle(conner):
    """Conner et al.'s section (issue 14) with its 4.24 deg flap freeplay at 20 m/s, below its linear
    flutter speed: the DF predicts two stable cycles (5.7 and 11.5 Hz); the exact piecewise-linear
    simulation, started from 2 and 8 half-gaps, settles on the 11.5 Hz one whichever the start.
    Two methods: the frequency agrees to 1 % (the DF's first harmonic is the cycle's), the
    amplitude to 3 % (measured 2.5 %: the DF drops the harmonics of the dead zone)."""
    stable = [p for p in lco_analysis(conner, speeds=[20.0]).points if p.stable]
    assert len(stable) == 2
    for start in (2, 8):
        lco = simulate_freeplay(conner, 20.0, beta0=start * conner.freeplay.half_gap, t_end=20.0).lco
        assert lco.settled
        df = min(stable, key=lambda p: abs(p.frequency_hz - lco.frequency_hz))
        assert df.frequency_hz == pytest.approx(11.5, abs=0.1)
        assert lco.frequency_hz == pytest.approx(df.frequency_hz, rel=0.01)
        assert lco.amplitude_ratio == pytest.approx(df.amplitude_ratio, rel=0.03)


def test_a_simulation_past_linear_flutter_says_so_and_one_past_10_deg_is_beyond_the_model(literature, capsys):
    """The literature wing with a 1 deg gap, from a 1 deg start: at 80 m/s, past its linear flutter
    speed (the sweep's 74.81 m/s), the response is flagged linearly unstable and, grown past 10 deg,
    beyond the model, and the command line prints no amplitude but both warnings; at 60 m/s it
    settles on a cycle, neither flag set (issue 30: it printed a 100 deg "settled cycle")."""
    from aselin.analysis.flutter import flutter_sweep

    design = literature.with_values({"freeplay.gap_deg": 1.0})
    flutter = flutter_sweep(design).flutter_speed
    for speed in (60.0, 80.0):
        run = simulate_freeplay(design, speed, beta0=np.radians(1.0), t_end=20.0)
        assert run.linearly_unstable == (speed > flutter) == run.beyond_model
        assert run.beyond_model == (run.lco.amplitude_deg > 10.0)
    args = ["simulate", str(DESIGNS / "literature.toml"), "--set", "freeplay.gap_deg=1", "--speed", "80"]
    assert main([*args, "--nonlinear", "--beta0-deg", "1", "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "beyond the model" in text and "linear model (the gap closed) is unstable at 80 m/s" in text
    assert "settled cycle" not in text


def _same_response(a, b) -> None:
    """Two responses equal to the bit, every array and number."""
    import dataclasses

    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if dataclasses.is_dataclass(x):
            _same_response(x, y)
        elif isinstance(x, np.ndarray):
            assert x.shape == y.shape and np.array_equal(x, y), f.name
        else:
            assert x == y, f.name


@pytest.mark.parametrize(
    ("kind", "start", "gust", "look", "t_end"),
    [
        ("ema", 4.0, None, 1.013, 4.0),  # the EMA, its limits modelled (nine regions), from outside the gap
        ("spring", 2.0, None, 0.5, 3.0),
        ("sha", 0.0, 3.0, 0.05, 2.0),  # the look ends during the gust
    ],
)
def test_a_run_carried_on_is_the_run_to_that_time_to_the_bit(baseline, kind, start, gust, look, t_end):
    """The exact cycles look at each start briefly and run on only the motions that have not
    settled (sim.orbits._settled): the run carried on from the look must be the simulation to the
    later time from the beginning, to the bit, and the look the simulation to its own end, so that
    what the exact cycles find does not depend on it."""
    from aselin.sim.freeplay import freeplay_run

    design = baseline.with_values({"freeplay.gap_deg": 0.3})
    given = {"actuator": kind, "beta0": start * design.freeplay.half_gap, "gust_amplitude": gust}
    run = freeplay_run(design, 70.0, t_end=look, **given)
    _same_response(run.response, simulate_freeplay(design, 70.0, t_end=look, **given))
    on = run.extended(t_end)
    whole = simulate_freeplay(design, 70.0, t_end=t_end, **given)
    assert whole.switches.size > 10  # the motion switches after the look: the carrying on is tested
    _same_response(on.response, whole)
    _same_response(on.extended(t_end).response, whole)  # carried on to where it is: the same
    with pytest.raises(ValueError, match="t_end: got 1, expected no earlier than the run's"):
        on.extended(1.0)


@pytest.mark.parametrize(("actuator", "gust"), [("ema", 6.0), ("sha", 0.0)])
def test_the_compiled_loop_is_the_interpreted_one(baseline, monkeypatch, actuator, gust):
    """With no piece's exponential from its modes, the compiled event loop (aselin/sim/kernel.py)
    hands every part step and switching to the interpreted one, which takes them with scipy's
    expm: the same motion, gust, EMA limits and every gap switching included, to round-off."""
    from aselin.sim import flow

    design = baseline.with_values({"freeplay.gap_deg": 0.5})
    kwargs = {"actuator": actuator, "beta0": np.radians(0.6), "gust_amplitude": gust or None, "t_end": 2.0}
    compiled = simulate_freeplay(design, 55.0, **kwargs)
    monkeypatch.setattr(flow.Propagator, "modes", lambda self, key: None)
    handed, interpreted_sample = [], flow._interpreted_sample
    monkeypatch.setattr(flow, "_interpreted_sample", lambda *args: handed.append(1) or interpreted_sample(*args))
    interpreted = simulate_freeplay(design, 55.0, **kwargs)
    assert len(handed) >= compiled.switches.size  # every switching's step taken interpreted
    assert compiled.switches.size == interpreted.switches.size > 10
    np.testing.assert_allclose(interpreted.switches, compiled.switches, rtol=0, atol=1e-9)
    for signal in ("z_tip", "theta_tip", "beta", "relative"):
        a, b = getattr(interpreted, signal), getattr(compiled, signal)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-7 * np.abs(b).max())
