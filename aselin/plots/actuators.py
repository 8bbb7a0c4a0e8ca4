"""Plots of the stand-alone actuators: stiffness and compliance Bode, loop Bode (of a loop design too), root
loci, steps."""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from aselin.analysis.actuators import RIGID_EMA_LABEL, loop_response
from aselin.errors import InputError
from aselin.plots.style import ACTUATOR_STYLES, actuator_color, actuator_name, axes_or_new, case_color, finish

if TYPE_CHECKING:
    from aselin.analysis.actuators import LoopResponse, RootLocus, StepResponse, StiffnessResult
    from aselin.synthesis.loops import LoopDesign

FREQ_LABEL = "frequency f [Hz]"


def _bode_axes(axes, width: float = 7.0) -> tuple[Figure, np.ndarray]:
    if axes is not None:
        return axes[0].figure, axes
    fig, axes = plt.subplots(2, 1, figsize=(width, 6.5), sharex=True, layout="constrained")
    return fig, axes


def plot_stiffness(
    result: StiffnessResult,
    axes=None,
    *,
    compliance: bool = False,
    marks: dict[str, float] | None = None,
    title: str | None = None,
    by_actuator: bool = False,
    variant_styles: tuple[str, ...] = ("--", ":", "-."),
) -> tuple[Figure, np.ndarray]:
    """Magnitude and phase of S = T/beta (or of the compliance beta/T = 1/S) against frequency.

    ``marks`` draws labelled vertical lines (name -> frequency [Hz]), e.g. the flutter frequency.
    ``by_actuator``: variants ``"<actuator>, ..."`` take their actuator's colour and, in turn, the
    line styles ``variant_styles``.
    """
    fig, axes = _bode_axes(axes, 8.8 if by_actuator else 7.0)  # room for the legend beside
    f = result.frequency_hz
    variants: dict[str, int] = {}
    others = 0  # curves that are neither an actuator nor drawn in one's colour
    for label in result.labels:
        s = result.curve(label)
        value = 1.0 / s if compliance else s
        base, _, variant = label.partition(", ")
        style = "-"
        if label in ACTUATOR_STYLES:
            color, name = actuator_color(label), actuator_name(label)
        elif by_actuator and base in ACTUATOR_STYLES:
            variants[base] = variants.get(base, 0) + 1
            color, name = actuator_color(base), f"{actuator_name(base)}, {variant}"
            style = variant_styles[(variants[base] - 1) % len(variant_styles)]
        else:  # colours that no actuator uses, so the report's actuator colours keep their meaning
            color = case_color(others)
            others += 1
            name = f"{actuator_name(base)}, {variant}" if base in ACTUATOR_STYLES and variant else label
        axes[0].loglog(f, np.abs(value), color=color, ls=style, label=name)
        axes[1].semilogx(f, np.degrees(np.angle(value)), color=color, ls=style)
    for name, freq in (marks or {}).items():
        for ax in axes:
            ax.axvline(freq, color="0.35", ls="--", lw=0.9)
        axes[0].annotate(
            name,
            (freq, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(3, -12),
            textcoords="offset points",
            fontsize=8,
        )
    axes[1].axhline(0.0, color="0.3", lw=0.8)
    if compliance:
        finish(axes[0], "", "|β/T| [rad/(N m)]", title or "Compliance β/T of the actuator (β_cmd = 0)")
        finish(axes[1], FREQ_LABEL, "phase of β/T [deg]")
    else:
        finish(axes[0], "", "|S| = |T/β| [N m/rad]", title or "Dynamic stiffness S = T/β (β_cmd = 0)")
        finish(axes[1], FREQ_LABEL, "phase of S [deg]")
        axes[1].text(
            0.01,
            0.03,
            "phase < 0: lag, the actuator feeds energy into a hinge oscillation",
            transform=axes[1].transAxes,
            fontsize=8,
            color="0.3",
        )
    axes[1].set_yticks(np.arange(-180, 181, 45))
    if by_actuator:  # many variants: beside the axes, off every curve
        axes[0].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    else:
        axes[0].legend(fontsize=8, loc="best")
    return fig, axes


def plot_step(
    result: StepResponse, ax: Axes | None = None, *, title: str | None = None, zoom: float | None = None
) -> tuple[Figure, Axes]:
    """beta_act after a unit step of beta_cmd [rad] or T_ext [N m]; the EMA with a rigid drive
    train dashed. ``zoom`` [s]: a second panel below with the first ``zoom`` seconds, where a
    fast mode's ringing shows (returns both axes)."""
    if zoom is not None and ax is None:
        fig, axes = plt.subplots(2, 1, figsize=(7.0, 6.4), layout="constrained")
        _draw_step(result, axes[0], title)
        _draw_step(result, axes[1], f"the first {1e3 * zoom:g} ms", t_max=zoom)
        return fig, axes
    fig, ax = axes_or_new(ax)
    _draw_step(result, ax, title)
    return fig, ax


def _draw_step(result: StepResponse, ax: Axes, title: str | None, t_max: float | None = None) -> None:
    torque = result.input_name == "T_ext"
    scale, unit = (1e6, "µrad per N m") if torque else (1.0, "rad per rad")
    keep = result.t <= (result.t[-1] if t_max is None else t_max)
    for label, beta in zip(result.labels, result.beta, strict=True):
        ax.plot(
            result.t[keep],
            beta[keep] * scale,
            color=actuator_color(label),
            ls="--" if label == RIGID_EMA_LABEL else "-",
            label=actuator_name(label),
        )
    if not torque:
        ax.axhline(1.0, color="0.3", lw=0.8, ls=":")
    default = "Position response to a unit torque step" if torque else "Position response to a unit command step"
    finish(ax, "time t [s]", f"β_act [{unit}]", title or default + " (surface inertia as load)")
    ax.legend(fontsize=8)


def plot_loop_bodes(result: LoopResponse, axes=None) -> tuple[Figure, np.ndarray]:
    """Both loops side by side: the speed loop's Bode (left column), the position loop's (right)."""
    if axes is None:
        fig, axes = plt.subplots(2, 2, figsize=(12.0, 6.5), sharex=True, layout="constrained")
    else:
        fig = axes[0, 0].figure
    for column, loop in enumerate(("speed", "position")):
        plot_loop_bode(result, loop, axes=axes[:, column])
    return fig, axes


def plot_loop_design(
    loops: LoopDesign, axes=None, *, frequency_hz: ArrayLike | None = None
) -> tuple[Figure, np.ndarray]:
    """The Bode of both loops of a loop design (``plot_loop_bodes``), from the python-control models
    its figures were measured on, on ``frequency_hz`` [Hz] (default the stiffness plots' grid)."""
    if loops.models is None:
        raise InputError("loops", "got a LoopDesign without its models (built by hand?), expected design_loops'")
    return plot_loop_bodes(loop_response(loops.models, loops.achieved, frequency_hz), axes)


def plot_loop_bode(result: LoopResponse, loop: Literal["speed", "position"], axes=None) -> tuple[Figure, np.ndarray]:
    """Open loop L and closed loop T of one EMA loop, with every 0 dB crossing's phase margin and
    every -180 deg crossing's gain margin marked (the least phase margin alone without the result's
    margins)."""
    fig, axes = _bode_axes(axes)
    f = result.frequency_hz
    open_, closed = (
        (result.speed_open, result.speed_closed) if loop == "speed" else (result.position_open, result.position_closed)
    )
    pm = result.speed_phase_margin_deg if loop == "speed" else result.position_phase_margin_deg
    axes[0].semilogx(f, 20 * np.log10(np.abs(open_)), color="tab:blue", label="open loop L")
    axes[0].semilogx(f, 20 * np.log10(np.abs(closed)), color="tab:orange", label="closed loop T")
    axes[0].axhline(0.0, color="0.3", lw=0.8)
    axes[0].axhline(-3.0, color="tab:orange", lw=0.8, ls=":")
    phase = np.degrees(np.unwrap(np.angle(open_)))
    # Show the open-loop phase on the branch that starts between -360 and 0 degrees.
    phase -= 360.0 * np.floor(phase[0] / 360.0 + 1.0) if phase[0] > 0 else 0.0
    axes[1].semilogx(f, phase, color="tab:blue", label="open loop L")
    axes[1].semilogx(f, np.degrees(np.unwrap(np.angle(closed))), color="tab:orange", label="closed loop T")
    axes[1].axhline(-180.0, color="0.3", lw=0.8)
    margins = result.speed_margins if loop == "speed" else result.position_margins
    if margins is None:  # the least margin only, at the grid point nearest 0 dB
        crossing = int(np.argmin(np.abs(np.abs(open_) - 1.0)))
        marks = [(f[crossing], phase[crossing], f"phase margin {pm:.1f}°")]
    else:  # every 0 dB crossing, on the phase curve as drawn
        marks = [
            (c.frequency_hz, float(np.interp(np.log(c.frequency_hz), np.log(f), phase)),
             f"PM {c.phase_margin_deg:+.1f}° at {c.frequency_hz:.3g} Hz")
            for c in margins.gain_crossovers
        ]  # fmt: skip
    for c in () if margins is None else margins.phase_crossovers:  # the gain margins, on the magnitude
        axes[0].plot(c.frequency_hz, -c.gain_margin_db, "o", color="tab:blue", ms=4)
        axes[0].annotate(
            f"GM {c.gain_margin:.3g} ({c.gain_margin_db:+.1f} dB) at {c.frequency_hz:.3g} Hz",
            (c.frequency_hz, -c.gain_margin_db),
            xytext=(10, -22),
            textcoords="offset points",
            fontsize=8,
            arrowprops={"arrowstyle": "->", "lw": 0.8},
        )
    for k, (at_f, at_phase, text) in enumerate(marks):
        axes[1].plot(at_f, at_phase, "o", color="tab:blue", ms=4)
        axes[1].annotate(
            text,
            (at_f, at_phase),
            xytext=(-95 if k % 2 else 10, 12 if k % 2 else -22),
            textcoords="offset points",
            fontsize=8,
            arrowprops={"arrowstyle": "->", "lw": 0.8},
        )
    finish(axes[0], "", "magnitude [dB]", f"Bode of the {loop} loop")
    finish(axes[1], FREQ_LABEL, "phase [deg]")
    axes[0].legend(fontsize=8)
    return fig, axes


def plot_root_locus(
    result: RootLocus,
    ax: Axes | None = None,
    *,
    xlim=None,
    ylim=None,
    title_suffix: str = "",
    inset: tuple[tuple[float, float], tuple[float, float]] | None = None,
) -> tuple[Figure, Axes]:
    """Closed-loop poles as the loop gain is scaled by k (colour: log10 k), design poles at k = 1.

    ``xlim``, ``ylim``: the frame [1/s], [rad/s]; the open-loop and design roots outside it are
    named in a line inside it. ``inset`` ((x0, x1), (y0, y1)):
    an inset zoomed on those limits, where the slow roots crowd at the scale of the frame."""
    fig, ax = axes_or_new(ax, figsize=(7.0, 5.0))
    frame = None if xlim is None or ylim is None else (tuple(xlim), tuple(ylim))
    points = _draw_locus(result, ax, legend=True, frame=frame)
    ax.axvline(0.0, color="0.3", lw=0.8)
    ax.axhline(0.0, color="0.3", lw=0.5)
    if xlim is not None:
        ax.set_xlim(*xlim)
    if ylim is not None:
        ax.set_ylim(*ylim)
    fig.colorbar(points, ax=ax, label="log10 k (gain multiplier)")
    finish(ax, "Re s [1/s]", "Im s [rad/s]", f"Root locus of the {result.name} loop{title_suffix}")
    _off_frame(result, ax)
    if inset is not None:
        zoom = ax.inset_axes((0.13, 0.6, 0.34, 0.37))
        _draw_locus(result, zoom, legend=False, frame=inset)
        zoom.axvline(0.0, color="0.3", lw=0.8)
        zoom.axhline(0.0, color="0.3", lw=0.5)
        zoom.set_xlim(*inset[0])
        zoom.set_ylim(*inset[1])
        zoom.tick_params(labelsize=7)
        zoom.set_title("slow roots, zoomed", fontsize=7, pad=2)
        zoom.grid(True, alpha=0.3)
        ax.indicate_inset_zoom(zoom, edgecolor="0.4")
        ax.legend(fontsize=8, loc="lower left")
    else:
        ax.legend(fontsize=8, loc="best")
    return fig, ax


def _draw_locus(result: RootLocus, ax: Axes, *, legend: bool, frame=None):
    """The locus coloured by log10 k, the open-loop poles and zeros and the design's poles on ``ax``;
    with ``frame`` ((x0, x1), (y0, y1)), only the locus's points within it (and 2 % of it beyond)
    are drawn, coloured on the whole locus's scale: the others would be clipped, and written to
    the SVG all the same (the EMA's loci have thousands of points, most far outside the frame)."""
    k = np.broadcast_to(result.gains[:, None], result.loci.shape)
    positive = k > 0
    colour = np.log10(k[positive])
    x, y = result.loci.real[positive], result.loci.imag[positive]
    shown = np.ones(x.shape, dtype=bool)
    if frame is not None:
        for values, (low, high) in zip((x, y), frame, strict=True):
            margin = 0.02 * (high - low)
            shown &= (values >= low - margin) & (values <= high + margin)
    points = ax.scatter(
        x[shown], y[shown], c=colour[shown], cmap="viridis", vmin=colour.min(), vmax=colour.max(), s=3, linewidths=0
    )

    def label(text: str) -> str | None:
        return text if legend else None

    ax.plot(result.open_poles.real, result.open_poles.imag, "kx", ms=8, label=label("open-loop poles (k = 0)"))
    if result.zeros.size:
        ax.plot(result.zeros.real, result.zeros.imag, "o", mfc="none", mec="k", ms=8, label=label("open-loop zeros"))
    ax.plot(
        result.design_poles.real, result.design_poles.imag, "s", color="tab:red", ms=6, label=label("design (k = 1)")
    )
    return points


def _off_frame(result: RootLocus, ax: Axes) -> None:
    """Name the open-loop poles and zeros and the design's poles outside ``ax``'s frame (on any
    side), in a line inside it, just below the real axis at its left edge."""
    (left, right), (bottom, top) = ax.get_xlim(), ax.get_ylim()
    beyond = [
        (mark, r)
        for mark, roots in (("×", result.open_poles), ("○", result.zeros), ("■", result.design_poles))
        for r in roots
        if r.imag >= 0 and not (left <= r.real <= right and bottom <= r.imag <= top)
    ]
    if not beyond:
        return
    text = ", ".join(f"{mark} {r.real:.4g}" + (f"{r.imag:+.4g}j" if r.imag else "") for mark, r in beyond)
    ax.annotate(
        f"beyond the frame: {text} 1/s",
        (0.01, 0.5),
        xycoords="axes fraction",
        xytext=(0, -11),
        textcoords="offset points",
        fontsize=7.5,
        color="0.2",
    )
