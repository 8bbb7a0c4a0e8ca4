"""The colour conventions of the report: an actuator, a physical mode and a case each keep
their colour in every figure (README, "The report")."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from aselin import flutter_sweep
from aselin.plots.flutter import plot_actuator_comparison, plot_vg
from aselin.plots.style import ACTUATORS, CASE_COLORS, MODE_COLORS, WING_MODE_COLORS, mode_color

LABELS = st.lists(st.sampled_from(["bending", "torsion", "control", "actuator"]), min_size=1, max_size=6)


@given(LABELS)
def test_every_mode_of_a_model_has_its_own_colour(labels):
    labels = tuple(labels)
    colors = [mode_color(labels, p) for p in range(len(labels))]
    assert len(set(colors)) == len(colors)
    for label, color in WING_MODE_COLORS.items():
        if label in labels:
            assert colors[labels.index(label)] == color


def test_case_colours_are_no_actuators_or_wing_modes():
    actuator_colors = {color for color, _ in ACTUATORS.values()}
    assert not actuator_colors & set(CASE_COLORS)
    assert not set(WING_MODE_COLORS.values()) & set(MODE_COLORS)


def _line_colors(ax) -> dict[str, str]:
    return {line.get_label(): line.get_color() for line in ax.get_lines() if not line.get_label().startswith("_")}


def test_bending_and_torsion_keep_their_colours_from_the_binary_wing_to_the_ema(binary, baseline):
    binary_lines = _line_colors(plot_vg(flutter_sweep(binary))[1])
    ema_lines = _line_colors(plot_vg(flutter_sweep(baseline))[1])
    plt.close("all")
    for mode in ("bending", "torsion"):
        (binary_color,) = {c for name, c in binary_lines.items() if name.endswith(mode)}
        (ema_color,) = {c for name, c in ema_lines.items() if name.endswith(mode)}
        assert binary_color == ema_color == WING_MODE_COLORS[mode]


def test_actuator_comparison_colours_by_actuator_and_leaves_out_real_roots(baseline):
    sweeps = [(kind, flutter_sweep(baseline, actuator=kind)) for kind in ("spring", "ema", "sha")]
    ax = plot_actuator_comparison(sweeps, "damping")[1]
    legend = {
        text.get_text(): handle.get_color()
        for text, handle in zip(ax.get_legend().get_texts(), ax.get_legend().legend_handles, strict=True)
    }
    plt.close("all")
    for kind, result in sweeps:
        name = f"{ACTUATORS[kind][1]}: flutter {result.flutter_speed:.1f} m/s"
        assert legend[name] == ACTUATORS[kind][0]
    # past divergence the bending root is real (damping ratio +-1): no line reaches -1
    drawn = np.concatenate([np.asarray(line.get_ydata(), dtype=float) for line in ax.get_lines()])
    assert np.nanmin(drawn) > -0.99
