"""The p-k method (analysis.pk) and the lag-state sweep against the published benchmarks, each
other and the analytic limits of Theodorsen's aerodynamics."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aselin.analysis.flutter import flutter_sweep
from aselin.analysis.pk import _locate, _nearest, _real_axis, pk_sweep
from aselin.analysis.static import reversal_speed
from aselin.analysis.sweep import sweep_model
from aselin.design import DesignError
from aselin.errors import InputError
from aselin.models.aeroelastic import airspeed_model
from aselin.models.structure import structure_airspeed_model, structure_matrices
from aselin.models.theodorsen import lag_function, theodorsen_function

from ..conftest import DESIGNS

# Conner, Tang, Dowell & Virgin (J. Fluids Struct. 11, 1997): the linear flutter speed of their
# section with the flap spring, "about 23.9 m/s" (designs/conner.toml).
CONNER_FLUTTER = 23.9  # [m/s]
# Hodges & Pierce (Introduction to Structural Dynamics and Aeroelasticity, 2nd ed., 2011), problem
# 5.5, as quoted in the comments of the public MATLAB reproduction AeronauticsToolbox
# (flutter/k_meth_2dof.m, "U_F = 2.170 b*omega_theta, omega_F = 0.6443 omega_theta") and of its
# steady-flow p method (flutter/P_meth_steady_flow.m, "V_F = 1.843, Omega_F / omega_theta = 0.5568",
# "V_D = 2.828"). Not checked against the book itself.
HP_FLUTTER, HP_FREQUENCY = 2.170, 0.6443  # U_F / (b omega_alpha), omega_F / omega_alpha
HP_STEADY_FLUTTER, HP_STEADY_FREQUENCY = 1.843, 0.5568
HP_REFERENCE_SPEED = 0.5 * 50.0  # b omega_alpha [m/s] of designs/hodges_pierce.toml


def test_conners_section_flutters_at_the_published_speed_by_both_methods(conner):
    """State space (Jones' lags) 23.85 m/s, p-k (exact C(k)) 24.02 m/s: -0.2 % and +0.5 %."""
    lagged, exact = flutter_sweep(conner), pk_sweep(conner)
    assert lagged.flutter_speed == pytest.approx(CONNER_FLUTTER, rel=0.01)
    assert exact.flutter_speed == pytest.approx(CONNER_FLUTTER, rel=0.01)
    assert lagged.flutter_speed != exact.flutter_speed  # two aerodynamics, not one result twice
    for r in (lagged, exact):
        assert r.mode_labels == ("plunge", "pitch", "flap")
        assert 5.0 < r.flutter_frequency_hz < 7.0  # between plunge and pitch (6.8, 8.4 Hz): coupled


def test_hodges_and_pierces_section_flutters_at_the_books_speed(hodges_pierce):
    """Lag states 2.1704 / 0.6443 (the book's 2.170 / 0.6443 to four digits, which suggests the book's
    number used R.T. Jones' approximation of C(k)); exact C(k) 2.1839 / 0.6490, +0.6 %."""
    lagged, exact = flutter_sweep(hodges_pierce), pk_sweep(hodges_pierce)
    speeds = [r.flutter_speed / HP_REFERENCE_SPEED for r in (lagged, exact)]
    frequencies = [2 * math.pi * r.flutter_frequency_hz / 50.0 for r in (lagged, exact)]
    assert speeds == pytest.approx([HP_FLUTTER] * 2, rel=0.01)
    assert frequencies == pytest.approx([HP_FREQUENCY] * 2, rel=0.01)
    assert speeds[0] == pytest.approx(speeds[1], rel=0.01)


def test_hodges_and_pierces_section_diverges_where_steady_theory_says(hodges_pierce):
    """U_D / (b omega_alpha) = r_alpha sqrt(mu / (1 + 2a)) = sqrt(8) = 2.828 (Hodges & Pierce's value;
    the steady moment about the axis, 2 pi rho U^2 b^2 (1/2 + a) alpha, against K_alpha)."""
    s = hodges_pierce.section
    mu = s.mass / (math.pi * hodges_pierce.aero.rho * s.semichord**2)
    analytic = s.r_alpha * math.sqrt(mu / (1 + 2 * s.a))
    for r in (flutter_sweep(hodges_pierce), pk_sweep(hodges_pierce)):
        assert r.divergence_speed / HP_REFERENCE_SPEED == pytest.approx(analytic, rel=1e-9)
    assert analytic == pytest.approx(2.828, abs=5e-4)


def _steady_flow_model(design):
    """Hodges & Pierce's steady-flow aerodynamics: only the circulatory lift of the angle, C = 1; no
    apparent mass, no damping."""
    steady = structure_matrices(design).frozen(1.0)
    zero = np.zeros_like(steady.aero_mass)
    return dataclasses.replace(steady, aero_mass=zero, aero_damping=zero)


def test_in_steady_flow_the_section_flutters_where_its_frequencies_merge(hodges_pierce):
    """Steady flow: det(K + q K_a - omega^2 M) has a double root omega^2 at flutter, a closed form in
    the dynamic pressure q (a discriminant); the sweep, the book (1.843 / 0.5568) and it agree."""
    m = _steady_flow_model(hodges_pierce)
    model = airspeed_model(m, rate_output=False, groups=("plunge", "pitch"))
    r = sweep_model(model, np.linspace(0.0, 100.0, 401))
    # omega^2 solves a omega^4 - b(q) omega^2 + c(q) = 0; flutter where b^2 = 4 a c (the smallest q)
    mass, k0, ka = m.mass, m.stiffness, m.rho * m.aero_stiffness

    def discriminant(q):
        k = k0 + q * ka
        a, c = np.linalg.det(mass), np.linalg.det(k)
        b = mass[0, 0] * k[1, 1] + mass[1, 1] * k[0, 0] - mass[0, 1] * k[1, 0] - mass[1, 0] * k[0, 1]
        return b * b - 4 * a * c, b / (2 * a)

    qs = np.linspace(0.0, 100.0**2, 100_001)
    values = np.array([discriminant(q)[0] for q in qs])
    q = qs[np.argmax(values < 0)]
    assert r.flutter_speed == pytest.approx(math.sqrt(q), rel=1e-3)
    assert r.flutter_speed / HP_REFERENCE_SPEED == pytest.approx(HP_STEADY_FLUTTER, rel=2e-3)
    omega = math.sqrt(discriminant(q)[1])
    assert omega / 50.0 == pytest.approx(HP_STEADY_FREQUENCY, rel=2e-3)


@pytest.mark.parametrize("k_beta", [1e3, 1e4, 1e5, None])
def test_on_the_strip_wing_p_k_with_the_lag_states_c_of_k_is_the_state_space_result(literature, k_beta):
    """Same aerodynamics, two methods: at a crossing the root is on the axis, where p-k's C(i k) and
    the lag states' C(p b / V) are the same number, so the flutter speeds agree to 1e-9 (both are
    root-found to 1e-12); the exact C(k) moves them by the approximation's own error."""
    design = literature.with_values({"aero.model": "theodorsen"})
    design = design.without_control_surface() if k_beta is None else design.with_values(
        {"control_surface.stiffness_per_span": k_beta}
    )  # fmt: skip
    state_space = flutter_sweep(design)
    lagged = pk_sweep(design, lift_deficiency=lag_function)
    exact = pk_sweep(design)
    assert lagged.flutter_speed == pytest.approx(state_space.flutter_speed, rel=1e-9)
    assert lagged.flutter_frequency_hz == pytest.approx(state_space.flutter_frequency_hz, rel=1e-9)
    assert exact.flutter_speed == pytest.approx(state_space.flutter_speed, rel=0.03)
    assert exact.flutter_speed != pytest.approx(state_space.flutter_speed, rel=1e-6)


def test_the_p_k_methods_model_is_affine_in_c(literature):
    """A(V, C) = A(V, 0) + C (A(V, 1) - A(V, 0)): the premise of the iteration, checked at C = 0.37."""
    design = literature.with_values({"aero.model": "theodorsen"})
    models = [structure_airspeed_model(design, lift_deficiency=c) for c in (0.0, 0.37, 1.0)]
    for speed in (0.0, 40.0, 130.0):
        a0, a, a1 = (m.state_matrix(speed) for m in models)
        np.testing.assert_allclose(a, a0 + 0.37 * (a1 - a0), rtol=0, atol=1e-12 * np.abs(a1).max())


@settings(max_examples=25, deadline=None)
@given(speed=st.floats(5.0, 150.0), k=st.floats(0.01, 3.0))
def test_the_lag_states_are_the_frozen_model_with_their_own_c_of_k_at_every_frequency(literature, speed, k):
    """Eliminating the lag states at s = i omega (a Schur complement) leaves the state matrix of the
    model with C(k) frozen at Jones' C(k) = 1 - sum A_i i k / (i k + b_i), k = omega b / V."""
    design = literature.with_values({"aero.model": "theodorsen"})
    lagged = structure_airspeed_model(design).state_matrix(speed)
    frozen = [structure_airspeed_model(design, lift_deficiency=c).state_matrix(speed) for c in (0.0, 1.0)]
    n = frozen[0].shape[0]
    s = 1j * k * speed / (design.wing.chord / 2)
    ss, sl, ls, ll = lagged[:n, :n], lagged[:n, n:], lagged[n:, :n], lagged[n:, n:]
    reduced = ss + sl @ np.linalg.solve(s * np.eye(ll.shape[0]) - ll, ls)
    c = complex(lag_function(k))
    expected = frozen[0] + c * (frozen[1] - frozen[0])
    np.testing.assert_allclose(reduced, expected, rtol=0, atol=1e-9 * np.abs(expected).max())


def test_every_root_is_the_fixed_point_of_the_p_k_iteration(conner):
    """At each speed each p-k root is an eigenvalue of A(V, C(k)) with k = |Im p| b / V."""
    r = pk_sweep(conner, np.linspace(0.0, 30.0, 31))
    models = [structure_airspeed_model(conner, lift_deficiency=c) for c in (0.0, 1.0)]
    for speed, roots in zip(r.speed[1::6], r.eigenvalues[1::6], strict=True):
        for p in roots:
            c = complex(theodorsen_function(abs(p.imag) * conner.section.semichord / speed))
            a0, a1 = (m.state_matrix(speed) for m in models)
            lam = np.linalg.eigvals(a0 + c * (a1 - a0))
            assert np.min(np.abs(lam - p)) <= 1e-8 * np.abs(lam).max()


def test_the_p_k_method_refuses_the_quasi_steady_model(literature):
    with pytest.raises(DesignError, match="theodorsen"):
        pk_sweep(literature)


def _same_crossings(a, b) -> None:
    assert [(c.mode, c.kind) for c in a.crossings] == [(c.mode, c.kind) for c in b.crossings]
    for x, y in zip(a.crossings, b.crossings, strict=True):
        assert x.speed == pytest.approx(y.speed, rel=1e-9)
        assert x.frequency_hz == pytest.approx(y.frequency_hz, rel=1e-9)


@pytest.mark.parametrize("kind", ["spring", "ema", "sha", "ema-failed"])
def test_p_k_with_the_lag_states_c_of_k_is_the_state_space_sweep_on_every_hinge(baseline, kind):
    """The second method on the wing with its actuators: p-k iterated on the model without lag
    states, with the lag states' own C(k), finds the state-space sweep's crossings (speed,
    frequency, mode, kind) to 1e-9 on the spring, EMA, SHA and failed-EMA hinges (where the two
    meet, the root is on the axis and both use one C; measured 1e-15 to 1e-13, so 1e-9 leaves four
    orders for the iteration's stopping tolerance). The failed EMA's damper-held surface has a
    heavily damped root the iteration may leave open; the others' labels and divergence agree too."""
    design = baseline.with_values({"aero.model": "theodorsen"})
    pk = pk_sweep(design, actuator=kind, lift_deficiency=lag_function)
    state_space = flutter_sweep(design, actuator=kind)
    _same_crossings(pk, state_space)
    assert pk.flutter_speed is not None and pk.title == design.name
    assert pk.reversal_speed == reversal_speed(design)  # wiring: its physics is in tests/analysis/test_static.py
    assert pk.divergence_speed == pytest.approx(state_space.divergence_speed, rel=1e-9)
    assert pk.n_modes == pk.eigenvalues.shape[1] == {"spring": 3, "ema": 6, "sha": 5, "ema-failed": 4}[kind]
    if kind != "ema-failed":  # its zero root (the free surface) has no energy to label it by
        assert pk.mode_labels == state_space.mode_labels[: pk.n_modes]


def test_the_emas_p_k_sweep_is_the_same_whatever_actuator_the_hinge_flies(baseline):
    """A design whose hinge.actuator is the SHA swept with the EMA named: the EMA's loops (its designed
    gains) hold the surface, as on the EMA-hinged design."""
    design = baseline.with_values({"aero.model": "theodorsen"})
    sha = design.with_values({"hinge.actuator": "sha"})
    _same_crossings(
        pk_sweep(sha, actuator="ema", lift_deficiency=lag_function),
        pk_sweep(design, actuator="ema", lift_deficiency=lag_function),
    )


def test_a_coarse_grid_is_followed_on_the_fine_one(literature):
    """Given 8 speeds, the sweep reports those 8, its roots at them are the default grid's roots
    there to 1e-9 (followed on TRACKING_POINTS speeds in between, not jumped), and its crossings are
    the same (root-found, not read off the grid); two crossings and a recovery (k_beta = 1e3)."""
    design = literature.with_values({"aero.model": "theodorsen", "control_surface.stiffness_per_span": 1e3})
    full = pk_sweep(design, lift_deficiency=lag_function)
    given = full.speed[::57]
    coarse = pk_sweep(design, given, lift_deficiency=lag_function, title="coarse")
    np.testing.assert_array_equal(coarse.speed, given)
    np.testing.assert_allclose(coarse.eigenvalues, full.eigenvalues[::57], rtol=1e-9, atol=1e-9)
    _same_crossings(coarse, full)
    assert [c.kind for c in coarse.crossings] == ["onset", "onset", "recovery"] and coarse.title == "coarse"


def test_a_mode_already_unstable_at_the_first_speed_is_reported_so(literature):
    """From 50 m/s (past the k_beta = 1e3 wing's first onset, 45.77 m/s) the first mode is unstable
    at the start, as the state-space sweep of the same speeds says; the next onset is still found."""
    design = literature.with_values({"aero.model": "theodorsen", "control_surface.stiffness_per_span": 1e3})
    speeds = np.linspace(50.0, 100.0, 11)
    pk = pk_sweep(design, speeds, lift_deficiency=lag_function)
    state_space = flutter_sweep(design, speeds)
    assert pk.unstable_at_start == state_space.unstable_at_start == (1,)
    _same_crossings(pk, state_space)
    assert [(c.mode, c.kind) for c in pk.crossings] == [(2, "onset")]  # 52.66 m/s


def test_a_c_of_k_without_a_p_k_solution_is_refused(conner):
    """A lift deficiency that jumps between 1 and 0.2 with k has no root with omega = Im p for a
    lightly damped mode: one error naming the speed, never a root that is not a fixed point."""

    def jumping(k):
        return np.where(np.sin(40 * np.asarray(k, dtype=float)) > 0, 1.0, 0.2) + 0j

    with pytest.raises(DesignError, match=r"sweep: the p-k iteration did not converge at [\d.]+ m/s"):
        pk_sweep(conner, lift_deficiency=jumping)


def test_an_actuator_needs_a_control_surface_and_a_strip_wing(binary, conner):
    with pytest.raises(
        DesignError, match=r"^control_surface: missing, expected a table: no surface for the ema to hold$"
    ):
        pk_sweep(binary.with_values({"aero.model": "theodorsen"}), actuator="ema")
    with pytest.raises(InputError, match=r"^actuator: got 'ema', expected 'spring': a typical section's flap"):
        pk_sweep(conner, actuator="ema")


def test_at_rest_the_roots_are_the_structures_whatever_c(literature):
    """At 0 m/s there is no circulation: the roots are those of the model with any C(k), here 0.37."""
    design = literature.with_values({"aero.model": "theodorsen"})
    r = pk_sweep(design, [0.0, 10.0])
    lam = np.linalg.eigvals(structure_airspeed_model(design, lift_deficiency=0.37).state_matrix(0.0))
    for p in r.eigenvalues[0]:
        assert np.min(np.abs(lam - p)) <= 1e-10 * np.abs(lam).max()


def test_a_crossing_in_the_sweeps_last_step_is_found(literature):
    """A sweep that ends 0.003 m/s past the k_beta = 1e3 wing's first onset (45.7669 m/s, between its
    last two speeds) and one that starts 0.007 m/s below it (stable at the start): both find it."""
    design = literature.with_values({"aero.model": "theodorsen", "control_surface.stiffness_per_span": 1e3})
    onset = flutter_sweep(design).flutter_speed
    for speeds in (np.linspace(40.0, onset + 0.003, 5), np.linspace(onset - 0.007, 50.0, 5)):
        r = pk_sweep(design, speeds, lift_deficiency=lag_function)
        assert r.unstable_at_start == () and r.flutter_speed == pytest.approx(onset, rel=1e-9)


class _Following:
    """A stand-in for the p-k iteration: its one root is ``followed(V)`` when followed from a start at
    most ``reach`` m/s below (the start's speed is its imaginary part), and ``lost`` (another mode's
    root) when followed further: a mode lost in one long step."""

    def __init__(self, reach: float, followed, lost: float) -> None:
        self.reach, self.followed, self.lost = reach, followed, lost

    def roots(self, speed, start):
        real = self.followed(speed) if speed - start[0].imag <= self.reach else self.lost
        return np.array([complex(real, speed)]), 1.0


START = np.array([complex(-0.3, 1.0)])  # the root at 1 m/s, stable


@pytest.mark.parametrize("sign", [1.0, -1.0])  # an onset, and a recovery (unstable at 1 m/s)
def test_a_crossing_is_found_where_one_step_loses_the_mode(sign):
    """Followed in one step from 1 to 2 m/s the root is another mode's, on the same side of the axis
    (no sign change): the interval is halved until the mode is followed, and its crossing, 1.3 m/s,
    found."""
    following = _Following(0.6, lambda v: sign * (v - 1.3), sign * -5.0)
    speed, root = _locate(following, 1.0, 2.0, np.array([complex(sign * -0.3, 1.0)]), 0, radius=1.0)
    assert speed == pytest.approx(1.3, rel=1e-12) and abs(root.real) < 1e-9


@pytest.mark.parametrize("lost", [-5.0, 5.0])
def test_a_jump_to_another_modes_root_is_not_a_crossing(lost):
    """A mode that stays stable (Re p = -0.3) while its one-step root is another mode's, stable or
    unstable (the sign change is then a jump, where the root-finding would stop): refused, never a
    crossing at a root off the axis."""
    with pytest.raises(DesignError, match=r"sweep: the p-k root of mode 0 jumps to another mode's near 2 m/s"):
        _locate(_Following(0.6, lambda v: -0.3, lost), 1.0, 2.0, START, 0, radius=1.0)


def test_a_root_within_the_neutral_band_at_the_step_start_crosses_at_its_edge():
    """At 1 m/s the root is on the axis to round-off (+1e-12, within the neutral band: stable, as
    the sweep's flags say), at 2 m/s clearly unstable: no sign change of Re p over the step, but the
    flags changed, so the crossing is where the root leaves the band, just above 1 m/s."""
    start = np.array([complex(1e-12, 1.0)])
    speed, root = _locate(_Following(2.0, lambda v: 1e-12 + (v - 1.0), -5.0), 1.0, 2.0, start, 0, radius=1.0)
    assert speed == pytest.approx(1.0, abs=1e-9) and abs(root.real) < 1e-9


def test_each_mode_takes_its_own_nearest_root():
    """The nearest root in the estimate's half-plane, never one taken by an earlier mode; where two
    real roots merge into a pair the second takes its conjugate; a mode below the axis takes the
    conjugates (the roots of A(V, conj C)); and the largest |lambda| of all the matrices' roots."""
    lam = np.array([[1j, 3j, -4.0], [1j, 3j, -7.0]])
    chosen, radius = _nearest(lam, np.array([1.0j, 1.01j]))
    np.testing.assert_array_equal(chosen, [1j, 3j])  # the second is nearest 1j too, but it is taken
    assert radius == 7.0  # of the second mode's matrix
    pair = np.array([[-1 + 0.2j, -1 - 0.2j, -6.0]] * 2)
    chosen, _ = _nearest(pair, np.array([-0.9 + 0j, -1.1 + 0j]))
    np.testing.assert_array_equal(chosen, [-1 + 0.2j, -1 - 0.2j])
    chosen, _ = _nearest(np.array([[-1 + 0.2j, -0.5 - 2j, -6.0]]), np.array([-1 - 0.25j]))
    assert chosen[0] == -1 - 0.2j  # the conjugate of the upper root, not the lower root -0.5 - 2j
    chosen, _ = _nearest(np.array([[2 - 0.1j, -1 + 0.5j]]), np.array([2 + 0.1j]))
    assert chosen[0] == -1 + 0.5j  # the nearest, 2 - 0.1j, is in the other half-plane
    chosen, _ = _nearest(np.array([[-1 - 0.02j, -1 + 0.5j]]), np.array([-1 - 0.01j]))
    assert chosen[0] == -1 - 0.5j  # below the axis: conj(-1 - 0.02j) is above it, though nearer
    chosen, _ = _nearest(np.array([[-1.0, -3 + 2j]]), np.array([-1 - 0.01j]))
    assert chosen[0] == -1.0  # a pair's lower root that turned real takes the real root
    chosen, _ = _nearest(np.array([[-1.0, -3.0]] * 2, dtype=complex), np.array([-1.0 + 0j, -1.01 + 0j]))
    np.testing.assert_array_equal(chosen, [-1.0, -3.0])  # two real modes near one real root: the next one


def test_round_off_imaginary_parts_are_put_on_the_real_axis_row_by_row():
    lam = np.array([[3.0 + 1e-11j, 1j], [1e-11 + 1e-11j, 2e-11 + 1e-21j]])
    out = _real_axis(lam)
    np.testing.assert_array_equal(out[0], [3.0, 1j])  # 1e-11 of a row whose largest root is 3
    np.testing.assert_array_equal(out[1], [1e-11 + 1e-11j, 2e-11])  # a row of tiny roots keeps its own scale
    assert out.dtype == complex


def test_flutter_past_divergence_is_found_by_both_methods(literature):
    """An aft elastic axis (0.55 c): the wing diverges at 153 m/s, a real root through zero (left to
    the steady model), and two modes flutter past it, at 190 and 195 m/s: p-k with the lag states'
    C(k) finds both, as the state space does."""
    design = literature.with_values({"aero.model": "theodorsen", "wing.elastic_axis": 0.55})
    pk = pk_sweep(design, lift_deficiency=lag_function)
    state_space = flutter_sweep(design)
    _same_crossings(pk, state_space)
    assert len(pk.crossings) == 2 and pk.divergence_speed < pk.crossings[0].speed


# --- p-k against the state space: crossings one finds and the other does not (issue 30) ------


def _crossing(speed, frequency, kind="onset"):
    from aselin.analysis.sweep import Crossing

    return Crossing(speed, frequency, 0, kind)


def test_unmatched_crossings_by_hand():
    """Same kind within 10 % in speed and frequency: matched, each once; else listed, by speed."""
    from aselin.analysis.pk import unmatched_crossings

    pk = (_crossing(100.0, 5.0), _crossing(150.0, 5.0, "recovery"), _crossing(180.0, 13.0))
    ss = (_crossing(108.0, 5.4), _crossing(150.0, 5.0), _crossing(201.0, 13.0), _crossing(101.0, 5.0))
    lost = unmatched_crossings(pk, ss)
    assert [(u.found_by, u.speed, u.kind) for u in lost] == [
        ("state-space", 108.0, "onset"),  # 101 is the nearer match of p-k's 100
        ("pk", 150.0, "recovery"),  # the state space's 150 is an onset
        ("state-space", 150.0, "onset"),
        ("pk", 180.0, "onset"),  # 201 is 10.4 % away
        ("state-space", 201.0, "onset"),
    ]
    assert unmatched_crossings(ss[:1], pk[:1]) == ()  # 8 % in speed and in frequency


def test_pk_notes_the_crossings_the_state_space_finds_and_it_does_not(literature, conner, capsys):
    """Conner's section: both methods find the one onset (23.85 and 24.02 m/s), nothing unmatched.
    The literature wing under Theodorsen's aerodynamics: the state space finds a second onset
    (13.8 Hz, 185 m/s) that p-k does not; the result lists exactly the crossings of the two sweeps
    that have no counterpart (computed here from both), the JSON holds them, the table says so,
    and a state-space result is not cross-checked (null)."""
    from aselin.cli import main

    assert pk_sweep(conner).unmatched_crossings == ()
    design = literature.with_values({"aero.model": "theodorsen"})
    pk, ss = pk_sweep(design), flutter_sweep(design)
    assert ss.unmatched_crossings is None and ss.to_json()["unmatched_crossings"] is None

    def near(a, others):
        return any(
            a.kind == b.kind
            and abs(a.speed - b.speed) < 0.1 * a.speed
            and abs(a.frequency_hz - b.frequency_hz) < 0.1 * a.frequency_hz
            for b in others
        )

    expected = [("state-space", c.speed) for c in ss.crossings if not near(c, pk.crossings)]
    expected += [("pk", c.speed) for c in pk.crossings if not near(c, ss.crossings)]
    assert expected and sorted(expected, key=lambda e: e[1]) == [(u.found_by, u.speed) for u in pk.unmatched_crossings]
    assert any(u.found_by == "state-space" and u.frequency_hz > 13 for u in pk.unmatched_crossings)
    assert pk.to_json()["unmatched_crossings"] == [u.to_json() for u in pk.unmatched_crossings]
    args = ["flutter", str(DESIGNS / "literature.toml"), "--method", "pk", "--set", 'aero.model="theodorsen"']
    assert main(args) == 0
    assert "NOTE: the state-space sweep (lag states) finds an onset at 184.96 m/s" in capsys.readouterr().out
