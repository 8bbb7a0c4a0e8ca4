"""Report section: the literature model (seed chapter 2, appendix B)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from aselin.analysis.flutter import FlutterResult, flutter_sweep
from aselin.analysis.gust import gust_response
from aselin.design import Design
from aselin.plots.flutter import plot_vf_vg
from aselin.plots.gust import plot_gust_responses
from aselin.report.format import speed_text, stiffness_text
from aselin.report.page import FigureEntry, ReportSection, Row, Table, save_figure
from aselin.report.settings import ReportSettings

__all__ = ["Case", "flutter_table", "literature_section"]


@dataclass(frozen=True)
class Case:
    """One flutter sweep of the report, as ``summary.json`` lists it under ``cases``."""

    key: str
    title: str
    result: FlutterResult

    def to_json(self) -> dict[str, object]:
        return {"title": self.title, **self.result.to_json()}


def flutter_mode(r: FlutterResult) -> str:
    return "—" if r.flutter is None else f"{r.flutter.mode} ({r.mode_labels[r.flutter.mode]})"


def flutter_frequency(r: FlutterResult) -> str:
    return "—" if r.flutter is None else f"{r.flutter.frequency_hz:.3f}"


def flutter_table(cases: list[Case]) -> Table:
    header = (
        "case",
        "flutter speed [m/s]",
        "flutter frequency [Hz]",
        "flutter mode",
        "divergence speed [m/s]",
        "reversal speed [m/s]",
    )
    rows = [Row(header, header=True)]
    for case in cases:
        r = case.result
        rows.append(
            Row(
                (
                    case.title,
                    speed_text(r.flutter_speed),
                    flutter_frequency(r),
                    flutter_mode(r),
                    speed_text(r.divergence_speed),
                    speed_text(r.reversal_speed),
                )
            )
        )
    return Table(tuple(rows))


def literature_section(
    design: Design, out: Path, settings: ReportSettings, progress: Callable[[str], None]
) -> tuple[ReportSection, list[Case]]:
    """The literature wing with its spring at three stiffnesses, the binary model three ways, and
    (with a gust) the literature gust responses; returns the section and its sweeps."""
    cases: list[Case] = []
    figures: list[FigureEntry] = []

    def add(key: str, title: str, variant: Design, figure: str, caption: str) -> None:
        progress(f"  sweep: {title}")
        actuator = "spring" if variant.control_surface is not None else None
        result = flutter_sweep(variant, actuator=actuator, title=title)
        cases.append(Case(key, title, result))
        figures.append(save_figure(plot_vf_vg(result)[0], out, figure, caption))

    if design.control_surface is not None:
        for (level, k), number in zip(settings.control_stiffness, (3, 4, 5), strict=True):
            variant = design.with_values({"control_surface.stiffness_per_span": k})
            add(
                f"literature_{level}",
                f"literature model, {level} control stiffness k_β = {stiffness_text(k)} N m/rad/m",
                variant,
                f"fig_2_{number}_vg_{level}.png",
                f"Seed figure 2.{number}: frequency (top) and damping ratio (bottom) against airspeed with "
                f"{level} control stiffness (k_β = {stiffness_text(k)} N m/rad per metre of span). Read the flutter "
                "speed where a damping curve crosses zero from above; dotted stretches are real roots "
                "(overdamped, or divergent past the divergence speed).",
            )
        if design.gust is not None:
            figures += _literature_gusts(design, cases, out, settings, progress)
    binary = design.without_control_surface()
    variants = (
        ("binary_no_aero_damping", "no aerodynamic damping", {"aero.aerodynamic_damping": False}, "4"),
        ("binary_quasi_steady", "quasi-steady aerodynamics (Mθ̇ = 0)", {"aero.Mthetadot": 0.0}, "5"),
        ("binary_unsteady", f"simplified unsteady aerodynamics (Mθ̇ = {design.aero.Mthetadot:g})", {}, "6"),
    )
    for key, label, overrides, number in variants:
        add(
            key,
            f"binary model, {label}",
            binary.with_values(overrides) if overrides else binary,
            f"fig_B_0_{number}_{key}.png",
            f"Seed figure B.0.{number}: binary bending–torsion model with {label}: frequency (top) and damping "
            "ratio (bottom) against airspeed. Without aerodynamic damping the two modes coalesce and flutter "
            "is the split of the frequencies; with it, the damping of the torsion-dominated mode decides.",
        )
    section = ReportSection(
        "Literature model (seed chapter 2, appendix B)",
        "The Wright & Cooper wing with strip-theory aerodynamics and the simplified unsteady damping "
        "derivatives, its control surface held by the literature's distributed hinge spring. Modes are "
        "tracked by eigenvector correlation; every change of sign of a mode's damping is located by "
        "root-finding between grid points. Divergence is a real root through zero; "
        "reversal is the static speed at which a held control rotation no longer changes the wing's lift.",
        tuple(figures),
        (flutter_table(cases),),
    )
    return section, cases


def _literature_gusts(
    design: Design, cases: list[Case], out: Path, settings: ReportSettings, progress: Callable[[str], None]
) -> list[FigureEntry]:
    """Seed figs. 2.6-2.9: the literature model's gust response with each control stiffness at one
    speed where all three are stable, and with the high stiffness at its own flutter speed."""
    progress("  gust responses of the literature model")
    stiffness = dict(settings.control_stiffness)
    results = {c.key.removeprefix("literature_"): c.result for c in cases}
    flutter = {level: results[level].flutter_speed for level in stiffness}
    if any(v is None for v in flutter.values()):
        return []
    fraction = settings.literature_gust_fraction
    speed = fraction * min(flutter.values())
    variants = {level: design.with_values({"control_surface.stiffness_per_span": k}) for level, k in stiffness.items()}
    responses = [
        gust_response(variants[level], speed, actuator="spring", t_end=settings.literature_gust_t_end)
        for level in stiffness
    ]
    labels = [
        f"k_β = {stiffness_text(k)} N m/rad/m (flutter {flutter[level]:.1f} m/s)" for level, k in stiffness.items()
    ]
    g = design.gust
    figures = [
        save_figure(
            plot_gust_responses(
                responses,
                labels=labels,
                title=f"Literature model, gust w_0 = {g.amplitude:g} m/s at V = {speed:.1f} m/s",
            )[0],
            out,
            "fig_2_6_2_8_literature_gust.png",
            f"Seed figs. 2.6–2.8: tip deflection, tip twist and control rotation of the literature model after the "
            f"{g.amplitude:g} m/s, {g.length:g} m 1-cosine gust with low, medium and high control stiffness, all at "
            f"V = {speed:.1f} m/s ({fraction:g} × the lowest of their flutter speeds, so that all three "
            "are stable and can be compared). The softer the hinge, the larger the control rotation and the slower "
            "the response dies out: the low stiffness is nearest its flutter speed.",
        )
    ]
    high = flutter["high"]
    at_flutter = gust_response(variants["high"], high, actuator="spring", t_end=settings.literature_flutter_gust_t_end)
    figures.append(
        save_figure(
            plot_gust_responses(
                [at_flutter],
                labels=[f"k_β = {stiffness_text(stiffness['high'])} N m/rad/m at V_f = {high:.2f} m/s"],
                title=f"Literature model at its flutter speed, gust w_0 = {g.amplitude:g} m/s",
            )[0],
            out,
            "fig_2_9_literature_gust_flutter.png",
            f"Seed fig. 2.9: the literature model with high control stiffness after the gust at its flutter speed "
            f"{high:.2f} m/s: once the other modes have died out the flutter mode neither grows nor decays, a "
            f"sustained oscillation at {results['high'].flutter_frequency_hz:.2f} Hz, the flutter frequency.",
        )
    )
    return figures
