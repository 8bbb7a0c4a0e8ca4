"""Exact periodic orbits (sim.orbits): a piecewise-linear oscillator solved by hand, Newton's
quadratic convergence, the Jacobian against finite differences, the Floquet multipliers, and the
orbits of the shipped designs against long simulations started on them."""

from __future__ import annotations

import json
import math
import os
from types import SimpleNamespace

import numpy as np
import pytest
import scipy.optimize
from hypothesis import given, settings
from hypothesis import strategies as st

from aselin.analysis.lco import lco_analysis
from aselin.analysis.orbits import (
    Bifurcation,
    Branch,
    OrbitError,
    _bifurcations,
    _Flow,
    _newton,
    _orbit,
    continue_branch,
    exact_lco_analysis,
    orbit_from_df,
    section_state,
)
from aselin.models.airspeed import AirspeedModel
from aselin.sim.flow import GAP, Pieces
from aselin.sim.freeplay import simulate_freeplay
from tests.conftest import DESIGNS

# The oscillator: y'' = a y' in the gap |y| < delta (negative damping, no spring: energy fed in),
# y'' + c y' + k (y -+ delta) = 0 in contact beyond +-delta. Entering contact at +delta with speed
# v0, it leaves after half a damped period pi / w_d with speed v1 = v0 exp(-c pi / (2 w_d)); in the
# gap y'' = a y' adds 2 a delta to the speed over the 2 delta it crosses. A symmetric cycle has
# v1 + 2 a delta = v0: v0 = 2 a delta / (1 - exp(-c pi / (2 w_d))); its period is
# 2 (pi / w_d + ln(1 + 2 a delta / v1) / a); its peak in contact at tan(w_d t) = 2 w_d / c; the
# half-period map v0 -> v0 r + 2 a delta, r = exp(-c pi / (2 w_d)), has the full-period multiplier r^2.
A, C, K, DELTA = 0.8, 1.2, 40.0, 0.01


def _second_order(stiffness: float, damping: float, forcing: float) -> AirspeedModel:
    """y'' + damping y' + stiffness y = forcing u, u the constant input beta_offset, at any speed."""
    a = np.zeros((3, 2, 2))
    a[0] = [[0.0, 1.0], [-stiffness, -damping]]
    b = np.zeros((3, 2, 3))
    b[0, 1, 2] = forcing
    return AirspeedModel(
        a=a, b=b, c=np.array([[1.0, 0.0]]), d=np.zeros((1, 3)), states=("y", "y_dot"),
        inputs=("beta_cmd", "w_gust", "beta_offset"), outputs=("beta",), state_groups=("y", "y"),
        energy_weights=np.ones(2),
    )  # fmt: skip


def _model(contact: bool) -> AirspeedModel:
    # the edge offset enters through beta_offset = +-delta
    return _second_order(K, C, K) if contact else _second_order(0.0, -A, 0.0)


class _Oscillator:
    """The oscillator as the pieces of the freeplay simulation (the duck type _Flow runs on)."""

    n, delta, saturate = 2, DELTA, False
    g = np.array([1.0, 0.0])
    gz = np.concatenate([g, np.zeros(5)])
    surfaces = Pieces.surfaces
    initial_region = Pieces.initial_region

    def model(self, region):
        return _model(region[0] != GAP)

    def constant_input(self, region):
        return np.array([0.0, 0.0, region[0] * DELTA])


def _hand_cycle() -> tuple[float, float, float, float]:
    """(v0, period, peak, non-trivial multiplier) of the oscillator's symmetric cycle."""
    wd = math.sqrt(K - C * C / 4)
    r = math.exp(-C * math.pi / (2 * wd))
    v0 = 2 * A * DELTA / (1 - r)
    v1 = v0 * r
    period = 2 * (math.pi / wd + math.log(1 + 2 * A * DELTA / v1) / A)
    t_peak = math.atan2(2 * wd, C) / wd
    peak = DELTA + v0 * math.exp(-C * t_peak / 2) * math.sin(wd * t_peak) / wd
    return v0, period, peak, r * r


def test_the_oscillators_cycle_is_the_one_solved_by_hand():
    v0, period, peak, multiplier = _hand_cycle()
    flow = _Flow(_Oscillator(), 0.0)
    orbit = _orbit(flow, np.array([DELTA, 1.3 * v0]), 0.9 * period)
    assert orbit.state == pytest.approx([DELTA, v0], rel=1e-9)
    assert orbit.period_s == pytest.approx(period, rel=1e-9)
    assert orbit.amplitude_ratio * DELTA == pytest.approx(peak, rel=1e-5)  # sampled at 2048 points a period
    assert orbit.multipliers == pytest.approx([multiplier], rel=1e-8)
    assert orbit.trivial_multiplier == pytest.approx(1.0, abs=1e-9)
    assert orbit.stable and orbit.switchings == 4


def test_newton_converges_quadratically(conner):
    """The oscillator's return map is affine in the speed at the section (Newton is exact in one
    step); Conner's section at 20 m/s is not: the errors fall as e_{k+1} ~ e_k^2."""
    from aselin.analysis.lco import lco_analysis
    from aselin.analysis.orbits import orbit_from_df

    v0, period, _, _ = _hand_cycle()
    _, _, residuals, _ = _newton(_Flow(_Oscillator(), 0.0), np.array([DELTA, 1.3 * v0]), 0.9 * period)
    assert len(residuals) == 2 and residuals[1] < 1e-13
    point = next(p for p in lco_analysis(conner, speeds=[20.0]).points if p.frequency_hz > 10)
    r = np.array(orbit_from_df(conner, point).residuals)
    assert len(r) >= 4 and r[-1] < 1e-11
    orders = np.log(r[2:-1]) / np.log(r[1:-2])  # the last step hits round-off
    assert np.all(orders > 1.8)


def test_the_return_maps_jacobian_is_its_finite_difference(conner):
    """dP/dx0 = (I - F- g^T / g^T F-) Phi, exact, against central differences of P along the section."""
    from aselin.analysis.lco import lco_analysis
    from aselin.analysis.orbits import orbit_from_df

    point = next(p for p in lco_analysis(conner, speeds=[20.0]).points if p.frequency_hz > 10)
    orbit = orbit_from_df(conner, point)
    flow = _Flow(Pieces(conner, "spring", 20.0, saturate=False), 20.0)
    x0, period = orbit.state, orbit.period_s
    trip = flow.trip(x0, period, 1)
    g = flow.g
    jacobian = (np.eye(flow.n) - np.outer(trip.f_minus, g) / (g @ trip.f_minus)) @ trip.phi
    # directions within the section (g . d = 0), each component's own scale
    rng = np.random.default_rng(1)
    for _ in range(4):
        d = rng.standard_normal(flow.n) * (np.abs(x0) + 1e-3 * np.abs(x0).max())
        d -= (g @ d) / (g @ g) * g
        h = 1e-6
        plus = flow.trip(x0 + h * d, period, 1).end[: flow.n]
        minus = flow.trip(x0 - h * d, period, 1).end[: flow.n]
        np.testing.assert_allclose(
            (plus - minus) / (2 * h), jacobian @ d, rtol=1e-5, atol=1e-7 * np.abs(jacobian @ d).max()
        )


def test_an_exact_orbit_is_where_a_long_simulation_from_it_stays(conner):
    """Conner's section at 20 m/s, the stable 11.4 Hz cycle: a 100-period simulation started on the
    exact orbit's own state keeps its amplitude and frequency to 0.5 % (measured: 1e-5)."""
    from aselin.analysis.lco import lco_analysis
    from aselin.analysis.orbits import orbit_from_df
    from aselin.sim.freeplay import simulate_freeplay

    point = next(p for p in lco_analysis(conner, speeds=[20.0]).points if p.frequency_hz > 10)
    orbit = orbit_from_df(conner, point)
    assert orbit.stable
    sim = simulate_freeplay(conner, 20.0, beta0=0.0, t_end=100 * orbit.period_s, dt=orbit.period_s / 200,
                            initial_state=orbit.state)  # fmt: skip
    assert sim.lco.settled
    assert sim.lco.amplitude_ratio == pytest.approx(orbit.amplitude_ratio, rel=5e-3)
    assert sim.lco.frequency_hz == pytest.approx(orbit.frequency_hz, rel=5e-3)


@pytest.mark.parametrize(
    ("actuator", "speed", "limits", "aero"),
    [
        ("ema", 49.71, True, "quasi-steady"),
        ("ema", 70.10, True, "quasi-steady"),
        ("ema", 70.10, False, "quasi-steady"),
        ("spring", 62.93, True, "quasi-steady"),
        ("ema", 89.44, True, "theodorsen"),
    ],
)
def test_the_baselines_exact_cycles_are_where_long_simulations_from_them_stay(baseline, actuator, speed, limits, aero):
    """Issue 15 at 0.3 deg: at stable points of validate-lco (the EMA with and without its limits,
    the spring; the EMA on the wing with Theodorsen's aerodynamics, whose lag states are part of
    the orbit's state), the exact orbit through the settled simulation, simulated again from its
    own state for 100 periods, keeps its amplitude and frequency to 0.5 % (measured: 1e-5 and better)."""
    from aselin.analysis.orbits import exact_orbit, section_state
    from aselin.sim.freeplay import simulate_freeplay

    design = baseline.with_values({"freeplay.gap_deg": 0.3, "aero.model": aero})
    settled = simulate_freeplay(design, speed, actuator=actuator, beta0=4 * design.freeplay.half_gap, t_end=30.0,
                                saturate=limits)  # fmt: skip
    assert settled.saturated == (limits and actuator == "ema")
    orbit = exact_orbit(design, speed, section_state(settled), 1 / settled.lco.frequency_hz, actuator=actuator,
                        saturate=settled.saturated)  # fmt: skip
    assert orbit.stable and orbit.trivial_multiplier == pytest.approx(1.0, abs=1e-6)
    again = simulate_freeplay(design, speed, actuator=actuator, t_end=100 * orbit.period_s, dt=orbit.period_s / 200,
                              initial_state=orbit.state, saturate=limits)  # fmt: skip
    assert again.lco.settled
    assert again.lco.amplitude_ratio == pytest.approx(orbit.amplitude_ratio, rel=5e-3)
    assert again.lco.frequency_hz == pytest.approx(orbit.frequency_hz, rel=5e-3)


def _assert_json_holds_the_orbits(result, limits: bool) -> None:
    """``aselin lco --method exact --json``: each orbit a point with its own numbers (A in degrees
    by the half-gap, 0.15 deg) and whether a DF cycle led to it, a point of nulls at each unstable
    speed where no orbit is, every point with the same keys; the bifurcations as found, and whether
    the limits were applied."""
    data = json.loads(json.dumps(result.to_json()))
    keys = {"speed", "amplitude_ratio", "amplitude_deg", "frequency_hz", "stable", "linearly_unstable", "beyond_model"}
    extra = {"floquet_max", "period_s", "predicted_by_df", "period_multiple", "dominant_frequency_hz"}
    assert all(set(p) == keys | extra for p in data["points"])
    for p in (p for p in data["points"] if p["amplitude_ratio"] is not None):  # n oscillations a period
        assert p["dominant_frequency_hz"] == pytest.approx(p["period_multiple"] / p["period_s"], rel=1e-12)
    nulls = [p for p in data["points"] if p["amplitude_ratio"] is None]
    speeds = {o.speed for o in result.orbits}
    unstable = [v for v in result.df.unstable_speeds if v not in speeds]
    assert [p["speed"] for p in nulls if p["linearly_unstable"]] == unstable
    assert [p["speed"] for p in nulls if p["beyond_model"]] == list(result.beyond_speeds)
    flags = {"speed", "linearly_unstable", "beyond_model"}
    assert all(p["linearly_unstable"] != p["beyond_model"] and {p[k] for k in set(p) - flags} == {None} for p in nulls)
    assert data["not_periodic_speeds"] == list(result.not_periodic_speeds)
    assert [m["outcome"] for m in data["simulated_motions"]] == [m.outcome for m in result.motions]
    assert data["limits_applied"] is limits
    found = [(b.speed, b.kind, b.amplitude_ratio) for b in result.bifurcations]
    assert [(b["speed"], b["kind"], b["amplitude_ratio"]) for b in data["bifurcations"]] == found
    orbits = {(o.speed, o.amplitude_ratio): (o, p) for o, p in zip(result.orbits, result.predicted, strict=True)}
    points = [p for p in data["points"] if p["amplitude_ratio"] is not None]
    assert len(points) == len(orbits) > 0
    for p in points:
        o, predicted = orbits[(p["speed"], p["amplitude_ratio"])]
        assert p["predicted_by_df"] is predicted
        assert p["amplitude_deg"] == pytest.approx(0.15 * o.amplitude_ratio, rel=1e-12)
        assert (p["frequency_hz"], p["stable"], p["floquet_max"], p["period_s"]) == (
            o.frequency_hz, o.stable, o.floquet_max, o.period_s
        )  # fmt: skip
        assert p["linearly_unstable"] == (o.speed in result.df.unstable_speeds)


@pytest.mark.slow
def test_the_emas_limits_bound_a_stable_cycle_past_linear_flutter(baseline):
    """Continued past the linear flutter speed (77.5 m/s), the EMA's 5.5 Hz branch holds stable
    orbits 10 % above it only with its current and speed limits (there: a simulation from it stays,
    its current demand above the limit); without them, the stable orbits past linear flutter are
    large ones within 0.5 % of it (the branch grows towards linear flutter: A/delta -> infinity)."""
    from aselin.analysis.orbits import exact_lco_analysis
    from aselin.sim.freeplay import simulate_freeplay

    design = baseline.with_values({"freeplay.gap_deg": 0.3})
    found = {}
    for limits in (True, False):
        result = exact_lco_analysis(design, actuator="ema", saturate=limits)
        _assert_json_holds_the_orbits(result, limits)
        flutter = result.df.linear_flutter_speed
        found[limits] = [o for b in result.continued for o in b.orbits if o.stable and o.speed > flutter]
    assert all(o.speed < 1.005 * flutter for o in found[False])  # large cycles that crowd to linear flutter
    orbit = max(found[True], key=lambda o: o.speed)
    assert orbit.speed > 1.05 * flutter
    again = simulate_freeplay(design, orbit.speed, actuator="ema", t_end=100 * orbit.period_s,
                              dt=orbit.period_s / 200, initial_state=orbit.state)  # fmt: skip
    assert again.lco.settled and again.limits_reached
    assert again.lco.amplitude_ratio == pytest.approx(orbit.amplitude_ratio, rel=5e-3)
    assert again.lco.frequency_hz == pytest.approx(orbit.frequency_hz, rel=5e-3)


SIGMA = 3.0  # [1/s] the decay of the linear system's extra state


class _Linear(_Oscillator):
    """One linear system in every region (the gap's edges only mark the section): an undamped
    oscillator y'' + k y = 0 and a decoupled state z' = -sigma z (K and SIGMA unless given)."""

    n = 3
    g = np.array([1.0, 0.0, 0.0])
    gz = np.concatenate([g, np.zeros(5)])

    def __init__(self, k: float = K, sigma: float = SIGMA) -> None:
        self.k, self.sigma = k, sigma

    def model(self, region):
        a = np.zeros((3, 3, 3))
        a[0] = [[0.0, 1.0, 0.0], [-self.k, 0.0, 0.0], [0.0, 0.0, -self.sigma]]
        return AirspeedModel(
            a=a, b=np.zeros((3, 3, 3)), c=np.array([[1.0, 0.0, 0.0]]), d=np.zeros((1, 3)), states=("y", "y_dot", "z"),
            inputs=("beta_cmd", "w_gust", "beta_offset"), outputs=("beta",), state_groups=("y", "y", "z"),
            energy_weights=np.ones(3),
        )  # fmt: skip


def test_the_floquet_multipliers_of_a_linear_systems_orbit_are_exp_lambda_t():
    """Its orbits are the oscillations y = A sin(omega t), period T = 2 pi / omega, whose monodromy
    is exp(A T): multipliers exp(+-i omega T) = 1 (the shift along the orbit and the neutral change
    of amplitude) and exp(-SIGMA T) (the extra state's decay)."""
    omega = math.sqrt(K)
    period = 2 * math.pi / omega
    orbit = _orbit(_Flow(_Linear(), 0.0), np.array([DELTA, 2 * DELTA * omega, 0.0]), 1.05 * period)
    assert orbit.period_s == pytest.approx(period, rel=1e-10)
    assert orbit.trivial_multiplier == pytest.approx(1.0, abs=1e-9)
    assert sorted(orbit.multipliers.real) == pytest.approx([math.exp(-SIGMA * period), 1.0], rel=1e-8)
    assert np.abs(orbit.multipliers.imag).max() < 1e-8


def _branch_orbit(speed: float, amplitude_ratio: float, *multipliers: complex) -> SimpleNamespace:
    """What the bifurcation search reads of an orbit."""
    return SimpleNamespace(speed=speed, amplitude_ratio=amplitude_ratio, multipliers=np.array(multipliers, complex))


def test_folds_and_period_doublings_are_where_the_branch_says():
    """Along a branch: a period doubling where one real multiplier passes -1 (between 10 and 10.5
    m/s, at the amplitudes' mean); a fold where the speed turns back with a multiplier near +1 there
    (12 m/s, its amplitude); none where a multiplier is near 1 with no turn (10, 11 m/s), where the speed
    turns with none near 1 (a corrector's jump, 11.5 m/s), nor where real multipliers below -1 become
    a complex pair or come from one (12.5, 13 m/s); listed by speed, not by kind."""
    branch = (
        _branch_orbit(10.0, 1.5, 0.9, -0.95),
        _branch_orbit(10.5, 1.7, 0.5, -1.05),  # one real multiplier through -1
        _branch_orbit(11.0, 1.8, 0.9, -1.1),  # a multiplier near 1, no turn
        _branch_orbit(12.0, 2.0, 0.95, -1.1),  # the fold
        _branch_orbit(11.5, 2.3, 0.5, -1.1),  # turns again: no multiplier near 1
        _branch_orbit(12.5, 2.6, 0.5, -1.2 + 0.1j, -1.2 - 0.1j),
        _branch_orbit(13.0, 2.8, 0.5, -1.3, -1.1),
    )
    found = [(b.kind, b.speed, b.amplitude_ratio) for b in _bifurcations(branch)]
    assert found == [("period-doubling", 10.25, pytest.approx(1.6)), ("fold", 12.0, 2.0)]


def test_the_stable_branch_turns_at_a_fold_onto_the_unstable_one_which_grazes_the_gap(conner):
    """Conner's stable 11.4 Hz cycle continued from 20 m/s over 8-23 m/s: where it passes 19-21 m/s
    it is the orbit Newton finds at 19 and 21 m/s (a second method, to 2e-3 by linear interpolation
    between its points about 1 m/s apart); it turns at a fold (10.9 m/s, the branch's lowest speed) onto the unstable
    branch, which it follows (never jumping back to the stable one) while the cycle shrinks to the
    gap: at A/delta -> 1 the motion stays in the gap, the free-flap linear model's neutral
    oscillation, so the branch ends at that model's flutter speed and frequency (found here from
    its eigenvalues, 13.853 m/s and 8.949 Hz; the branch's last point is within 1e-3 of grazing,
    and measured, its last three points' speeds agree to 2e-4)."""
    from aselin.assembly import assemble
    from aselin.models.ase import ase_airspeed_model

    fixed = [  # the 11.4 Hz cycle (the simulations also find others)
        o
        for o in exact_lco_analysis(conner, speeds=[19.0, 20.0, 21.0], continuation=False).orbits
        if o.stable and o.frequency_hz > 10
    ]
    start = next(o for o in fixed if o.speed == 20.0)
    branch = continue_branch(conner, start, (8.0, 23.0), step=0.5)
    stable = sorted((o for o in branch.orbits if o.stable), key=lambda o: o.speed)
    for o in fixed:
        along = np.interp(o.speed, [s.speed for s in stable], [s.amplitude_ratio for s in stable])
        assert along == pytest.approx(o.amplitude_ratio, rel=2e-3)
    (fold,) = branch.bifurcations
    assert fold.kind == "fold" and fold.speed == min(branch.speeds) == pytest.approx(10.89, abs=0.01)
    k = list(branch.speeds).index(fold.speed)
    past = branch.orbits[k + 1 :] if k > branch.orbits.index(start) else branch.orbits[:k][::-1]  # from the fold on
    assert not any(o.stable for o in past) and all(o.amplitude_ratio < fold.amplitude_ratio for o in past)
    amplitudes = [o.amplitude_ratio for o in past]
    assert amplitudes == sorted(amplitudes, reverse=True) and amplitudes[-1] < 1.001
    free = ase_airspeed_model(conner, "spring", gains=assemble(conner, "spring").gains, contact=0.0)

    def damping(speed: float) -> float:  # the free-flap model's 7-11 Hz pair
        lam = np.linalg.eigvals(free.state_matrix(speed))
        return float(lam[(lam.imag > 2 * np.pi * 7) & (lam.imag < 2 * np.pi * 11)].real.max())

    grazing = scipy.optimize.brentq(damping, 12.0, 15.0, xtol=1e-9)
    lam = np.linalg.eigvals(free.state_matrix(grazing))
    (neutral,) = lam[(lam.imag > 2 * np.pi * 7) & (lam.imag < 2 * np.pi * 11)]
    assert past[-1].speed == pytest.approx(grazing, rel=1e-3)
    assert past[-1].frequency_hz == pytest.approx(neutral.imag / (2 * np.pi), rel=1e-3)
    stops = sorted(stop.split(": ", 1)[1] for stop in branch.stop.split("; "))  # (either way first)
    assert stops[0].startswith("the corrector failed") and stops[1].startswith("the speed range's end")


def test_each_speeds_exact_cycles_are_the_df_cycles_they_were_seeded_from(conner):
    """Conner's section at 19, 20 and 21 m/s: at each speed the DF's two cycles (5.6 and 11.5 Hz)
    lead to two distinct exact orbits (a second method: frequencies within 1 %), each marked
    predicted_by_df in its JSON; the first speed's come from the DF seeds alone, the later ones are
    continued and matched to their DF cycle. The 11.5 Hz cycle is stable, its amplitude within the
    3 % that matches a continued orbit to its DF cycle (measured 2.4 %); the 5.6 Hz one is unstable
    (the DF calls it stable, and measured it puts it 9-10 % too small: the first harmonic is poor
    there, and the exact multipliers decide); each mode's orbits form one branch across the speeds."""
    result = exact_lco_analysis(conner, speeds=[19.0, 20.0, 21.0], continuation=False)
    assert [o.speed for o in result.orbits] == [19.0, 19.0, 20.0, 20.0, 21.0, 21.0]
    assert result.predicted == (True,) * 6
    for o in result.orbits:
        (point,) = [
            p
            for p in result.df.points
            if p.speed == o.speed and p.frequency_hz == pytest.approx(o.frequency_hz, rel=0.01)
        ]
        assert point.stable and o.stable == (o.frequency_hz > 10)
        if o.stable:
            assert point.amplitude_ratio == pytest.approx(o.amplitude_ratio, rel=0.03)
    assert result.branches == ((0, 2, 4), (1, 3, 5))
    data = json.loads(json.dumps(result.to_json()))
    assert [p["predicted_by_df"] for p in data["points"]] == [True] * 6
    assert data["bifurcations"] == [] and data["limits_applied"] is False


def test_the_exact_method_finds_the_stable_cycle_the_df_misses(conner):
    """Conner's section at 11.84 m/s: the DF's seeds lead to three unstable orbits only; the exact
    method then simulates from 2, 4, 8 and 16 half-gaps (20 s each), and those that settle do so
    on one stable 5.06 Hz cycle, which it lists once, as no DF cycle's: the exact orbit where they
    settle (its amplitude within 0.5 % of theirs), where a 100-period simulation from it stays. A
    survey from 8, 2 and 4 half-gaps then finds nothing more."""
    from aselin.analysis.orbits import SIMULATION_STARTS, exact_lco_analysis, survey_cycles
    from aselin.sim.freeplay import simulate_freeplay

    result = exact_lco_analysis(conner, speeds=[11.841863], continuation=False)
    led = [o for o, p in zip(result.orbits, result.predicted, strict=True) if p]
    assert len(led) == 3 and not any(o.stable for o in led)
    (orbit,) = [o for o in result.orbits if o.stable]
    assert not result.predicted[result.orbits.index(orbit)] and len(result.orbits) == 4
    assert orbit.frequency_hz == pytest.approx(5.06, abs=0.01)
    assert [m.start_ratio for m in result.motions] == list(SIMULATION_STARTS)
    for m in result.motions:
        run = simulate_freeplay(conner, 11.841863, beta0=m.start_ratio * conner.freeplay.half_gap, t_end=20.0)
        if m.outcome == "orbit":
            assert run.lco.amplitude_ratio == pytest.approx(orbit.amplitude_ratio, rel=5e-3)
    outcomes = [m.outcome for m in result.motions]  # from 8 half-gaps still closing in on it after 20 s
    assert outcomes.count("orbit") >= 3 and set(outcomes) <= {"orbit", "unsettled"}
    again = simulate_freeplay(conner, orbit.speed, t_end=100 * orbit.period_s, dt=orbit.period_s / 200,
                              initial_state=orbit.state)  # fmt: skip
    assert again.lco.settled and again.lco.amplitude_ratio == pytest.approx(orbit.amplitude_ratio, rel=5e-3)
    survey = survey_cycles(conner, [11.841863], starts=(8.0, 2.0, 4.0), t_end=20.0, continuation=False)
    assert survey.starts == (8.0, 2.0, 4.0) and [o.period_s for o in survey.exact.orbits] == [
        o.period_s for o in result.orbits
    ]
    assert all(not o.stable for o in survey.simulated)  # the stable one is the exact method's own


def test_each_bifurcation_is_listed_once_by_speed(monkeypatch):
    """The bifurcations of every continued branch: one found on two branches (the same kind within
    0.5 % in speed) listed once, by speed; a branch whose continuation fails is left out; each
    branch is continued over the analysed speeds from its first orbit."""
    from aselin.analysis import orbits

    def found(speed: float, kind: str) -> Bifurcation:
        return Bifurcation(speed, kind, 2.0)

    on = {
        0: (found(15.0, "period-doubling"), found(12.0, "fold")),
        2: (found(12.03, "fold"), found(11.0, "period-doubling"), found(13.0, "fold"), found(12.02, "period-doubling")),
    }
    calls = []

    def continued(design, start, speed_range, *, actuator, saturate, step):
        calls.append((start, speed_range, actuator, saturate, step))
        if start not in on:
            raise OrbitError("orbit", "lost")
        return Branch((), on[start], "")

    monkeypatch.setattr(orbits, "continue_branch", continued)
    monkeypatch.setattr(orbits, "link_branches", lambda _orbits, _speeds: ((0, 1), (2,), (3,)))
    df = SimpleNamespace(speeds=np.array([10.0, 14.0, 13.0]))
    branches, bifurcations = orbits._continued(None, "ema", True, df, (0, 1, 2, 3))
    assert [b.bifurcations for b in branches] == [on[0], on[2]]
    assert [(b.speed, b.kind) for b in bifurcations] == [
        (11.0, "period-doubling"), (12.0, "fold"), (12.02, "period-doubling"), (13.0, "fold"), (15.0, "period-doubling")
    ]  # fmt: skip
    assert calls == [(k, (10.0, 14.0), "ema", True, pytest.approx(4 / 30)) for k in (0, 2, 3)]


@pytest.mark.parametrize("steps", [0.3, 5.3, 255.5])
def test_a_switching_is_found_at_its_time_in_any_step_of_a_chunk(steps):
    """In the oscillator's gap, y'' = A y': from y0 below the edge with speed v, y reaches delta at
    t* = ln(1 + A (delta - y0) / v) / A. Placed in the chunk's first step, a later one and its last,
    the first switching is that surface (into contact) at t*, and the chunk's points before it
    are the exact solution at each step."""
    from aselin.sim.flow import POSITIVE

    flow = _Flow(_Oscillator(), 0.0)
    flow.step = h = 1e-3
    v, t_star = 0.05, steps * 1e-3
    y0 = DELTA - v * math.expm1(A * t_star) / A
    z = flow.augmented(np.array([y0, v]))
    (time, surface, matrix), before = flow._next_switch((GAP, 0, 0), z)
    assert time == pytest.approx(t_star, rel=1e-9)
    assert surface.entered == (POSITIVE, 0, 0)
    assert (matrix @ z)[:2] == pytest.approx([DELTA, v * math.exp(A * t_star)], rel=1e-9)
    t = h * np.arange(1, len(before) + 1)
    assert len(before) == int(steps)
    np.testing.assert_allclose(before[:, 0], y0 + v * np.expm1(A * t) / A, rtol=1e-12)


@pytest.mark.parametrize(("x0", "period"), [([math.nan, 1.0], 1.0), ([DELTA, 1.0], math.nan), ([DELTA, 1.0], 0.0)])
def test_a_trip_from_no_orbits_start_is_refused(x0, period):
    """A start state that is not finite, or a period that is not finite and positive (what a
    settled-cycle detector without a frequency would give), is no orbit's start."""
    with pytest.raises(OrbitError, match="no period to follow at 0 m/s"):
        _Flow(_Oscillator(), 0.0).trip(np.array(x0), period)


def test_folds_in_a_row_are_each_found():
    """A branch whose speed zig-zags (an S-curve sampled coarsely: a fold at 11 m/s, another at the
    next point, 12 m/s, each with a multiplier near +1) has both folds."""
    branch = (
        _branch_orbit(13.0, 1.2, 0.5),
        _branch_orbit(11.0, 1.4, 1.05),
        _branch_orbit(12.0, 1.6, 0.95),
        _branch_orbit(11.8, 1.8, 0.5),
    )
    assert [(b.kind, b.speed) for b in _bifurcations(branch)] == [("fold", 11.0), ("fold", 12.0)]


@pytest.mark.parametrize("returns", [None, 1])
def test_a_motion_that_grows_without_bound_or_never_returns_is_no_orbit(returns):
    """With z' = 2000 z the state overflows within the first period (the chunk's last powers
    overflow), with z' = 1e5 z already in the powers' doubling (inf * 0 follows); with y'' = +K y
    (a saddle) the motion leaves the gap's edge for good: watched 1.6 guessed periods for the return
    nearest the guess, 4 for a counted one."""
    start = np.array([DELTA, 0.1, 1.0])
    for growth in (2000.0, 1e5):
        with pytest.raises(OrbitError, match=r"^orbit: the motion grows without bound at 0 m/s"):
            _Flow(_Linear(sigma=-growth), 0.0).trip(start, 1.0, returns)
    periods = "1.6" if returns is None else "4.0"
    with pytest.raises(
        OrbitError, match=f"^orbit: the motion does not return to the gap's edge within {periods} periods"
    ):
        _Flow(_Linear(k=-K), 0.0).trip(start, 1.0, returns)


@pytest.mark.parametrize("guess", [2, 3])
def test_an_orbit_guessed_at_a_multiple_of_its_period_is_the_one_period_orbit(guess):
    """Guessed at 2 or 3 periods, Newton closes the 2- or 3-return map on the oscillator's cycle;
    the orbit is then the one-period cycle, solved by hand (not the same cycle counted twice,
    whose multiplier would be r^4 or r^6)."""
    v0, period, _, multiplier = _hand_cycle()
    orbit = _orbit(_Flow(_Oscillator(), 0.0), np.array([DELTA, 1.1 * v0]), guess * period)
    assert orbit.period_s == pytest.approx(period, rel=1e-9)
    assert orbit.multipliers == pytest.approx([multiplier], rel=1e-8)
    assert orbit.state == pytest.approx([DELTA, v0], rel=1e-9)


# --- the stable cycles simulations settle on (issue 30) ----------------------------------------


def _periodic(run) -> tuple[float, float] | None:
    """A settled simulation's cycle (its amplitude steady to 3 %) when its motion repeats, found
    without the shooting: Delta over its last two seconds against Delta a time T earlier
    (interpolated; T within 5 % of one, two or three of its periods) and a whole number of T about
    6 s earlier (a slow drift near a bifurcation repeats a period to 0.5 %, not tens of them), to
    0.5 % of its amplitude (linear interpolation between 2 ms samples alone misses by 0.24 % on
    Conner's 5.06 Hz cycle; a chaotic motion by 80 % and more); (A/delta, 1/T [Hz]), or None."""
    lco = run.lco
    if not lco.settled or lco.frequency_hz is None or lco.amplitude_ratio <= 1.0:
        return None  # (a slow approach to a cycle near V_f repeats to 0.5 % a period, but drifts)
    t, rel = run.t, run.relative
    window = t >= t[-1] - 2.0
    tolerance = 5e-3 * lco.amplitude_ratio * run.half_gap

    def misfit(lag: float) -> float:
        return float(np.max(np.abs(np.interp(t[window] - lag, t, rel) - rel[window])))

    for multiple in (1, 2, 3):
        periods = multiple / lco.frequency_hz * np.linspace(0.95, 1.05, 201)  # the estimate: good to about 1 %
        period = periods[int(np.argmin([misfit(p) for p in periods]))]
        # and again about 6 s back, a whole number of periods: a slow drift (a multiplier near 1,
        # near a bifurcation) repeats to 0.5 % a period but not over tens of them
        lags = round(6.0 / period) * period * np.linspace(0.999, 1.001, 41)
        if misfit(period) < tolerance and min(misfit(lag) for lag in lags) < tolerance:
            return lco.amplitude_ratio, 1.0 / period
    return None


def _assert_lists_every_settled_cycle(design, speeds, t_end: float = 20.0) -> int:
    """At each speed, every simulation from the exact method's starts, ``t_end`` long (20 s, the
    method's own), that repeats (with a time T) has a stable exact orbit within 0.5 % in amplitude
    whose period divides T to 0.5 %; returns how many repeated."""
    from aselin.analysis.orbits import SIMULATION_STARTS
    from aselin.sim.freeplay import simulate_freeplay

    result = exact_lco_analysis(design, speeds=speeds, continuation=False)
    count = 0
    for speed in map(float, result.df.speeds):
        if speed in result.df.unstable_speeds:
            continue
        stable = [o for o in result.orbits if o.speed == speed and o.stable]
        for start in SIMULATION_STARTS:
            run = simulate_freeplay(design, speed, beta0=start * design.freeplay.half_gap, t_end=t_end)
            cycle = _periodic(run)
            if cycle is None:
                continue
            count += 1
            ratio, frequency = cycle
            assert any(
                abs(o.amplitude_ratio / ratio - 1) < 5e-3
                and abs(o.frequency_hz / frequency - round(o.frequency_hz / frequency))
                < 5e-3 * o.frequency_hz / frequency
                and round(o.frequency_hz / frequency) >= 1
                for o in stable
            ), (speed, start, cycle, [(o.amplitude_ratio, o.frequency_hz) for o in stable])
    return count


@pytest.fixture(scope="module")
def literature_1deg(literature):
    return literature.with_values({"freeplay.gap_deg": 1.0})


@pytest.mark.parametrize(
    ("speed", "amplitude_ratio", "frequency_hz"),
    [
        (55.0, 1.7596, 4.348),  # the case: DF seeds and continuation gave two unstable orbits only
        (65.0, 2.0556, 5.266),
    ],
)
def test_the_literature_wings_stable_cycles_are_listed(literature_1deg, speed, amplitude_ratio, frequency_hz):
    """The literature wing with a 1 deg gap: at 55 and 65 m/s the DF's seeds lead to unstable orbits
    only (Floquet 2.4 and 2.1), but simulations from rest settle on a stable cycle; the exact method
    lists it (the numbers are where 20 s simulations settle: validate-lco's 4.29 Hz at 53.6 m/s and
    4.57 Hz at 58.3 m/s lie on the same branch), and every repeating simulation is one of its orbits."""
    result = exact_lco_analysis(literature_1deg, speeds=[speed], continuation=False)
    stable = [o for o in result.orbits if o.stable]
    assert any(
        o.amplitude_ratio == pytest.approx(amplitude_ratio, rel=5e-4)
        and o.frequency_hz == pytest.approx(frequency_hz, rel=5e-4)
        for o in stable
    )
    assert _assert_lists_every_settled_cycle(literature_1deg, [speed]) >= 2


def test_conners_section_at_half_its_flutter_speed_has_its_stable_cycle_listed(conner):
    """Conner et al.'s section at U/U_f = 0.5 (11.92 m/s): the motion settles on a stable 5.07 Hz
    cycle, which the exact method lists (before issue 30 it found only unstable ones)."""
    result = exact_lco_analysis(conner, speeds=[11.92], continuation=False)
    assert any(o.stable and o.frequency_hz == pytest.approx(5.065, abs=0.01) for o in result.orbits)
    assert _assert_lists_every_settled_cycle(conner, [11.92]) >= 1


def test_the_orbits_at_a_speed_do_not_depend_on_the_other_speeds_listed(baseline):
    """The baseline's EMA with a 0.3 deg gap: at 60 m/s the same stable orbit whether 40 m/s is
    listed before it or not (it was missing with 40 m/s listed)."""
    design = baseline.with_values({"freeplay.gap_deg": 0.3})
    alone = exact_lco_analysis(design, speeds=[60.0], continuation=False)
    after = exact_lco_analysis(design, speeds=[40.0, 60.0], continuation=False)
    (orbit,) = [o for o in alone.orbits if o.stable]
    assert any(_same_orbit(orbit, o) for o in after.orbits if o.speed == 60.0 and o.stable)


def _same_orbit(a, b) -> bool:
    return abs(a.period_s / b.period_s - 1) < 1e-6 and abs(a.amplitude_ratio / b.amplitude_ratio - 1) < 2e-3


@settings(max_examples=int(os.environ.get("ASELIN_PROPERTY_EXAMPLES", "5")), deadline=None)
@given(
    case=st.sampled_from(["literature", "conner"]),
    fractions=st.lists(st.floats(0.3, 0.99), min_size=1, max_size=2, unique=True),
)
def test_every_cycle_a_simulation_settles_on_is_a_listed_stable_orbit(case, fractions):
    """Property (issue 30): at any speeds (a fraction of the linear flutter speed, one or two of
    them, so that continuation from one to the other plays its part), every simulation from the
    usual starts that settles on a repeating cycle has a stable exact orbit within 0.5 %."""
    design = _CASES[case]()
    flutter = {"literature": 74.81073, "conner": 23.845877}[case]
    _assert_lists_every_settled_cycle(design, sorted(f * flutter for f in fractions))


def _literature_1deg():
    from aselin.design import load_design

    return load_design(DESIGNS / "literature.toml", {"freeplay.gap_deg": 1.0})


def _conner():
    from aselin.design import load_design

    return load_design(DESIGNS / "conner.toml")


_CASES = {"literature": _literature_1deg, "conner": _conner}


# --- an orbit's RMS against an independent computation (issue 30 item 6) -----------------------

CENTRE = 0.6 * DELTA  # the offset oscillator's centre


class _Offset(_Oscillator):
    """y'' + k (y - CENTRE) = 0 in every region (the gap's edges only mark the section): its cycles
    y = CENTRE + R cos(omega t) are asymmetric about the gap."""

    def model(self, region):
        return _second_order(K, 0.0, K)

    def constant_input(self, region):
        return np.array([0.0, 0.0, CENTRE])


def test_an_asymmetric_orbits_rms_is_that_of_its_rotation_about_its_mean():
    """The offset oscillator's cycle of radius R = 2 delta about CENTRE = 0.6 delta: analytically,
    A/delta = 2 (half its peak-to-peak), the period 2 pi / omega and the RMS of beta about its mean
    R / sqrt(2) (about zero it would be sqrt(CENTRE^2 + R^2 / 2), 9 % more)."""
    radius, omega = 2 * DELTA, math.sqrt(K)
    phase = -math.acos((DELTA - CENTRE) / radius)  # crossing +delta upwards
    x0 = np.array([DELTA, -radius * omega * math.sin(phase)])
    orbit = _orbit(_Flow(_Offset(), 0.0), x0, 2 * math.pi / omega)
    assert orbit.period_s == pytest.approx(2 * math.pi / omega, rel=1e-10)
    assert orbit.amplitude_ratio == pytest.approx(2.0, rel=1e-5)
    assert orbit.rms_beta == pytest.approx(radius / math.sqrt(2), rel=1e-6)


def test_an_orbits_rms_is_that_of_an_independent_integration(conner):
    """Conner's stable 11.4 Hz orbit at 20 m/s: the RMS of beta over its period, from scipy's
    adaptive Runge-Kutta on the same piecewise-linear equations (restarted at each gap edge, beta
    sampled uniformly from its dense output), equals the orbit's (the matrix exponentials') to 1e-6."""
    import scipy.integrate

    from aselin.sim.flow import NEGATIVE, POSITIVE

    point = next(p for p in lco_analysis(conner, speeds=[20.0]).points if p.frequency_hz > 10 and p.stable)
    orbit = orbit_from_df(conner, point)
    pieces = Pieces(conner, "spring", 20.0, saturate=False)
    delta, g = pieces.delta, pieces.g

    def field(region):
        m = pieces.model(region)
        a, b = m.state_matrix(20.0), m.input_matrix(20.0)
        u = pieces.constant_input(region)
        return lambda t, x: a @ x + b @ u

    def region_of(x, rising: float):
        d = g @ x
        side = POSITIVE if d > delta or (d == delta and rising > 0) else NEGATIVE if d < -delta else GAP
        return (side, 0, 0)

    beta_row = pieces.model((GAP, 0, 0)).c[pieces.model((GAP, 0, 0)).outputs.index("beta")]
    t, x, end = 0.0, orbit.state.copy(), orbit.period_s
    pieces_t, pieces_sol = [], []
    while t < end - 1e-12:
        region = region_of(x, g @ field((POSITIVE, 0, 0))(t, x))
        edges = [lambda s, y, e=e: g @ y - e for e in (delta, -delta)]
        for e in edges:
            e.terminal = True
        sol = scipy.integrate.solve_ivp(
            field(region), (t, end), x, rtol=1e-12, atol=1e-14 * np.abs(orbit.state).max(), dense_output=True,
            events=edges, first_step=1e-9,
        )  # fmt: skip
        pieces_t.append((t, sol.t[-1]))
        pieces_sol.append(sol.sol)
        t, x = float(sol.t[-1]), sol.y[:, -1]
        if sol.status == 1:  # stopped at an edge: step just past it into the next region
            t_next = t + 1e-12 * end
            x = sol.sol(t) + (t_next - t) * field(region)(t, sol.sol(t))
            t = t_next
    grid = np.linspace(0.0, end, 20001)[:-1]
    beta = np.empty_like(grid)
    for (t0, t1), sol in zip(pieces_t, pieces_sol, strict=True):
        inside = (grid >= t0) & (grid <= t1)
        beta[inside] = beta_row @ sol(grid[inside])
    rms = float(np.sqrt(np.mean((beta - beta.mean()) ** 2)))
    assert orbit.stable and orbit.frequency_hz > 10
    assert orbit.rms_beta == pytest.approx(rms, rel=1e-6)


@pytest.mark.parametrize(("actuator", "speed"), [("spring", 70.0), ("ema", 74.0), ("sha", 70.0)])
def test_the_compiled_trip_is_the_interpreted_one(baseline, monkeypatch, actuator, speed):
    """The exact flow's compiled trip (aselin/sim/kernel.py, on each piece's modes) is the
    interpreted one, from a simulated motion's crossing of the section: the same returns, period,
    Phi (the Jacobian Newton takes), fields on the section and watched points, to round-off. With
    no piece's modes the whole trip is handed to the interpreted one (exp(M h)'s powers, scipy's
    expm); with a record too short the compiled trip makes room and gives the same trip, to the bit."""
    from aselin.analysis import orbits
    from aselin.sim import flow as sim_flow

    design = baseline.with_values({"freeplay.gap_deg": 0.5})
    run = simulate_freeplay(design, speed, actuator=actuator, beta0=4 * design.freeplay.half_gap, t_end=3.0)
    x0, period = section_state(run), 1.0 / run.lco.frequency_hz
    assert x0 is not None

    def flow() -> _Flow:
        return _Flow(Pieces(design, actuator, speed, saturate=actuator == "ema"), speed)

    compiled = flow().trip(x0, period)
    short = flow()
    short._record = orbits._trip_record(short.n, short.n + sim_flow.EXTRA, 1, 4)
    again = short.trip(x0, period)
    interpreted = flow().interpreted_trip(x0, period)
    monkeypatch.setattr(sim_flow.Propagator, "modes", lambda self, key: None)
    taken, interpreted_trip = [], _Flow.interpreted_trip
    monkeypatch.setattr(_Flow, "interpreted_trip", lambda *args: taken.append(1) or interpreted_trip(*args))
    handed = flow().trip(x0, period)  # no modes: exp(M h)'s powers and scipy's expm throughout
    assert taken == [1] and compiled.switchings >= 4
    for other, tolerance in ((again, 0.0), (interpreted, 1e-9), (handed, 1e-9)):
        assert (other.returns, other.switchings) == (compiled.returns, compiled.switchings)
        assert other.period == pytest.approx(compiled.period, rel=tolerance, abs=0)
        for name in ("end", "phi", "f_minus", "f_plus", "points"):
            a, b = getattr(other, name), getattr(compiled, name)
            assert a.shape == b.shape
            np.testing.assert_allclose(a, b, rtol=0, atol=tolerance * np.abs(b).max())


class _Chatter(_Oscillator):
    """Pieces that push the motion back across the gap's positive edge from either side (an
    acceleration of 1 m/s^2 towards it, a weak spring and damper so that each piece has modes):
    started on the edge at rest, the motion switches at s = 0 again and again."""

    def model(self, region):
        return _second_order(1e-3, 1e-3, 1.0)

    def constant_input(self, region):
        return np.array([0.0, 0.0, -1.0 if region[0] != GAP else 1.0])


@pytest.mark.parametrize("interpreted", [False, True])
def test_a_motion_that_slides_on_the_gaps_edge_is_no_orbit(monkeypatch, interpreted):
    """Chattering across a switching surface is refused by the compiled trip (on the pieces'
    modes) and by the interpreted one alike, after nine switchings in a row at s = 0."""
    from aselin.sim import flow as sim_flow

    if interpreted:
        monkeypatch.setattr(sim_flow.Propagator, "modes", lambda self, key: None)
    with pytest.raises(OrbitError, match=r"^orbit: the motion slides on a switching surface at 0 m/s"):
        _Flow(_Chatter(), 0.0).trip(np.array([DELTA, 0.0]), 1.0)


def test_a_motion_at_rest_by_the_second_look_is_not_run_on(baseline, monkeypatch):
    """The baseline's spring hinge with a 0.3 deg gap at 17.68 m/s, started 2 half-gaps out: still
    switching at its 3 s look, inside the gap and quiet by its 8 s one, so it is recorded at rest
    there and not simulated on to 20 s; the 20 s simulation agrees (it ends inside the gap)."""
    from aselin.analysis import orbits
    from aselin.sim.freeplay import FreeplayRun

    design = baseline.with_values({"freeplay.gap_deg": 0.3})
    speed, delta = 17.675531510463337, design.freeplay.half_gap
    looks = []
    extended = FreeplayRun.extended
    monkeypatch.setattr(FreeplayRun, "extended", lambda run, t_end: looks.append(t_end) or extended(run, t_end))
    flow = _Flow(Pieces(design, "spring", speed, saturate=False), speed)
    _, motions = orbits._settled(flow, design, "spring", False, [], starts=(2.0,))
    assert looks == [orbits.LOOK_T, orbits.SECOND_LOOK_T]  # (freeplay_run runs its first look by extended too)
    assert [(m.outcome, m.amplitude_ratio) for m in motions] == [("rest", None)]
    run = simulate_freeplay(design, speed, beta0=2.0 * delta, t_end=orbits.SETTLE_T_END)
    assert run.lco.amplitude_ratio < 1.0
    early = simulate_freeplay(design, speed, beta0=2.0 * delta, t_end=orbits.LOOK_T)
    assert early.switches.size and early.switches[-1] >= 0.5 * orbits.LOOK_T  # not at rest at the first look
