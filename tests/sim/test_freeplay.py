"""Freeplay: the describing function, the LCO analysis and the nonlinear simulation."""

from __future__ import annotations

import dataclasses
import json

import control
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from aselin import DesignError, gust_response, load_design
from aselin.analysis.lco import (
    LcoPoint,
    axis_crossings,
    bialternate_sum,
    default_speeds,
    lco_analysis,
    link_branches,
)
from aselin.analysis.loops import drive_gains
from aselin.cli import main
from aselin.errors import InputError
from aselin.models.ase import ase_airspeed_model
from aselin.models.freeplay import FreeplayNonlinearity, deadzone, deadzone_gain, gain_amplitude
from aselin.models.wing import wing_matrices
from aselin.sim.freeplay import simulate_freeplay

from ..conftest import DESIGNS


@given(st.floats(0.0, 1e6, allow_nan=False))
def test_describing_function_lies_in_0_1(a):
    n = float(deadzone_gain(a))
    assert np.isfinite(n)
    assert 0.0 <= n < 1.0 or (a > 1e5 and n <= 1.0)
    if a <= 1.0:
        assert n == 0.0  # inside the gap: no stiffness, and no NaN


@given(st.floats(1.0, 1e4), st.floats(1.0001, 10.0))
def test_describing_function_rises_with_amplitude(a, factor):
    assert deadzone_gain(a * factor) >= deadzone_gain(a)


@given(st.floats(10.0, 1e6))
def test_describing_function_tends_to_one(a):
    # N(a) = 1 - 4/(pi a) + O(a^-3): the gap matters less and less at large amplitude.
    assert deadzone_gain(a) == pytest.approx(1 - 4 / (np.pi * a), abs=max(2 / a**3, 1e-14))


@given(st.floats(0.01, 0.99))
def test_gain_amplitude_inverts_the_describing_function(n):
    assert deadzone_gain(gain_amplitude(n)) == pytest.approx(n, abs=1e-10)


@pytest.mark.parametrize("ratio", [0.5, 1.0, 1.2, 2.0, 5.0, 20.0])
def test_analytic_describing_function_against_harmonic_balance(ratio):
    # Independent truth: the first Fourier coefficient of k dz(A sin t) / (k A), by quadrature.
    gap, k = np.radians(0.6), 3.0
    f = FreeplayNonlinearity(gap, k)
    amplitude = ratio * f.delta
    t = np.linspace(0, 2 * np.pi, 20001)[:-1]
    output = k * deadzone(amplitude * np.sin(t), f.delta)
    fundamental = 2 * np.mean(output * np.sin(t)) / amplitude
    assert f.describing_function(amplitude) == pytest.approx(fundamental, rel=1e-6, abs=1e-9)
    assert f(amplitude) == pytest.approx(k * max(amplitude - f.delta, 0.0))


def test_python_control_uses_the_nonlinearity():
    f = FreeplayNonlinearity(np.radians(0.3), 2.0)
    amplitudes = np.radians([0.1, 0.3, 1.0])
    expected = [f.describing_function(a) for a in amplitudes]
    np.testing.assert_allclose(control.describing_function(f, amplitudes), expected, rtol=1e-12)


@given(st.integers(2, 8), st.integers(0, 2**32 - 1))
def test_bialternate_sum_has_the_pairwise_sums_of_the_eigenvalues(n, seed):
    from scipy.optimize import linear_sum_assignment

    a = np.random.default_rng(seed).normal(size=(n, n))
    lam = np.linalg.eigvals(a)
    sums = np.array([lam[i] + lam[j] for i in range(n) for j in range(i)])
    got = np.linalg.eigvals(bialternate_sum(a))
    cost = np.abs(sums[:, None] - got[None, :])
    rows, cols = linear_sum_assignment(cost)
    assert cost[rows, cols].max() < 1e-9 * max(1.0, np.abs(lam).max())


def _two_oscillators(w: tuple[float, float], zeta0: tuple[float, float], zeta1: tuple[float, float]):
    """State matrices at N = 0 and N = 1 of two uncoupled oscillators whose damping ratios go
    linearly from ``zeta0`` to ``zeta1`` with the gain N (so the pencil is exact)."""

    def a(zeta):
        out = np.zeros((4, 4))
        for k in range(2):
            out[2 * k, 2 * k + 1] = 1.0
            out[2 * k + 1, 2 * k] = -(w[k] ** 2)
            out[2 * k + 1, 2 * k + 1] = -2 * zeta[k] * w[k]
        return out

    return a(zeta0), a(zeta1)


@pytest.mark.parametrize(
    ("zeta0", "zeta1", "expected"),
    [  # the faster oscillator loses its damping at N = 0.5, slowly (dRe/dN = 0.4 /s)
        ((0.05, 0.01), (0.05, -0.01), (0.5, 20j, 1, True)),
        # the slower one gains damping through N = 0.25 (dRe/dN = -0.4 /s): it turns stable
        ((-0.01, 0.05), (0.03, 0.05), (0.25, 10j, 0, False)),
    ],
)
def test_axis_crossing_by_hand_root_rank_and_direction(zeta0, zeta1, expected):
    """zeta(N) = 0 where the pencil's root sits at +-j w: its gain, root, rank by frequency
    among the upper roots, and whether a larger N destabilises it, all known by hand."""
    (crossing,) = axis_crossings(*_two_oscillators((10.0, 20.0), zeta0, zeta1))
    gain, root, rank, destabilising = crossing
    assert gain == pytest.approx(expected[0], abs=1e-12)
    assert root == pytest.approx(expected[1], abs=1e-9)
    assert (rank, destabilising) == expected[2:]


def test_axis_crossings_only_inside_the_describing_functions_range_and_below_1_rad_s_too():
    """A describing-function gain lies in (0, 1): a pair whose damping would vanish at N = 1.5 gives
    no crossing; and a slow pair, at 0.5 rad/s, is found like a fast one (at N = 0.5, at j 0.5)."""
    assert axis_crossings(*_two_oscillators((10.0, 20.0), (0.15, 0.05), (0.05, 0.05))) == []
    (crossing,) = axis_crossings(*_two_oscillators((0.5, 20.0), (0.05, 0.05), (-0.05, 0.05)))
    assert crossing[0] == pytest.approx(0.5, abs=1e-12)
    assert crossing[1] == pytest.approx(0.5j, abs=1e-9)
    assert crossing[2:] == (0, True)


def _unstable_count(a: np.ndarray) -> int:
    return int(np.count_nonzero(np.linalg.eigvals(a).real > 0))


@pytest.mark.parametrize("actuator", ["spring", "ema", "sha"])
def test_axis_crossings_are_every_change_of_stability_in_the_gain(baseline, actuator):
    """Against brute force on a fine grid of N: at 38.6 m/s the EMA's stable and unstable
    branches are 0.011 apart in N, closer than the 100-point grid the DF once used."""
    gains = drive_gains(baseline, actuator)
    free = ase_airspeed_model(baseline, actuator, gains=gains, contact=0.0)
    closed = ase_airspeed_model(baseline, actuator, gains=gains, contact=1.0)
    for speed in (38.586, 56.0, 75.0):
        a0, a1 = free.state_matrix(speed), closed.state_matrix(speed)
        crossings = axis_crossings(a0, a1)
        grid = np.linspace(1e-5, 1 - 1e-5, 4000)
        counts = np.array([_unstable_count((1 - n) * a0 + n * a1) for n in grid])
        changes = grid[np.flatnonzero(np.diff(counts))]
        assert len(crossings) == len(changes)
        for (gain, root, _, destabilising), n in zip(crossings, changes, strict=True):
            assert n <= gain <= n + grid[1] - grid[0]
            assert abs(root.real) < 1e-8 * abs(root)
            before, after = (_unstable_count((1 - g) * a0 + g * a1) for g in (gain - 1e-6, gain + 1e-6))
            assert (after - before) == (2 if destabilising else -2)  # a complex pair crosses


def test_lco_amplitudes_scale_with_the_gap(literature):
    a = lco_analysis(literature.with_values({"freeplay.gap_deg": 0.3}), speeds=[50.0, 60.0])
    b = lco_analysis(literature.with_values({"freeplay.gap_deg": 0.6}), speeds=[50.0, 60.0])
    assert len(a.points) == len(b.points) >= 2
    for p, q in zip(a.points, b.points, strict=True):
        assert p.amplitude_ratio == pytest.approx(q.amplitude_ratio, rel=1e-12)
        assert q.amplitude_deg == pytest.approx(2 * p.amplitude_deg, rel=1e-12)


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
    wm = wing_matrices(design, hinge_spring=False)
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


def _fundamental(t: np.ndarray, x: np.ndarray, frequency_hz: float) -> float:
    """Amplitude of the harmonic of ``x`` at ``frequency_hz`` by least squares (with a mean)."""
    w = 2 * np.pi * frequency_hz * t
    basis = np.column_stack([np.sin(w), np.cos(w), np.ones_like(t)])
    c = np.linalg.lstsq(basis, x, rcond=None)[0]
    return float(np.hypot(c[0], c[1]))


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
    assert df[0].frequency_hz == pytest.approx(sim.frequency_hz, rel=0.12)


@pytest.mark.slow
@pytest.mark.parametrize("actuator", ["sha", "spring"])
def test_df_excursion_past_the_gap_near_flutter(baseline, actuator):
    """At 0.985 V_f the cycle is large (A/delta about 1.9) and the DF's excursion past the gap
    agrees with the simulation's within the third harmonic the DF leaves out, |b3/b1| = 0.38
    at that amplitude: the DF's error is of the order of what it neglects. Measured: SHA -5 %,
    spring +27 % on A/delta - 1.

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


def _cycle(speed: float, amplitude_ratio: float, frequency_hz: float, stable: bool = True) -> LcoPoint:
    return LcoPoint(speed, amplitude_ratio, None, frequency_hz, stable, 0.5, 0)


def test_branches_follow_frequency_before_amplitude():
    """Two cycles 1 Hz apart at each speed: the branch keeps its frequency even when the other
    cycle is nearer in amplitude (0.5 Hz at most between neighbours)."""
    points = [_cycle(40, 1.10, 5.0), _cycle(40, 1.60, 6.0), _cycle(41, 1.50, 5.1), _cycle(41, 1.15, 6.1)]
    assert link_branches(points, np.array([40.0, 41.0])) == ((0, 2), (1, 3))


def test_branches_take_the_nearest_amplitude_and_keep_stability_apart():
    """Two candidates of the same stability and frequency: the nearer amplitude continues the
    branch, the other starts one; a cycle of the other stability never joins."""
    points = [_cycle(40, 1.10, 5.0), _cycle(41, 1.05, 5.1), _cycle(41, 1.12, 5.2), _cycle(41, 1.11, 5.0, stable=False)]
    assert link_branches(points, np.array([40.0, 41.0])) == ((0, 2), (1,), (3,))
    far = [_cycle(40, 1.10, 5.0), _cycle(41, 2.30, 5.0)]  # more than e^0.7 apart
    assert link_branches(far, np.array([40.0, 41.0])) == ((0,), (1,))
    large = [_cycle(40, 3.0, 5.0), _cycle(41, 3.3, 5.0)]  # a tenth apart, at large amplitudes
    assert link_branches(large, np.array([40.0, 41.0])) == ((0, 1),)


def test_lco_analysis_defaults_to_the_designs_hinge_and_reports_its_gap(baseline):
    design = baseline.with_values({"freeplay.gap_deg": 0.3})
    default = lco_analysis(design, speeds=[60.0])
    assert default.actuator == design.actuator
    assert default.points == lco_analysis(design, actuator=design.actuator, speeds=[60.0]).points
    assert default.gap_deg == 0.3
    for p in default.points:  # the gain at each cycle is the DF of its amplitude
        assert p.gain == pytest.approx(float(deadzone_gain(p.amplitude_ratio)), rel=1e-9)
        assert isinstance(p.mode, int) and p.mode >= 0
    np.testing.assert_array_equal(default.speeds, [60.0])
    swept = lco_analysis(design)  # 60 speeds up to 1.1 V_f by default
    np.testing.assert_array_equal(swept.speeds, default_speeds(design, swept.linear_flutter_speed))
    with pytest.raises(InputError, match="speeds: "):
        lco_analysis(design, speeds=[-1.0])
    with pytest.raises(DesignError, match=r"got 'ema-failed'.*no freeplay model"):
        lco_analysis(design, actuator="ema-failed", speeds=[60.0])
    without = lco_analysis(dataclasses.replace(baseline, freeplay=None), speeds=[60.0])
    assert without.gap_deg == 0.0
    assert all(p.amplitude_deg is None for p in without.points)


def test_lco_cli_json_contract(capsys):
    args = ["lco", str(DESIGNS / "literature.toml"), "--set", "freeplay.gap_deg=0.3", "--speeds", "40,60", "--json"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"gap_deg", "linear_flutter_speed", "onset_speed", "points", "branches"}
    assert {p["speed"] for p in out["points"]} == {40.0, 60.0}
    keys = {"speed", "amplitude_ratio", "amplitude_deg", "frequency_hz", "stable", "linearly_unstable"}
    assert all(set(p) == keys and p["linearly_unstable"] is False for p in out["points"])
    indices = sorted(i for b in out["branches"] for i in b)
    assert indices == list(range(len(out["points"])))
    assert out["gap_deg"] == 0.3 and out["onset_speed"] == 40.0


@pytest.mark.parametrize("actuator", ["spring", "ema", "sha"])
def test_the_open_gap_carries_no_torque(baseline, actuator):
    # With the gap open (N = 0) the drive sees only its own far side: the hinge torque is zero
    # whatever the state and the inputs, and the wing moves as if the surface were free.
    free = ase_airspeed_model(baseline, actuator, gains=drive_gains(baseline, actuator), contact=0.0, offset_input=True)
    row = free.outputs.index("T_hinge")
    assert not np.any(free.c[row]) and not np.any(free.d[row])


def test_sha_lco_cli(capsys):
    args = ["lco", str(DESIGNS / "baseline.toml"), "--actuator", "sha", "--set", "freeplay.gap_deg=0.3"]
    assert main([*args, "--speeds", "53", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [p["stable"] for p in out["points"]] == [False, True]
    assert out["linear_flutter_speed"] == pytest.approx(81.16, abs=0.01)  # REGRESSION (docs/reference.md)


def test_simulate_nonlinear_cli(capsys):
    args = ["simulate", str(DESIGNS / "literature.toml"), "--speed", "60", "--nonlinear", "--beta0-deg", "0.6"]
    assert main([*args, "--set", "freeplay.gap_deg=0.3", "--t-end", "10", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"t", "z_tip", "theta_tip", "beta", "peaks", "lco"}
    assert set(out["lco"]) == {"settled", "amplitude_ratio", "amplitude_deg", "frequency_hz"}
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


def test_through_freeplay_keeps_the_drives_signals_and_is_the_drive_at_full_contact(baseline):
    """through_freeplay changes the drive's matrices only: same inputs, outputs, states and name
    (the ASE model names its states after them); at N = 1 (no freeplay) it is the drive itself;
    a gain outside [0, 1] is no describing function."""
    from aselin.models.drive import actuator_drive
    from aselin.models.node import through_freeplay

    for kind in ("ema", "sha", "spring"):
        drive = actuator_drive(baseline, kind, gains=drive_gains(baseline, kind))
        lti, far = drive.lti, drive.far_side
        for gain in (0.0, 0.4, 1.0):
            seen = through_freeplay(lti, far, gain)
            assert seen.name == lti.name
            assert seen.state_labels == lti.state_labels
            assert (seen.input_labels, seen.output_labels) == (lti.input_labels, lti.output_labels)
        full = through_freeplay(lti, far, 1.0)
        for m_full, m in zip((full.A, full.B, full.C, full.D), (lti.A, lti.B, lti.C, lti.D), strict=True):
            np.testing.assert_array_equal(m_full, m)
        for gain in (-0.1, 1.5):
            with pytest.raises(InputError, match="expected a describing-function gain in"):
                through_freeplay(lti, far, gain)


@pytest.mark.parametrize("actuator", ["spring", "ema", "sha"])
def test_the_closed_gaps_offset_is_a_shift_of_the_drives_view_of_beta(baseline, actuator):
    """The simulation's beta_offset input (the +-delta of a closed gap) enters the drive exactly as
    the surface rotation does: on the drive's rows its columns of B and D are the columns of A and
    C of the wing's beta coordinate (q_beta, which the drive sees as beta_act)."""
    gains = drive_gains(baseline, actuator)
    model = ase_airspeed_model(baseline, actuator, gains=gains, offset_input=True)
    assert model.inputs[:3] == ("beta_cmd", "w_gust", "beta_offset")
    assert ase_airspeed_model(baseline, actuator, gains=gains).inputs[:2] == ("beta_cmd", "w_gust")
    q_beta = model.states.index("wing_q_beta")
    nw = sum(1 for s in model.states if s.startswith("wing_"))
    np.testing.assert_array_equal(model.b[0][nw:, 2], model.a[0][nw:, q_beta])
    np.testing.assert_array_equal(model.d[3:, 2], model.c[3:, q_beta])  # T_hinge and the actuator's outputs
    assert np.any(model.d[3:, 2])  # the hinge torque does depend on it
