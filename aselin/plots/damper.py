"""Flutter speed of the failed EMA against the fail-safe damper (seed figs. 4.47-4.49)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from aselin.design import CLEARANCE_LABEL
from aselin.plots.style import case_color, finish

if TYPE_CHECKING:
    from aselin.analysis.damper import DamperResult


def plot_damper(
    results: Sequence[DamperResult],
    axes=None,
    *,
    labels: Sequence[str] | None = None,
    title: str | None = None,
) -> tuple[Figure, np.ndarray]:
    """Flutter speed against the hinge damper, one curve per failure case, with the required
    speed; the right panel zooms on the requirement around the minimum dampers. D = 0 sits at
    the left end of the symmetric-log axis; no flutter in the sweep is drawn at its top."""
    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.6), layout="constrained")
    else:
        fig = axes[0].figure
    required = results[0].required_speed
    v_top = max(r.v_max for r in results)
    mins = [r.min_damper for r in results if r.min_damper]
    for ax in axes:
        for k, r in enumerate(results):
            label = labels[k] if labels else r.failure_label
            # the grid and, between the points that bracket the minimum, the finer samples
            d = np.concatenate([r.dampers, r.detail_dampers])
            order = np.argsort(d, kind="stable")
            shown = np.minimum(np.concatenate([r.flutter_speeds, r.detail_speeds]), r.v_max)[order]
            ax.plot(d[order], shown, color=case_color(k), marker=".", ms=4, lw=1.2, label=label)
            if r.min_damper is not None and r.min_damper > 0:
                ax.plot(
                    r.min_damper,
                    r.min_damper_flutter_speed,
                    "o",
                    mfc="none",
                    mec=case_color(k),
                    ms=9,
                    label=f"minimum damper {r.min_damper:.4g} N m s/rad",
                )
        ax.axhline(required, color="black", ls="--", lw=1.0, label=f"{CLEARANCE_LABEL} = {required:.2f} m/s")
        ax.axhline(v_top, color="0.6", ls=":", lw=0.8)
        ax.set_xscale("symlog", linthresh=1.0)
        ax.set_xlim(left=0.0)
        finish(ax, "hinge damper D [N m s/rad] (0 at the left)", "flutter speed [m/s]")
    axes[0].set_ylim(0, 1.05 * v_top)
    axes[0].set_title(title or "Failed EMA: flutter speed against the fail-safe damper")
    if any(not np.all(np.isfinite(r.flutter_speeds)) for r in results):
        axes[0].annotate(
            "no flutter below the top of the sweep",
            (0.01, v_top),
            xycoords=("axes fraction", "data"),
            xytext=(2, 3),
            textcoords="offset points",
            fontsize=8,
            color="0.4",
        )
    if mins:
        axes[1].set_xlim(min(mins) / 3, max(mins) * 3)
    axes[1].set_ylim(0.85 * required, 1.15 * required)
    axes[1].set_title("zoom on the requirement")
    axes[0].legend(fontsize=8, loc="lower right")
    return fig, axes
