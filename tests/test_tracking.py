"""Mode tracking on a case with a known answer: two uncoupled oscillators whose frequencies
cross while one of them loses its damping at the very speed where they cross."""

from __future__ import annotations

import numpy as np
import pytest

from aselin.analysis.flutter import sweep_model
from aselin.analysis.tracking import mac, track_modes
from aselin.models.airspeed import AirspeedModel


def _crossing_oscillators() -> AirspeedModel:
    """x1'' + 2 c1 x1' + w1^2 x1 = 0 with w1 = 10 + V, c1 = 0.3 (always damped);
    x2'' + 2 c2 x2' + w2^2 x2 = 0 with w2 = 20 - V, c2 = 0.5 - 0.1 V (undamped at V = 5).
    Both coefficients are polynomials of degree <= 2 in V, as an AirspeedModel requires."""
    a = np.zeros((3, 4, 4))
    a[0, 0, 2] = a[0, 1, 3] = 1.0
    # -w1^2 = -(100 + 20 V + V^2); -w2^2 = -(400 - 40 V + V^2)
    a[0, 2, 0], a[1, 2, 0], a[2, 2, 0] = -100.0, -20.0, -1.0
    a[0, 3, 1], a[1, 3, 1], a[2, 3, 1] = -400.0, 40.0, -1.0
    a[0, 2, 2] = -0.6
    a[0, 3, 3], a[1, 3, 3] = -1.0, 0.2
    return AirspeedModel(
        a=a,
        b=np.zeros((3, 4, 1)),
        c=np.eye(4)[:2],
        d=np.zeros((2, 1)),
        states=("x1", "x2", "x1_dot", "x2_dot"),
        inputs=("u",),
        outputs=("x1", "x2"),
        state_groups=("first", "second", "first", "second"),
        energy_weights=np.ones(4),
    )


def test_tracking_follows_crossing_frequencies():
    speeds = np.linspace(0.0, 10.0, 24)  # V = 5 falls between grid points
    r = sweep_model(_crossing_oscillators(), speeds)
    assert r.mode_labels == ("first", "second")
    w1 = 10 + speeds
    w2 = 20 - speeds
    c2 = 0.5 - 0.1 * speeds
    np.testing.assert_allclose(r.modes[:, 0].imag, np.sqrt(w1**2 - 0.3**2), rtol=1e-12)
    np.testing.assert_allclose(r.modes[:, 1].imag, np.sqrt(w2**2 - c2**2), rtol=1e-12)
    np.testing.assert_allclose(r.modes[:, 1].real, -c2, atol=1e-12)


def test_crossing_is_located_on_the_tracked_mode():
    r = sweep_model(_crossing_oscillators(), np.linspace(0.0, 10.0, 24))
    assert len(r.crossings) == 1
    c = r.crossings[0]
    assert (c.mode, c.kind) == (1, "onset")
    assert c.speed == pytest.approx(5.0, rel=1e-9)
    assert c.frequency_hz == pytest.approx(15.0 / (2 * np.pi), rel=1e-9)
    assert r.divergence_speed is None


def test_track_modes_undoes_a_shuffle():
    rng = np.random.default_rng(0)
    model = _crossing_oscillators()
    lam, vec = np.linalg.eig(model.state_matrix(np.linspace(0.0, 10.0, 40)))
    reference = np.take_along_axis(lam, track_modes(lam, vec), axis=1)
    perms = np.array([rng.permutation(4) for _ in range(40)])
    lam_s = np.take_along_axis(lam, perms, axis=1)
    vec_s = np.take_along_axis(vec, perms[:, None, :], axis=2)
    tracked = np.take_along_axis(lam_s, track_modes(lam_s, vec_s), axis=1)
    # Same paths, possibly in another column order fixed by the first step.
    first = [int(np.argmin(np.abs(reference[0] - x))) for x in tracked[0]]
    np.testing.assert_allclose(tracked, reference[:, first], rtol=1e-12)


def test_mac_is_one_for_the_same_vector_and_phase_invariant():
    rng = np.random.default_rng(1)
    v = rng.normal(size=(5, 3)) + 1j * rng.normal(size=(5, 3))
    m = mac(v, v * np.exp(1j * 0.7) * 3.0)
    np.testing.assert_allclose(np.diag(m), 1.0, rtol=1e-12)
    assert np.all((m >= 0) & (m <= 1 + 1e-12))


def test_crossing_on_a_grid_point_is_found_once():
    r = sweep_model(_crossing_oscillators(), np.linspace(0.0, 10.0, 23))  # V = 5 is the 12th point
    assert [(c.mode, c.kind) for c in r.crossings] == [(1, "onset")]
    assert r.crossings[0].speed == pytest.approx(5.0, rel=1e-6)
