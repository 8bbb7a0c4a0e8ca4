"""Structural and aerodynamic parts (models.parts, models.strip_theory): the strip integrals
against the thesis's closed forms, and a structure given as data that every analysis runs on
unchanged."""

from __future__ import annotations

import contextlib
import dataclasses

import numpy as np
import pytest

from aselin import assembly
from aselin.analysis.flutter import flutter_sweep
from aselin.analysis.gust import gust_response
from aselin.analysis.lco import lco_analysis
from aselin.analysis.loops import design_loops
from aselin.analysis.pk import pk_sweep
from aselin.assembly import assemble
from aselin.models import structure
from aselin.models.aero import strip_coefficients
from aselin.models.aeroelastic import airspeed_model
from aselin.models.parts import Strips, StructuralPart, join
from aselin.models.structure import structure_matrices
from aselin.sim import flow
from aselin.sim.freeplay import simulate_freeplay
from aselin.synthesis import loops as synthesis_loops


def test_quasi_steady_strips_integrate_to_the_thesis_wing(literature):
    """The assumed modes (y/s)^2, y/s, 1 integrated in closed form (the thesis's wing matrices,
    after Wright & Cooper): B and C per rho V and rho V^2, the gust vector and the steady lift."""
    w, cs, aero = literature.wing, literature.control_surface, literature.aero
    s, c = w.semi_span, w.chord
    k = strip_coefficients(aero.lift_slope, w.elastic_axis, cs.hinge)
    m = structure_matrices(literature)
    damping = np.array(
        [
            [c * s * k.a_w / 10, 0.0, 0.0],
            [-(c**2) * s * k.b_w / 8, -(c**3) * s * aero.Mthetadot / 24, 0.0],
            [-(c**2) * s * k.c_w / 6, 0.0, -(c**3) * s * aero.Mbetadot / 8],
        ]
    )
    stiffness = np.array(
        [
            [0.0, c * s * k.a_w / 8, c * s * k.a_c / 6],
            [0.0, -(c**2) * s * k.b_w / 6, -(c**2) * s * k.b_c / 4],
            [0.0, -(c**2) * s * k.c_w / 4, -(c**2) * s * k.c_c / 2],
        ]
    )
    np.testing.assert_allclose(m.aero_damping, damping, rtol=1e-13, atol=1e-13 * np.abs(damping).max())
    np.testing.assert_allclose(m.aero_stiffness, stiffness, rtol=1e-13, atol=1e-13 * np.abs(stiffness).max())
    np.testing.assert_allclose(m.gust, [-c * s * k.a_w / 6, c**2 * s * k.b_w / 4, c**2 * s * k.c_w / 2], rtol=1e-13)
    np.testing.assert_allclose(m.lift, [0.0, c * s * k.a_w / 2, c * s * k.a_c], rtol=1e-13, atol=1e-15)
    assert not m.aero_mass.any()


def test_theodorsen_strips_need_one_lag_pair_per_spanwise_shape(literature, conner):
    wing = structure_matrices(literature.with_values({"aero.model": "theodorsen"}))
    assert wing.circulation.forces.shape == (3, 3)  # (y/s)^2, y/s and 1
    assert wing.circulation.names == ("q_b", "q_t", "q_beta")
    assert structure_matrices(conner).circulation.forces.shape == (1, 3)  # a section: one shape


def test_strips_refuse_inconsistent_shapes():
    with pytest.raises(ValueError, match="width"):
        Strips(np.zeros(2), np.ones(3), np.ones(2), np.zeros(2), np.ones(2), np.zeros((2, 3, 1)))
    with pytest.raises(ValueError, match="shapes"):
        Strips(np.zeros(2), np.ones(2), np.ones(2), np.zeros(2), np.ones(2), np.zeros((2, 2, 1)))


# --- a structure given as data, through every analysis ------------------------------------


@contextlib.contextmanager
def structure_as(monkeypatch, transform):
    """Every design's structural part replaced by ``transform`` of it, and the systems assembled
    before forgotten (a process builds each design's system once), on entry and on exit."""
    with monkeypatch.context() as patch:
        built_in = structure.structural_part
        patch.setattr(structure, "structural_part", lambda d: transform(built_in(d)))
        forget()
        try:
            yield
        finally:
            forget()


def forget() -> None:
    """Forget the systems and freeplay regions built in this process (memoised per design)."""
    for memo in (assembly._assembled, flow.region_model, flow.drive_far_side):
        memo.cache_clear()


# Modal coordinates that mix bending and twist (q_b, q_t) = T (m1, m2); the surface's rotation stays last.
MIX = np.array([[0.8, 0.3, 0.0], [-0.5, 1.1, 0.0], [0.0, 0.0, 1.0]])


def as_data(part: StructuralPart) -> StructuralPart:
    """``part`` as a user's modal model would give it: its matrices and its modes' plunge, twist
    and control rotation tabulated at 5 Gauss strips (not the 3 of the built-in part), in
    coordinates that are combinations of bending and twist. A change of coordinates moves no root:
    every analysis must give the same answers."""
    st = part.strips
    span = float(st.y.max() + st.y.min())  # the Gauss points are symmetric about mid-span
    xi, w = np.polynomial.legendre.leggauss(5)
    eta = (xi + 1) / 2
    table = np.zeros((eta.size, 3, part.n))
    table[:, 0, 0], table[:, 1, 1] = eta**2, eta
    if part.has_control:
        table[:, 2, 2] = 1.0
    t = MIX[: part.n, : part.n]
    strips = Strips(
        y=span * eta,
        width=span * w / 2,
        semichord=np.full(eta.size, st.semichord[0]),
        elastic_axis=np.full(eta.size, st.elastic_axis[0]),
        hinge=np.full(eta.size, st.hinge[0]),
        shapes=table @ t,
    )
    return StructuralPart(
        name="modes given as data",
        coordinates=("m1", "m2", "q_beta")[: part.n],
        groups=("mode 1", "mode 2", "control")[: part.n],
        outputs=part.outputs,  # the tip's deflection and twist (q = T m) and beta
        recovery=t,
        mass=t.T @ part.mass @ t,
        damping=t.T @ part.damping @ t,
        stiffness=t.T @ part.stiffness @ t,
        has_control=part.has_control,
        strips=strips,
    )


@pytest.mark.parametrize("model", ["quasi-steady", "theodorsen"])
def test_a_structure_given_as_data_flutters_as_the_wing(baseline, model, monkeypatch):
    design = baseline.with_values({"aero.model": model, "wing.damping_ratio": 0.01})
    reference = {kind: flutter_sweep(design, actuator=kind).flutter_speed for kind in ("spring", "sha", "ema")}
    with structure_as(monkeypatch, as_data):
        assert structure.structural_part(design).name == "modes given as data"
        for kind, speed in reference.items():
            # the system swept is built on the data part (its coordinates' names), not on the wing
            assert "wing_m1" in assemble(design, kind).model.states
            assert flutter_sweep(design, actuator=kind).flutter_speed == pytest.approx(speed, rel=1e-9)


def test_a_structure_given_as_data_runs_pk_loops_and_lco(baseline, monkeypatch):
    theodorsen = baseline.with_values({"aero.model": "theodorsen"})
    required = baseline.with_values({"ema.targets.min_flutter_speed": 79.0})
    pk = pk_sweep(theodorsen, actuator="sha").flutter_speed
    loops = design_loops(required)
    key = synthesis_loops._bench(required).key
    gap = baseline.with_values({"freeplay.gap_deg": 0.5})
    lco = lco_analysis(gap, actuator="ema")
    with structure_as(monkeypatch, as_data):
        assert pk_sweep(theodorsen, actuator="sha").flutter_speed == pytest.approx(pk, rel=1e-8)
        # the loops designed for flutter (an NLP on the EMA-on-wing model, keyed on it: the data
        # part's model is another) reach the same gains
        assert synthesis_loops._bench(required).key != key
        assert "wing_m1" in assemble(gap, "ema").model.states
        again = design_loops(required)
        for name in ("speed_kp", "speed_ki", "position_kp"):
            assert getattr(again.gains, name) == pytest.approx(getattr(loops.gains, name), rel=1e-5)
        assert again.achieved.flutter_speed == pytest.approx(loops.achieved.flutter_speed, rel=1e-6)
        cycles = lco_analysis(gap, actuator="ema")
        assert cycles.linear_flutter_speed == pytest.approx(lco.linear_flutter_speed, rel=1e-9)
        assert len(cycles.points) == len(lco.points) > 0
        for a, b in zip(cycles.points, lco.points, strict=True):
            assert a.amplitude_deg == pytest.approx(b.amplitude_deg, rel=1e-6)
            assert a.frequency_hz == pytest.approx(b.frequency_hz, rel=1e-6)


def test_only_the_last_coordinate_turns_the_surface(baseline, binary):
    """The hinge acts on the last coordinate alone (StructuralPart.held, the T_hinge input): a
    part whose surface rotation is elsewhere, or that has none, is refused when it is built,
    not turned silently into a model with the hinge on the wrong coordinate."""
    part = structure.structural_part(baseline)
    shapes = part.strips.shapes
    moved = shapes[:, :, [2, 0, 1]]  # beta first, as a beam's author might order it
    with pytest.raises(ValueError, match="last coordinate"):
        dataclasses.replace(part, strips=dataclasses.replace(part.strips, shapes=moved))
    with pytest.raises(ValueError, match="last coordinate"):
        dataclasses.replace(part, has_control=False)  # beta moves, but no surface is declared
    wing = structure.structural_part(binary)
    assert not wing.has_control and not wing.strips.shapes[:, 2, :].any()


def with_a_silent_mode(part: StructuralPart) -> StructuralPart:
    """``part`` with one more coordinate before the surface's rotation: an oscillator of its own
    (1 kg, 40 rad/s) that moves no strip, so no force couples it to the rest."""
    n = part.n
    keep = [*range(n - 1), n]  # the new coordinate at index n - 1, the surface's rotation last

    def grow(matrix: np.ndarray, value: float) -> np.ndarray:
        out = np.zeros((n + 1, n + 1))
        out[np.ix_(keep, keep)] = matrix
        out[n - 1, n - 1] = value
        return out

    shapes = np.zeros((part.strips.y.size, 3, n + 1))
    shapes[:, :, keep] = part.strips.shapes
    return StructuralPart(
        name="with a silent mode",
        coordinates=(*part.coordinates[:-1], "q_silent", part.coordinates[-1]),
        groups=(*part.groups[:-1], "silent", part.groups[-1]),
        outputs=part.outputs,  # the tip's, which the silent mode does not move
        recovery=np.insert(part.output_matrix, n - 1, 0.0, axis=1),
        mass=grow(part.mass, 1.0),
        damping=grow(part.damping, 0.0),
        stiffness=grow(part.stiffness, 1600.0),
        has_control=part.has_control,
        strips=dataclasses.replace(part.strips, shapes=shapes),
    )


def test_a_structure_of_more_coordinates_runs_the_same(baseline, monkeypatch):
    """Four coordinates (a decoupled one added before the surface's rotation): the flutter and
    reversal speeds of every hinge are the three-coordinate wing's, and the EMA's and SHA's
    systems keep every output."""
    reference = {kind: flutter_sweep(baseline, actuator=kind) for kind in ("spring", "ema", "sha")}
    with structure_as(monkeypatch, with_a_silent_mode):
        assert structure.structural_part(baseline).n == 4
        for kind, ref in reference.items():
            result = flutter_sweep(baseline, actuator=kind)
            assert result.flutter_speed == pytest.approx(ref.flutter_speed, rel=1e-9)
            assert result.reversal_speed == pytest.approx(ref.reversal_speed, rel=1e-9)
        outputs = assemble(baseline, "sha").lti(60.0).output_labels
        assert outputs[:3] == ["z_tip", "theta_tip", "beta"] and "T_hinge" in outputs


def test_a_structure_given_as_data_records_the_tip(baseline, monkeypatch):
    """Its coordinates are not the tip's deflection and twist: the part's recovery matrix gives
    them, so the gust's linear response and the freeplay's nonlinear one record the same tip
    histories as the built-in wing (whose coordinates are the tip's)."""
    design = baseline.with_values({"freeplay.gap_deg": 0.5})
    gust = gust_response(design, 60.0, actuator="ema", t_end=1.0)
    free = simulate_freeplay(design, 60.0, actuator="sha", beta0=np.radians(1.0), t_end=1.0)
    with structure_as(monkeypatch, as_data):
        assert structure.wing_lti(design, 60.0).output_labels == ["z_tip", "theta_tip", "beta"]
        again = gust_response(design, 60.0, actuator="ema", t_end=1.0)
        free_again = simulate_freeplay(design, 60.0, actuator="sha", beta0=np.radians(1.0), t_end=1.0)
        assert "wing_m1" in free_again.state_labels  # simulated on the data part
    for signal in ("z_tip", "theta_tip", "beta"):
        for a, b in ((again, gust), (free_again, free)):
            expected = getattr(b, signal)
            np.testing.assert_allclose(getattr(a, signal), expected, rtol=1e-6, atol=1e-9 * np.abs(expected).max())
    assert abs(gust.z_tip).max() > 1e-3 and abs(free.theta_tip).max() > 1e-4  # the tip moves


def test_a_structure_names_its_outputs(baseline):
    """The outputs are the reference deflection and twist, any more, then beta, which must be the
    surface's own coordinate; a recovery matrix of the wrong shape is refused."""
    part = structure.structural_part(baseline)
    with pytest.raises(ValueError, match="recovery matrix"):
        dataclasses.replace(part, outputs=("z_tip", "theta_tip", "root_moment", "beta"))
    with pytest.raises(ValueError, match=r"recovery: shape"):
        dataclasses.replace(part, recovery=np.eye(2, 3))
    with pytest.raises(ValueError, match="then beta"):
        dataclasses.replace(part, outputs=("beta", "z_tip", "theta_tip"))
    with pytest.raises(ValueError, match="last coordinate"):
        dataclasses.replace(part, recovery=np.array([[1.0, 0, 0], [0, 1, 0], [0, 0.1, 1]]))
    four = dataclasses.replace(
        part,
        outputs=("z_tip", "theta_tip", "twice_z", "beta"),
        recovery=np.array([[1.0, 0, 0], [0, 1, 0], [2, 0, 0], [0, 0, 1]]),
    )
    wing = join(four, structure.aerodynamic_part(baseline), baseline.aero.rho)
    model = airspeed_model(wing, rate_output=True, groups=four.groups)
    assert model.outputs == ("z_tip", "theta_tip", "twice_z", "beta", "beta_dot")
    np.testing.assert_array_equal(model.c[2], 2 * model.c[0])
