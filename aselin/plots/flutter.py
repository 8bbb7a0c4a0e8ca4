"""V-g, V-f, real part and root-locus plots of a flutter sweep."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from aselin.plots.style import (
    DIVERGENCE_COLOR,
    FLUTTER_COLOR,
    WING_MODE_STYLES,
    actuator_color,
    actuator_name,
    axes_or_new,
    finish,
    mode_color,
)

if TYPE_CHECKING:
    from aselin.analysis.flutter import FlutterResult

SPEED_LABEL = "airspeed V [m/s]"


def _mode_name(result: FlutterResult, p: int) -> str:
    return f"mode {p}: {result.mode_labels[p]}"


def _mark_instabilities(result: FlutterResult, ax: Axes, values: np.ndarray | None = None) -> None:
    """Vertical markers at flutter onsets and divergence."""
    for c in result.crossings:
        if c.kind == "onset":
            ax.axvline(c.speed, color=FLUTTER_COLOR, ls="--", lw=0.9)
            ax.annotate(
                f"flutter {c.speed:.1f} m/s",
                (c.speed, 1.0),
                xycoords=("data", "axes fraction"),
                xytext=(3, -12),
                textcoords="offset points",
                fontsize=8,
            )
    if result.divergence_speed is not None:
        ax.axvline(result.divergence_speed, color=DIVERGENCE_COLOR, ls=":", lw=1.2)
        ax.annotate(
            f"divergence {result.divergence_speed:.1f} m/s",
            (result.divergence_speed, 0.0),
            xycoords=("data", "axes fraction"),
            xytext=(-3, 4),
            textcoords="offset points",
            fontsize=8,
            ha="right",
            color=DIVERGENCE_COLOR,
        )


def plot_vg(result: FlutterResult, ax: Axes | None = None) -> tuple[Figure, Axes]:
    """Damping ratio of each tracked mode against airspeed.

    Where a mode's root is real (overdamped, or divergent) its damping ratio is +-1; those
    stretches are drawn dotted and the axis is scaled to the oscillatory ones, which carry
    the flutter information.
    """
    fig, ax = axes_or_new(ax)
    zeta = result.damping
    oscillatory = result.modes.imag != 0
    for p in range(result.n_modes):
        color = mode_color(result.mode_labels, p)
        ax.plot(result.speed, np.where(oscillatory[:, p], zeta[:, p], np.nan), color=color, label=_mode_name(result, p))
        if not oscillatory[:, p].all():
            ax.plot(result.speed, np.where(oscillatory[:, p], np.nan, zeta[:, p]), color=color, ls=":", lw=1.0)
    shown = zeta[oscillatory]
    if shown.size:
        low, high = min(shown.min(), 0.0), max(shown.max(), 0.0)
        pad = max(0.08 * (high - low), 0.01)
        ax.set_ylim(max(low - pad, -1.05), min(high + pad, 1.05))
    ax.axhline(0.0, color="0.3", lw=0.8)
    _mark_instabilities(result, ax)
    finish(ax, SPEED_LABEL, "damping ratio ζ [–]", f"V-g: {result.title}" if result.title else None)
    ax.legend(fontsize=8, loc="best")
    return fig, ax


def plot_vf(result: FlutterResult, ax: Axes | None = None) -> tuple[Figure, Axes]:
    """Damped frequency of each tracked mode against airspeed."""
    fig, ax = axes_or_new(ax)
    for p in range(result.n_modes):
        ax.plot(
            result.speed,
            result.frequency_hz[:, p],
            color=mode_color(result.mode_labels, p),
            label=_mode_name(result, p),
        )
    _mark_instabilities(result, ax)
    ax.set_ylim(bottom=0.0)
    finish(ax, SPEED_LABEL, "frequency f [Hz]", f"V-f: {result.title}" if result.title else None)
    ax.legend(fontsize=8, loc="best")
    return fig, ax


def plot_vf_vg(result: FlutterResult, axes=None) -> tuple[Figure, np.ndarray]:
    """The V-f (top) and V-g (bottom) pair of the seed's figures 2.3-2.5 and B.0.4-B.0.6."""
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(7.0, 7.0), sharex=True, layout="constrained")
    else:
        fig = axes[0].figure
    plot_vf(result, ax=axes[0])
    plot_vg(result, ax=axes[1])
    axes[0].set_xlabel("")
    axes[1].set_title("")
    axes[0].set_title(result.title)
    axes[1].get_legend().remove()
    return fig, axes


def _wing_modes(result: FlutterResult) -> list[int] | None:
    """Indices of the wing's modes when the model also has actuator modes (current loop,
    drive-train mode), whose roots lie far out and would squash the wing's; else None."""
    wing = [p for p in range(result.n_modes) if result.mode_labels[p] in WING_MODE_STYLES]
    return wing if wing and len(wing) < result.n_modes else None


def _note_framed(ax: Axes, top: bool = False) -> None:
    ax.text(
        0.01,
        0.99 if top else 0.01,
        "framed on the wing's modes; actuator roots may lie outside",
        transform=ax.transAxes,
        va="top" if top else "bottom",
        fontsize=8,
        color="0.3",
    )


def plot_real_part(result: FlutterResult, ax: Axes | None = None) -> tuple[Figure, Axes]:
    """Real part of every eigenvalue (all modes, real roots included) against airspeed."""
    fig, ax = axes_or_new(ax)
    for p in range(result.n_modes):
        ax.plot(
            result.speed, result.modes[:, p].real, color=mode_color(result.mode_labels, p), label=_mode_name(result, p)
        )
    # Real roots that are conjugate partners of no physical mode (after a pair splits).
    partners = result.eigenvalues[:, result.n_modes :]
    real_partner = np.where(partners.imag == 0, partners.real, np.nan)
    label = "real roots of split pairs"
    for column in real_partner.T:
        if np.isfinite(column).any():
            ax.plot(result.speed, column, color="0.5", lw=1.0, ls="-.", label=label)
            label = None
    ax.axhline(0.0, color="0.3", lw=0.8)
    _mark_instabilities(result, ax)
    wing = _wing_modes(result)
    if wing is not None:
        re_w = result.modes[:, wing].real
        low, high = min(float(re_w.min()), -1.0), max(float(re_w.max()), 0.0)
        span = high - low
        ax.set_ylim(low - 0.15 * span, high + 0.15 * span)
        _note_framed(ax)
    finish(ax, SPEED_LABEL, "Re λ [1/s]", f"Real part of the poles: {result.title}" if result.title else None)
    ax.legend(fontsize=8, loc="best")
    return fig, ax


def plot_root_locus(result: FlutterResult, ax: Axes | None = None) -> tuple[Figure, Axes]:
    """Eigenvalues in the complex plane (upper half), coloured by airspeed."""
    fig, ax = axes_or_new(ax, figsize=(7.0, 5.0))
    lam = result.eigenvalues
    upper = lam.imag >= 0
    speeds = np.broadcast_to(result.speed[:, None], lam.shape)
    points = ax.scatter(lam.real[upper], lam.imag[upper], c=speeds[upper], cmap="viridis", s=4, linewidths=0)
    for p in range(result.n_modes):
        ax.annotate(
            result.mode_labels[p],
            (lam[0, p].real, abs(lam[0, p].imag)),
            xytext=(4, 4),
            textcoords="offset points",
            fontsize=8,
            color=mode_color(result.mode_labels, p),
        )
    ax.axvline(0.0, color="0.3", lw=0.8)
    wing = _wing_modes(result)
    if wing is not None:
        lam_w = result.eigenvalues[:, wing]
        re_min, im_max = min(float(lam_w.real.min()), -1.0), float(np.abs(lam_w.imag).max())
        re_max = max(float(lam_w.real.max()), 0.0)
        span = re_max - re_min
        ax.set_xlim(re_min - 0.1 * span, re_max + 0.1 * span)
        ax.set_ylim(-0.05 * im_max, 1.15 * im_max)
        _note_framed(ax, top=True)
    fig.colorbar(points, ax=ax, label=SPEED_LABEL)
    finish(ax, "Re λ [1/s]", "Im λ [rad/s]", f"Root locus against airspeed: {result.title}" if result.title else None)
    return fig, ax


def plot_actuator_comparison(
    results: Sequence[tuple[str, FlutterResult]],
    quantity: str = "damping",
    *,
    title: str | None = None,
    colors: Sequence[str] | None = None,
    ax: Axes | None = None,
) -> tuple[Figure, Axes]:
    """Damping ratio (or frequency) of the wing's modes against airspeed, one colour per actuator.

    ``results`` pairs an actuator label ("spring", "ema", "sha") with its sweep; actuator-only
    modes (current loop, valve) are left out, the wing's are drawn with a line style per
    dominant coordinate. ``colors``: one per result, the labels then being taken as they are
    (to compare designs rather than actuators).
    """
    fig, ax = axes_or_new(ax, figsize=(7.5, 4.8))

    def look(k: int, label: str) -> tuple[str, str]:
        return (colors[k], label) if colors is not None else (actuator_color(label), actuator_name(label))

    for k, (label, r) in enumerate(results):
        color = look(k, label)[0]
        # Where a root is real (after divergence) its damping ratio is +-1 and carries no flutter
        # information: left out, as the frequency there is zero.
        values = np.where(r.modes.imag != 0, r.damping, np.nan) if quantity == "damping" else r.frequency_hz
        for p, mode in enumerate(r.mode_labels):
            if mode not in WING_MODE_STYLES:
                continue
            ax.plot(r.speed, values[:, p], color=color, ls=WING_MODE_STYLES[mode], lw=1.2)
        if r.flutter is not None:
            ax.axvline(r.flutter.speed, color=color, lw=0.8, alpha=0.6)

    def legend_name(k: int, label: str, r: FlutterResult) -> str:
        flutter = "no flutter" if r.flutter is None else f"flutter {r.flutter.speed:.1f} m/s"
        return f"{look(k, label)[1]}: {flutter}"

    handles = [
        Line2D([], [], color=look(k, lbl)[0], label=legend_name(k, lbl, r)) for k, (lbl, r) in enumerate(results)
    ]
    handles += [Line2D([], [], color="0.3", ls=ls, label=m) for m, ls in WING_MODE_STYLES.items()]
    if quantity == "damping":
        ax.axhline(0.0, color="0.3", lw=0.8)
        shown = np.concatenate([r.damping[r.modes.imag != 0] for _, r in results])
        ax.set_ylim(max(min(shown.min(), 0) - 0.02, -1.05), min(shown.max() + 0.02, 1.05))
        finish(ax, SPEED_LABEL, "damping ratio ζ [–]", title or "Damping against airspeed by actuator")
    else:
        ax.set_ylim(bottom=0)
        finish(ax, SPEED_LABEL, "frequency f [Hz]", title or "Frequency against airspeed by actuator")
    ax.legend(handles=handles, fontsize=8, loc="best")
    return fig, ax
