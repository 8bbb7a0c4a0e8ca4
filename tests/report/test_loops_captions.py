"""The loops' captions, tables and figures say what their data show (issue 31): a pole on the
imaginary axis is marginal, not unstable; every crossover of both loops is tabulated; the root
locus names the roots beyond its frame and zooms on the slow ones; the trade-off's legend stands
beside its axes; V_D is drawn in a colour no mode uses; every table and caption that involves the
wing names its aerodynamic model."""

from __future__ import annotations

from types import SimpleNamespace

import control
import matplotlib.colors as mcolors
import matplotlib.pyplot as plt
import numpy as np
import pytest

from aselin.analysis.actuators import _root_locus, dynamic_stiffness, loop_root_loci
from aselin.analysis.loops import design_loops
from aselin.analysis.tradeoff import FlutterTradeoff, TradeoffPoint
from aselin.design import AERO_MODEL_NAMES, CLEARANCE_FACTOR, EmaGains
from aselin.plots import damper, style
from aselin.plots.actuators import plot_root_locus
from aselin.plots.study import CLEARANCE_COLOR
from aselin.plots.tradeoff import plot_flutter_tradeoff
from aselin.report import loops_flutter
from aselin.report.actuators import _frame_text, gain_margin_text, margins_table, spring_flutter_marks, stiffness_table
from aselin.report.page import FigureEntry
from aselin.synthesis.loops import with_given_gains


def _locus(num, den):
    return _root_locus("test", control.ss(control.tf(num, den)))


def test_an_integrator_at_the_origin_is_marginal_not_unstable(baseline):
    """The speed loop's caption (the issue's defect: 'a pole is unstable already at k = 0')."""
    speed, _ = loop_root_loci(baseline)
    text = gain_margin_text(speed, design_loops(baseline).achieved.speed_margins)
    assert "unstable already" not in text and "right half-plane already" not in text
    assert "a pole at s = 0 (an integrator) sits on the imaginary axis: marginally stable, not unstable" in text
    assert "every pole is in the left half-plane" in text
    assert "L does not cross −180°" in text


@pytest.mark.parametrize(
    ("num", "den", "says", "never"),
    [
        # k/(s (s + 1)): at k = 0 a pole at s = 0; s^2 + s + k = 0 is stable for every k > 0
        (
            [1.0],
            [1.0, 1.0, 0.0],
            ["a pole at s = 0 (an integrator)", "every pole is in the left half-plane"],
            ["unstable:"],
        ),
        # k/(s - 1): the open loop's pole at s = +1 is unstable; the closed one, s = 1 - k, for k < 1
        ([1.0], [1.0, -1.0], ["The open loop (k = 0) is unstable", "already at k = 0.001"], ["imaginary axis"]),
        # k (s + 0.5)/(s^2 + 1): an undamped pair at +-j at k = 0, damped for every k > 0
        (
            [1.0, 0.5],
            [1.0, 0.0, 1.0],
            ["a pair at s = ±1j 1/s (an undamped mode)", "left half-plane"],
            ["right half-plane"],
        ),
        # k/(s + 1)^3: stable at k = 0; the loop leaves the left half-plane at k = 8 (Routh)
        ([1.0], [1.0, 3.0, 3.0, 1.0], ["crosses into the right half-plane between k = 7."], ["imaginary axis"]),
    ],
)
def test_the_locus_text_tells_the_imaginary_axis_from_the_right_half_plane(num, den, says, never):
    text = gain_margin_text(_locus(num, den))
    for phrase in says:
        assert phrase in text
    for phrase in never:
        assert phrase not in text


def test_the_margins_table_lists_every_crossover_of_both_loops(baseline):
    loops = design_loops(baseline)
    table = margins_table(loops)
    speed = [r.cells for r in table.rows if r.cells[0] == "speed"]
    position = [r.cells for r in table.rows if r.cells[0] == "position"]
    assert [c[2] for c in speed[:3]] == [f"{c.frequency_hz:.4g}" for c in loops.achieved.speed_margins.gain_crossovers]
    assert [c[4] for c in speed[:3]] == ["phase margin +68.4°", "phase margin -130.6°", "phase margin +92.0°"]
    assert speed[3][1:] == ("−180° (L < 0 real)", "none", "—", "gain margin infinite")
    (gm,) = loops.achieved.position_margins.phase_crossovers
    assert position[1][2:] == (f"{gm.frequency_hz:.4g}", "-180.0", f"gain margin {gm.gain_margin:.4g} (+25.4 dB)")
    assert "the speed loop crosses 0 dB 3 times (|L| is above 1 again from 49.9 to 71.1 Hz" in table.caption
    assert "the position loop crosses 0 dB once" in table.caption
    assert "no aerodynamics" in table.caption


def test_the_root_locus_names_the_roots_beyond_its_frame_and_zooms_on_the_slow_ones(baseline):
    speed, _ = loop_root_loci(baseline)
    fig, ax = plot_root_locus(speed, xlim=(-470, 90), ylim=(-470, 470), inset=((-63, 13), (-63, 63)))
    try:
        (zoom,) = ax.child_axes
        assert zoom.get_xlim() == (-63, 13)
        slow = speed.design_poles[np.abs(speed.design_poles) < 63]
        assert slow.size == 2  # the dominant pair, inside the inset
        texts = " ".join(t.get_text() for t in ax.texts)
        current = -2 * np.pi * baseline.ema.current_bandwidth_hz  # the first-order current loop's pole
        assert f"× {current:.4g}" in texts and "beyond the frame" in texts
        (far,) = speed.design_poles[speed.design_poles.real < -470]
        assert f"■ {far.real:.4g}" in texts
    finally:
        plt.close(fig)
    caption = _frame_text(baseline, speed, 75.0, (-470, 90), (-470, 470))  # what the caption says of the frame
    assert "2 roots lie beyond the frame" in caption  # the current loop's pole, open and closed
    assert f"= {current:.4g} 1/s" in caption


def test_a_framed_root_locus_draws_only_its_points_near_the_frame_on_the_whole_locus_colours(baseline):
    """The speed loop's locus framed at ±470 1/s, its inset at ±63: each scatter holds only the
    points within its frame (and 2 % beyond), fewer than the locus has, coloured on the scale of
    log10 k over the whole locus (the colour bar's), and the same as unframed inside the frame."""
    speed, _ = loop_root_loci(baseline)
    frames = [((-470.0, 90.0), (-470.0, 470.0)), ((-63.0, 13.0), (-63.0, 63.0))]
    fig, ax = plot_root_locus(speed, xlim=frames[0][0], ylim=frames[0][1], inset=frames[1])
    whole, _ = plot_root_locus(speed)
    try:
        k = np.broadcast_to(speed.gains[:, None], speed.loci.shape)
        colours = np.log10(k[k > 0])
        (every,) = whole.axes[0].collections
        for axes, ((x0, x1), (y0, y1)) in zip((ax, ax.child_axes[0]), frames, strict=True):
            (points,) = axes.collections
            xy = points.get_offsets()
            assert 0 < len(xy) < colours.size
            assert np.all((xy[:, 0] >= x0 - 0.02 * (x1 - x0)) & (xy[:, 0] <= x1 + 0.02 * (x1 - x0)))
            assert np.all((xy[:, 1] >= y0 - 0.02 * (y1 - y0)) & (xy[:, 1] <= y1 + 0.02 * (y1 - y0)))
            assert (points.norm.vmin, points.norm.vmax) == (colours.min(), colours.max())
            unframed = every.get_offsets()
            framed, whole_frame = (
                (p[:, 0] >= x0) & (p[:, 0] <= x1) & (p[:, 1] >= y0) & (p[:, 1] <= y1) for p in (xy, unframed)
            )
            assert np.array_equal(xy[framed], unframed[whole_frame])  # the same points inside the frame
    finally:
        plt.close(fig)
        plt.close(whole)


def _tradeoff(dive_speed: float | None = 65.0) -> FlutterTradeoff:
    gains = EmaGains(speed_kp=0.04, speed_ki=1e-8, position_kp=15.0)
    points = tuple(TradeoffPoint(b, 80.0 - 2 * b, gains, b) for b in (1.0, 2.0, 3.0, 4.0))
    return FlutterTradeoff(points, points[2], (), 15.0, 82.2, dive_speed)


def test_the_tradeoff_legends_stand_beside_their_axes():
    fig, _ = plot_flutter_tradeoff(_tradeoff())
    try:
        fig.canvas.draw()
        for axes in fig.axes:
            frame = axes.get_window_extent()
            legend = axes.get_legend().get_window_extent()
            assert legend.x0 >= frame.x1  # entirely to the right: it hides no point
    finally:
        plt.close(fig)


def _rgb_distance(a: str, b: str) -> float:
    return float(np.linalg.norm(np.subtract(mcolors.to_rgb(a), mcolors.to_rgb(b))))


def test_v_d_is_drawn_in_a_colour_no_mode_case_actuator_or_damper_uses():
    others = {
        *style.WING_MODE_COLORS.values(),
        *style.MODE_COLORS,
        *style.CASE_COLORS,
        *style.ACTUATOR_STYLES.values(),
        style.FLUTTER_COLOR,
        style.DIVERGENCE_COLOR,
        *damper.DAMPER_COLORS.values(),
        *damper.FAILURE_COLORS.values(),
    }
    # darkgoldenrod, the colour before, is 0.23 from tab:olive in RGB: this bound refuses it
    assert min(_rgb_distance(style.ENVELOPE_COLOR, c) for c in others) > 0.4
    assert CLEARANCE_COLOR == style.ENVELOPE_COLOR  # the study figures' 1.15 V_D too
    fig, ax = plt.subplots()
    try:
        lines = style.envelope_lines(ax, 65.0)
        assert [mcolors.to_hex(line.get_color()) for line in lines] == [mcolors.to_hex(style.ENVELOPE_COLOR)] * 2
        assert lines[1].get_xdata()[0] == pytest.approx(CLEARANCE_FACTOR * 65.0)
    finally:
        plt.close(fig)


def _caption_only(fig, _out, file: str, caption: str) -> FigureEntry:
    """save_figure without the files: the captions are what is tested."""
    plt.close(fig)
    return FigureEntry(file, caption)


@pytest.mark.parametrize("model", ["quasi-steady", "theodorsen"])
def test_every_table_and_caption_that_involves_the_wing_names_its_aerodynamic_model(
    baseline, model, tmp_path, monkeypatch
):
    monkeypatch.setattr(loops_flutter, "save_figure", _caption_only)
    design = baseline.with_values({"aero.model": model})
    label = AERO_MODEL_NAMES[design.aero.model]
    assert ("Theodorsen" in label) == (model == "theodorsen")
    at = dynamic_stiffness(design, ("ema",), [4.4])
    assert label in stiffness_table(at, design.wing.semi_span, label).caption
    (mark,) = spring_flutter_marks(4.41, design)  # on every stiffness figure of the actuators section
    assert mark == f"flutter on the spring, 4.41 Hz ({'Theodorsen' if model == 'theodorsen' else 'quasi-steady'})"
    loops = design_loops(baseline)  # the bench's: the wing only in the flutter speed
    assert label in loops_flutter._gains_table(loops, loops, label).caption
    sweeps = [SimpleNamespace(flutter_speed=77.5, divergence_speed=None)] * 2
    assert label in loops_flutter._vg_caption(design, sweeps, "the largest flutter speed")
    assert label in loops_flutter._tradeoff_figure(_tradeoff(), tmp_path, label).caption
    given = [with_given_gains(design, loops.gains)] * 2
    assert f"4.40 Hz, {label}" in loops_flutter._stiffness_figure(given, 4.4, tmp_path, label).caption
