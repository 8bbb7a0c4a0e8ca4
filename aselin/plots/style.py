"""Shared look of every aselin figure."""

from __future__ import annotations

import matplotlib.pyplot as plt
from matplotlib.axes import Axes
from matplotlib.figure import Figure

MODE_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray")
FLUTTER_COLOR = "black"
DIVERGENCE_COLOR = "tab:red"


def mode_color(index: int) -> str:
    return MODE_COLORS[index % len(MODE_COLORS)]


def axes_or_new(ax: Axes | None, figsize: tuple[float, float] = (7.0, 4.2)) -> tuple[Figure, Axes]:
    """The given axes and their figure, or a new figure with one axes."""
    if ax is not None:
        return ax.figure, ax
    fig, ax = plt.subplots(figsize=figsize, layout="constrained")
    return fig, ax


def finish(ax: Axes, xlabel: str, ylabel: str, title: str | None = None) -> None:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)


# One colour and one display name per actuator across the whole report.
ACTUATORS = {
    "spring": ("tab:green", "spring (literature)"),
    "ema": ("tab:blue", "EMA"),
    "ema without mechanical mode": ("tab:cyan", "EMA, rigid drive train"),
    "sha": ("tab:red", "SHA"),
    "ema-failed": ("tab:purple", "failed EMA"),
}


def actuator_color(label: str) -> str:
    return ACTUATORS.get(label, ("tab:gray", label))[0]


def actuator_name(label: str) -> str:
    return ACTUATORS.get(label, ("tab:gray", label))[1]
