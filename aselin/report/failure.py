"""Report section: the failed EMA and its fail-safe damper (seed §4.7)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from aselin.analysis.damper import DamperResult, critical_speed, damper_design
from aselin.analysis.flutter import flutter_sweep
from aselin.analysis.gust import amplitude_spectrum, gust_response
from aselin.design import CLEARANCE_LABEL, Design
from aselin.plots.damper import plot_damper
from aselin.plots.gust import plot_beta_panels, plot_beta_spectra
from aselin.report.format import speed_text
from aselin.report.page import FigureEntry, ReportSection, Row, Table, save_figure
from aselin.report.settings import ReportSettings

__all__ = ["FAILURE_CASES", "failure_section"]

# Failure cases of the report: (mode, windings short-circuited, what holds the surface, why considered)
FAILURE_CASES = (
    (
        "motor-off",
        False,
        "the back-driven rotor (N² J_m) through the drive train, viscous losses",
        "loss of power or an inverter shut-down after a detected fault: the windings open",
    ),
    (
        "motor-off",
        True,
        "the same, with the back-EMF damping N² K_t²/R of shorted windings",
        "the inverter shorts the phases on purpose (dynamic braking), or a winding short",
    ),
    (
        "declutched",
        False,
        "nothing but the damper",
        "a jam or a broken drive train makes the fail-safe clutch disconnect the actuator",
    ),
)


def _cases_table(results: list[DamperResult], sized: tuple[str, bool]) -> Table:
    """Seed Table 4.2: each failure mode's damper curve in numbers."""
    header = (
        "failure mode",
        "what holds the surface",
        "why considered",
        "flutter speed, no damper [m/s]",
        "minimum damper [N m s/rad]",
        "flutter speed there [m/s]",
        "shape of the curve",
    )
    rows = [Row(header, header=True)]
    for (mode, short, holds, why), r in zip(FAILURE_CASES, results, strict=True):
        low_d, low_v = r.lowest
        shape = "monotonic" if r.monotonic else "not monotonic"
        if low_v < r.undamped_flutter_speed:
            shape += f"; lowest {speed_text(low_v)} m/s at D = {low_d:.4g} N m s/rad (worse than none)"
        minimum = "not achievable" if r.min_damper is None else f"{r.min_damper:.4g}"
        label = r.failure_label + (" (sized for)" if (mode, short) == sized else "")
        rows.append(
            Row(
                (
                    label,
                    holds,
                    why,
                    speed_text(r.undamped_flutter_speed),
                    minimum,
                    speed_text(r.min_damper_flutter_speed),
                    shape,
                )
            )
        )
    caption = (
        f"Seed Table 4.2: the failure modes considered (requirement {CLEARANCE_LABEL} = "
        f"{results[0].required_speed:.2f} m/s)"
    )
    return Table(tuple(rows), caption)


def _monotonic_text(results: list[DamperResult]) -> str:
    if all(r.monotonic for r in results):
        return "Every curve is monotonic here: more damper, higher flutter speed."
    return (
        "The curves need not be monotonic: the free surface's own mode loses damping first as a small "
        "damper couples it to the wing, and only a damper large enough to hold the surface against the torsion "
        "mode clears the requirement."
    )


def _gust_figures(
    design: Design, result: DamperResult, out: Path, settings: ReportSettings, progress: Callable[[str], None]
) -> list[FigureEntry]:
    """Seed figs. 4.50-4.54: the design gust with the EMA failed, around the minimum damper."""
    progress("  failure: gust responses by damper")
    required = result.required_speed
    fractions, ratios = settings.failure_gust_fractions, settings.failure_damper_ratios
    speeds = [f * required for f in fractions]
    dampers = [ratio * result.min_damper for ratio in ratios]
    responses = [
        [
            gust_response(
                design.with_values({"failure.damper": d}), v, actuator="ema-failed", t_end=settings.failure_gust_t_end
            )
            for d in dampers
        ]
        for v in speeds
    ]
    least = design.with_values({"failure.damper": dampers[0]})
    below = critical_speed(flutter_sweep(least, actuator="ema-failed"))
    labels = [f"D = {d:.0f} N m s/rad ({ratio:g} × minimum)" for d, ratio in zip(dampers, ratios, strict=True)]
    named = [f"{f:g} × {CLEARANCE_LABEL}" if f != 1 else f"{CLEARANCE_LABEL} itself" for f in fractions]
    at = named[0] if len(named) == 1 else ", ".join(named[:-1]) + " and at " + named[-1]
    last_at = f"{fractions[-1]:g} × {CLEARANCE_LABEL}" if fractions[-1] != 1 else CLEARANCE_LABEL
    figures = [
        save_figure(
            plot_beta_panels(responses, labels, title=f"Failed EMA ({result.failure_label}), design gust")[0],
            out,
            "fig_4_50_failure_gust_beta.png",
            "Seed figs. 4.50–4.54: control rotation after the design gust with the EMA failed, for dampers of "
            + ", ".join(f"{x:g}" for x in ratios)
            + f" times the minimum, at {at}. At the requirement the minimum damper "
            "leaves the critical mode neutral (a sustained oscillation), less lets it grow, more damps "
            f"it. The curve rises steeply just below the minimum: {ratios[0]:g} × the minimum "
            f"flutters from {below:.2f} m/s already.",
        )
    ]
    start = settings.failure_spectrum_from
    last = responses[-1]
    late = [(r.t >= start) for r in last]
    spectra = [
        amplitude_spectrum(r.t[m], r.beta[m], label, unit="rad") for r, m, label in zip(last, late, labels, strict=True)
    ]
    at_minimum = flutter_sweep(design.with_values({"failure.damper": result.min_damper}), actuator="ema-failed")
    if at_minimum.flutter is not None:
        mode = at_minimum.mode_labels[at_minimum.flutter.mode]
        critical = f"the {mode}-dominated mode, {at_minimum.flutter.frequency_hz:.1f} Hz at its flutter speed"
    else:
        critical = f"near {spectra[ratios.index(1.0)].peak_hz:.1f} Hz" if 1.0 in ratios else "the critical mode's"
    figures.append(
        save_figure(
            plot_beta_spectra(spectra, title=f"Control rotation at {speeds[-1]:.2f} m/s, failed EMA")[0],
            out,
            "fig_4_52_failure_fft.png",
            f"FFT of the control rotation after the gust (from {start:g} s on) at {last_at} = {speeds[-1]:.2f} m/s "
            f"for the damper ratios: the line of the critical mode ({critical}) grows as the damper falls to and "
            f"below the minimum; with {ratios[-1]:g} × the minimum the highest line, near "
            f"{spectra[-1].peak_hz:.1f} Hz, is what remains.",
        )
    )
    return figures


def failure_section(
    design: Design, out: Path, settings: ReportSettings, progress: Callable[[str], None]
) -> ReportSection:
    """Seed §4.7: the failed EMA, its fail-safe damper (figs. 4.47-4.54, Table 4.2)."""
    failure = design.failure
    sized = (failure.mode, failure.short_circuit)
    results = []
    for mode, short, _, _ in FAILURE_CASES:
        progress(f"  failure: damper curve ({mode}{', shorted' if short else ''})")
        variant = design.with_values({"failure.mode": mode, "failure.short_circuit": short})
        results.append(damper_design(variant))
    summary: dict[str, object] = {"required_speed": results[0].required_speed, "sized_for": failure.mode, "cases": []}
    for (mode, short, _, _), r in zip(FAILURE_CASES, results, strict=True):
        summary["cases"].append(
            {
                "mode": mode,
                "short_circuit": short,
                "undamped_flutter_speed": r.undamped_flutter_speed,
                "min_damper": r.min_damper,
                "min_damper_flutter_speed": r.min_damper_flutter_speed,
                "achievable": r.achievable,
                "confirmed": r.confirmed,
                "monotonic": r.monotonic,
            }
        )
    design_result = results[[(m, sc) for m, sc, _, _ in FAILURE_CASES].index(sized)]
    figures = [
        save_figure(
            plot_damper(results)[0],
            out,
            "fig_4_47_damper_flutter_speed.png",
            "Seed figs. 4.47–4.49: flutter speed of the failed EMA against the hinge damper D, for the three failure "
            f"modes, with the requirement {CLEARANCE_LABEL}; right, a zoom on the requirement. D = 0 sits at the "
            f"left end of the axis. {_monotonic_text(results)}",
        )
    ]
    summary["min_damper"] = design_result.min_damper
    if design_result.min_damper and design.gust is not None:
        figures += _gust_figures(design, design_result, out, settings, progress)
    text = (
        "After a detected failure the EMA's motor torque is shut off and the surface is held only by what "
        "remains of the actuator and a passive damper D at the hinge. The flutter speed is swept over D on a "
        "logarithmic grid (with D = 0); the minimum damper, the smallest D above which the model stays flutter "
        f"free up to {CLEARANCE_LABEL} over the whole grid, is located by root-finding on that curve and confirmed "
        f"on the eigenvalues (and 0.9 × it checked to fail). The design sizes its damper for '{failure.mode}'"
        + (" (windings shorted)" if failure.short_circuit else "")
        + f" and carries D = {failure.damper:g} N m s/rad."
    )
    return ReportSection("Actuator failure (seed §4.7)", text, tuple(figures), (_cases_table(results, sized),), summary)
