"""The report: figures, ``index.html`` and ``summary.json`` regenerated from one design.

The directory is written atomically (:mod:`aselin.outputs`): everything goes to a temporary
sibling that replaces the old report only once complete, so a failed or interrupted run leaves
the previous report as it was, and a directory aselin did not write is never replaced.
"""

from __future__ import annotations

import html
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import control
import matplotlib.pyplot as plt
import numpy as np

from aselin import __version__
from aselin.analysis.actuators import (
    StiffnessResult,
    dynamic_stiffness,
    freeplay_stiffness,
    loaded_actuator,
    loop_responses,
    loop_root_loci,
    step_responses,
)
from aselin.analysis.damper import critical_speed, damper_design
from aselin.analysis.flutter import FlutterResult, flutter_sweep
from aselin.analysis.gust import amplitude_spectrum, gust_response
from aselin.analysis.loops import LoopDesign, design_loops
from aselin.design import Design
from aselin.outputs import write_report_dir
from aselin.plots.actuators import plot_loop_bode, plot_stiffness
from aselin.plots.actuators import plot_root_locus as plot_root_locus_of
from aselin.plots.damper import plot_damper
from aselin.plots.flutter import (
    plot_actuator_comparison,
    plot_real_part,
    plot_root_locus,
    plot_vf,
    plot_vf_vg,
    plot_vg,
)
from aselin.plots.gust import (
    plot_beta_panels,
    plot_beta_spectra,
    plot_gust_responses,
    plot_limited_response,
    plot_spectra,
)
from aselin.plots.style import actuator_name
from aselin.sim.freeplay import NonlinearResponse, simulate_freeplay
from aselin.sim.validation import GustOnset, flutter_branch_onset, gust_onsets, validate_lco

if TYPE_CHECKING:
    from matplotlib.figure import Figure

# Literature control stiffnesses of the seed's figures 2.3-2.5 [N m/rad per m of span].
CONTROL_STIFFNESS = {"low": 1e3, "medium": 1e4, "high": 1e5}


@dataclass
class _Section:
    title: str
    text: str
    figures: list[tuple[str, str]] = field(default_factory=list)  # (file, caption)
    tables: list[str] = field(default_factory=list)  # HTML

    def add_figure(self, fig: Figure, out: Path, file: str, caption: str) -> None:
        """Save ``fig`` as ``file`` (PNG) and as its SVG twin in ``out``, close it, and list it with
        its caption. Both files are reproducible: no date in their metadata, fixed SVG ids."""
        with plt.rc_context({"svg.hashsalt": "aselin", "svg.fonttype": "path"}):
            fig.savefig(out / file, dpi=110)
            fig.savefig((out / file).with_suffix(".svg"), metadata={"Date": None})
        plt.close(fig)
        self.figures.append((file, caption))


@dataclass(frozen=True)
class _Case:
    key: str
    title: str
    result: FlutterResult


def _stiffness(value: float) -> str:
    """1e+05 -> '1e5': how engineers write the literature stiffnesses."""
    mantissa, exponent = f"{value:.0e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def _speed(value: float | None) -> str:
    return "—" if value is None else f"{value:.2f}"


def _flutter_table(cases: list[_Case]) -> str:
    rows = [
        "<tr><th>case</th><th>flutter speed [m/s]</th><th>flutter frequency [Hz]</th>"
        "<th>flutter mode</th><th>divergence speed [m/s]</th><th>reversal speed [m/s]</th></tr>"
    ]
    for case in cases:
        r = case.result
        mode = "—" if r.flutter is None else f"{r.flutter.mode} ({r.mode_labels[r.flutter.mode]})"
        freq = "—" if r.flutter is None else f"{r.flutter.frequency_hz:.3f}"
        rows.append(
            f"<tr><td>{html.escape(case.title)}</td><td>{_speed(r.flutter_speed)}</td><td>{freq}</td>"
            f"<td>{html.escape(mode)}</td><td>{_speed(r.divergence_speed)}</td><td>{_speed(r.reversal_speed)}</td></tr>"
        )
    return "<table>\n" + "\n".join(rows) + "\n</table>"


def _case_summary(case: _Case) -> dict[str, object]:
    return {"title": case.title, **case.result.to_json()}


_CSS = """
body { font-family: sans-serif; max-width: 980px; margin: 2em auto; color: #222; line-height: 1.45; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: .92em; color: #444; } .files { white-space: nowrap; }
table { border-collapse: collapse; margin: 1em 0; font-size: .92em; }
th, td { border: 1px solid #bbb; padding: .3em .6em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
"""


def _figure_html(number: int, file: str, caption: str) -> str:
    """One numbered figure: its PNG, linking to its SVG twin, and its caption."""
    svg = Path(file).with_suffix(".svg").name
    return (
        f'<figure id="fig{number}"><a href="{svg}"><img src="{file}" alt="{html.escape(caption)}"></a>'
        f"<figcaption><b>Figure {number}.</b> {html.escape(caption)} "
        f'<span class="files">[<a href="{file}">PNG</a> · <a href="{svg}">SVG</a>]</span>'
        "</figcaption></figure>"
    )


def _html(design: Design, sections: list[_Section]) -> str:
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>aselin report: {html.escape(design.name)}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<h1>aselin report: {html.escape(design.name)}</h1>",
        f"<p>Design file <code>{html.escape(str(design.source or design.name))}</code>; aselin {__version__}. "
        "SI units; speeds in m/s, frequencies in Hz, damping as the ratio ζ = −Re λ/|λ|. "
        'Numbers are also in <a href="summary.json">summary.json</a>.</p>',
    ]
    number = 0
    for section in sections:
        parts.append(f"<h2>{html.escape(section.title)}</h2>")
        parts.append(f"<p>{section.text}</p>")
        parts.extend(section.tables)
        for file, caption in section.figures:
            number += 1
            parts.append(_figure_html(number, file, caption))
    parts.append("</body></html>")
    return "\n".join(parts)


def _literature_section(design: Design, out: Path, progress: Callable[[str], None]) -> tuple[_Section, list[_Case]]:
    section = _Section(
        "Literature model (seed chapter 2, appendix B)",
        "The Wright &amp; Cooper wing with strip-theory aerodynamics and the simplified unsteady damping "
        "derivatives, its control surface held by the literature's distributed hinge spring. Modes are "
        "tracked by eigenvector correlation; every change of sign of a mode's damping is located by "
        "root-finding between grid points. Divergence is a real root through zero; "
        "reversal is the static speed at which a held control rotation no longer changes the wing's lift.",
    )
    cases: list[_Case] = []

    def add(key: str, title: str, variant: Design, figure: str, caption: str) -> None:
        progress(f"  sweep: {title}")
        actuator = "spring" if variant.control_surface is not None else None
        result = flutter_sweep(variant, actuator=actuator, title=title)
        cases.append(_Case(key, title, result))
        section.add_figure(plot_vf_vg(result)[0], out, figure, caption)

    if design.control_surface is not None:
        for (level, k), number in zip(CONTROL_STIFFNESS.items(), (3, 4, 5), strict=True):
            variant = design.with_values({"control_surface.stiffness_per_span": k})
            add(
                f"literature_{level}",
                f"literature model, {level} control stiffness k_β = {_stiffness(k)} N m/rad/m",
                variant,
                f"fig_2_{number}_vg_{level}.png",
                f"Seed figure 2.{number}: frequency (top) and damping ratio (bottom) against airspeed with "
                f"{level} control stiffness (k_β = {_stiffness(k)} N m/rad per metre of span). Read the flutter "
                "speed where a damping curve crosses zero from above; dotted stretches are real roots "
                "(overdamped, or divergent past the divergence speed).",
            )
        if design.gust is not None:
            _literature_gusts(design, cases, section, out, progress)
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
    section.tables.append(_flutter_table(cases))
    return section, cases


LITERATURE_GUST_FRACTION = 0.9  # figs. 2.6-2.8: at this fraction of the lowest of the three flutter speeds


def _literature_gusts(
    design: Design, cases: list[_Case], section: _Section, out: Path, progress: Callable[[str], None]
) -> None:
    """Seed figs. 2.6-2.9: the literature model's gust response with each control stiffness at one
    speed where all three are stable, and with the high stiffness at its own flutter speed."""
    progress("  gust responses of the literature model")
    results = {c.key.removeprefix("literature_"): c.result for c in cases}
    flutter = {level: results[level].flutter_speed for level in CONTROL_STIFFNESS}
    if any(v is None for v in flutter.values()):
        return
    speed = LITERATURE_GUST_FRACTION * min(flutter.values())
    variants = {
        level: design.with_values({"control_surface.stiffness_per_span": k}) for level, k in CONTROL_STIFFNESS.items()
    }
    responses = [gust_response(variants[level], speed, actuator="spring", t_end=4.0) for level in CONTROL_STIFFNESS]
    labels = [
        f"k_β = {_stiffness(k)} N m/rad/m (flutter {flutter[level]:.1f} m/s)" for level, k in CONTROL_STIFFNESS.items()
    ]
    g = design.gust
    section.add_figure(
        plot_gust_responses(
            responses, labels=labels, title=f"Literature model, gust w_0 = {g.amplitude:g} m/s at V = {speed:.1f} m/s"
        )[0],
        out,
        "fig_2_6_2_8_literature_gust.png",
        f"Seed figs. 2.6–2.8: tip deflection, tip twist and control rotation of the literature model after the "
        f"{g.amplitude:g} m/s, {g.length:g} m 1-cosine gust with low, medium and high control stiffness, all at "
        f"V = {speed:.1f} m/s ({LITERATURE_GUST_FRACTION:g} × the lowest of their flutter speeds, so that all three "
        "are stable and can be compared). The softer the hinge, the larger the control rotation and the slower "
        "the response dies out: the low stiffness is nearest its flutter speed.",
    )
    high = flutter["high"]
    at_flutter = gust_response(variants["high"], high, actuator="spring", t_end=8.0)
    section.add_figure(
        plot_gust_responses(
            [at_flutter],
            labels=[f"k_β = {_stiffness(CONTROL_STIFFNESS['high'])} N m/rad/m at V_f = {high:.2f} m/s"],
            title=f"Literature model at its flutter speed, gust w_0 = {g.amplitude:g} m/s",
        )[0],
        out,
        "fig_2_9_literature_gust_flutter.png",
        f"Seed fig. 2.9: the literature model with high control stiffness after the gust at its flutter speed "
        f"{high:.2f} m/s: once the other modes have died out the flutter mode neither grows nor decays, a "
        f"sustained oscillation at {results['high'].flutter_frequency_hz:.2f} Hz, the flutter frequency.",
    )


def _gains_table(loops: LoopDesign, sha_bandwidth_hz: float | None) -> str:
    g, a, p, t = loops.gains, loops.achieved, loops.predicted, loops.targets

    def cell(value: float | None, fmt: str = ".4g") -> str:
        return "—" if value is None or not np.isfinite(value) else format(value, fmt)

    rows = [
        ("speed-loop bandwidth [Hz]", t and t.speed_bandwidth_hz, p and p.speed_bandwidth_hz, a.speed_bandwidth_hz),
        (
            "position-loop bandwidth [Hz]",
            t and t.position_bandwidth_hz,
            p and p.position_bandwidth_hz,
            a.position_bandwidth_hz,
        ),
        (
            "speed-loop phase margin [deg] (floor)",
            t and t.phase_margin_deg,
            p and p.speed_phase_margin_deg,
            a.speed_phase_margin_deg,
        ),
        (
            "position-loop phase margin [deg] (floor)",
            t and t.phase_margin_deg,
            p and p.position_phase_margin_deg,
            a.position_phase_margin_deg,
        ),
        (
            "speed-loop sensitivity peak [-] (ceiling)",
            t and t.max_sensitivity,
            p and p.speed_max_sensitivity,
            a.speed_max_sensitivity,
        ),
        ("least closed-loop damping ratio [-]", None, None, a.closed_loop_min_damping),
    ]
    html_rows = [
        f"<tr><td>speed_kp [A s/rad]</td><td colspan=3>{g.speed_kp:.6g}</td></tr>",
        f"<tr><td>speed_ki [A/rad]</td><td colspan=3>{g.speed_ki:.6g}</td></tr>",
        f"<tr><td>position_kp [1/s]</td><td colspan=3>{g.position_kp:.6g}</td></tr>",
        "<tr><th>figure</th><th>target</th><th>CasADi (NLP)</th><th>python-control</th></tr>",
    ]
    for label, target, predicted, achieved in rows:
        html_rows.append(
            f"<tr><td>{label}</td><td>{cell(target)}</td><td>{cell(predicted)}</td><td>{cell(achieved)}</td></tr>"
        )
    if sha_bandwidth_hz is not None:
        html_rows.append(
            f"<tr><td>SHA position-loop bandwidth [Hz]</td><td>—</td><td>—</td><td>{sha_bandwidth_hz:.4g}</td></tr>"
        )
    status = f"IPOPT: {html.escape(loops.solver_status)}, {loops.iterations} iterations" if t else "gains given"
    return f"<table>\n<caption>EMA loop gains ({status})</caption>\n" + "\n".join(html_rows) + "\n</table>"


def _stiffness_table(at: StiffnessResult, semi_span: float) -> str:
    """S at one frequency, and what it amounts to as a spring and a damper at the hinge."""
    f = at.frequency_hz[0]
    w = 2 * np.pi * f
    rows = [
        f"<tr><th>actuator</th><th>|S| at {f:.3f} Hz [N m/rad]</th><th>phase [deg]</th>"
        "<th>spring Re S / s [N m/rad per m]</th><th>damper Im S / ω [N m s/rad]</th></tr>"
    ]
    for label in at.labels:
        value = at.curve(label)[0]
        rows.append(
            f"<tr><td>{html.escape(actuator_name(label))}</td><td>{abs(value):.4g}</td>"
            f"<td>{np.degrees(np.angle(value)):+.1f}</td><td>{value.real / semi_span:.4g}</td>"
            f"<td>{value.imag / w:.4g}</td></tr>"
        )
    return "<table>\n" + "\n".join(rows) + "\n</table>"


def _zoom(poles: np.ndarray, limit: float) -> tuple[tuple[float, float], tuple[float, float]]:
    """Axis limits around the poles slower than ``limit`` [rad/s]."""
    r = 1.3 * float(np.max(np.abs(poles[np.abs(poles) < limit])))
    return (-r, 0.2 * r), (-r, r)


def _freeplay_share(result: StiffnessResult, flutter_hz: float | None, ratio: float) -> str:
    """The change of |S| at the flutter frequency that a cycle of A/delta = ``ratio`` brings, per actuator."""
    if not flutter_hz:
        return ""
    at = int(np.argmin(np.abs(result.frequency_hz - flutter_hz)))
    parts = []
    for kind in ("ema", "sha"):
        bare, gapped = (abs(result.curve(label)[at]) for label in (kind, f"{kind}, A/δ = {ratio:g}"))
        parts.append(f"{actuator_name(kind)} {bare:.3g} → {gapped:.3g} N m/rad ({100 * (gapped / bare - 1):+.0f} %)")
    return f": at the flutter frequency ({flutter_hz:.2f} Hz) and A/δ = {ratio:g}, " + ", ".join(parts)


def _ema_against_sha(
    design: Design, section: _Section, out: Path, stiffness: StiffnessResult, *, flutter_hz: float | None
) -> None:
    """Seed figs. 3.32 and 3.33: the EMA against the SHA, without and with freeplay."""
    marks = {f"flutter {flutter_hz:.2f} Hz": flutter_hz} if flutter_hz else None
    both = StiffnessResult(stiffness.frequency_hz, ("ema", "sha"), stiffness.stiffness[[0, -1]])
    section.add_figure(
        plot_stiffness(both, marks=marks, title="Dynamic stiffness: EMA against SHA")[0],
        out,
        "fig_3_32_ema_vs_sha_stiffness.png",
        "Seed fig. 3.32: EMA against SHA. The EMA is stiffer at very low and at high frequency, the SHA "
        "between; their phases differ most where it matters for flutter: the EMA lags below its "
        "position-loop band, the SHA leads.",
    )
    ratios = FREEPLAY_RATIOS[1:3]
    curves = [freeplay_stiffness(design, ratios, stiffness.frequency_hz, kind=k) for k in ("ema", "sha")]
    compared = StiffnessResult(
        stiffness.frequency_hz,
        curves[0].labels + curves[1].labels,
        np.concatenate([c.stiffness for c in curves]),
    )
    section.add_figure(
        plot_stiffness(
            compared,
            marks=marks,
            by_actuator=True,
            title="Dynamic stiffness with and without hinge freeplay: EMA against SHA",
        )[0],
        out,
        "fig_3_33_ema_vs_sha_freeplay.png",
        "Seed fig. 3.33: the EMA and the SHA without freeplay (solid) and seen through their hinge freeplay "
        f"(describing function) for cycles of A/δ = {ratios[0]:g} and {ratios[1]:g} across the gap. The gap "
        "scales the spring behind it (the EMA's drive train, the SHA's oil column) by the DF gain N, so it "
        "costs most where the actuator is nearly that spring and least where its loops set the stiffness"
        + _freeplay_share(compared, flutter_hz, ratios[0])
        + ". At low frequency the gap cuts the EMA's integral action short: its stiffness no longer "
        "grows as 1/f and its lag shrinks.",
    )


def _actuator_section(
    design: Design, out: Path, progress: Callable[[str], None], flutter_hz: float | None
) -> tuple[_Section, dict[str, object]]:
    kinds = tuple(k for k in ("ema", "sha") if getattr(design, k) is not None)
    section = _Section(
        "Actuators (seed chapter 3)",
        "The actuators alone, with the control surface about its hinge as their bench load (no "
        "aerodynamics). The EMA's speed (PI) and position (P) gains come from a CasADi/IPOPT design on "
        "the loop frequency responses; every achieved figure is then measured on python-control models. "
        "The dynamic stiffness S = T/β is the hinge torque needed to impose a sinusoidal rotation on the "
        "actuator output with zero command: a positive phase is a damper, a negative phase (lag) feeds "
        "energy into a hinge oscillation.",
    )
    summary: dict[str, object] = {}
    sha_bw = None
    if "sha" in kinds:
        sha_bw = float(control.bandwidth(loaded_actuator(design, "sha")[0, 0])) / (2 * np.pi)
        summary["sha_position_bandwidth_hz"] = sha_bw
    if "ema" in kinds:
        progress("  actuators: EMA loop design (CasADi)")
        loops = design_loops(design)
        summary["loops"] = loops.to_json()
        section.tables.append(_gains_table(loops, sha_bw))
        speed_rl, position_rl = loop_root_loci(design)
        current = 2 * np.pi * (design.ema.current_bandwidth_hz or 1e4)
        xlim, ylim = _zoom(speed_rl.design_poles, 0.5 * current)
        section.add_figure(
            plot_root_locus_of(speed_rl, xlim=xlim, ylim=ylim)[0],
            out,
            "fig_3_5_speed_root_locus.png",
            "Seed fig. 3.5: root locus of the speed loop as both PI gains are scaled by k (the PI zero fixed); "
            "the red squares are the design (k = 1). The branch leaving the drive-train mode shows how much "
            "speed-loop gain the first mechanical mode tolerates.",
        )
        responses = loop_responses(design)
        section.add_figure(
            plot_loop_bode(responses, "speed")[0],
            out,
            "fig_3_6_speed_bode.png",
            "Seed fig. 3.6: Bode of the speed loop, open (L) and closed (T). Read the bandwidth where T crosses "
            "−3 dB (dotted) and the phase margin at the 0 dB crossing of L; the notch and peak near 35–60 Hz "
            "are the drive-train antiresonance and resonance.",
        )
        xlim, ylim = _zoom(position_rl.design_poles, 0.5 * current)
        section.add_figure(
            plot_root_locus_of(position_rl, xlim=xlim, ylim=ylim, title_suffix=" (high-frequency view)")[0],
            out,
            "fig_3_7_position_root_locus_high.png",
            "Seed fig. 3.7: root locus of the position loop as its gain is scaled by k, high-frequency view "
            "with the drive-train mode.",
        )
        low = 2 * np.pi * 4 * design.ema.targets.position_bandwidth_hz if design.ema.targets else 80.0
        xlim, ylim = _zoom(position_rl.design_poles, low)
        section.add_figure(
            plot_root_locus_of(position_rl, xlim=xlim, ylim=ylim, title_suffix=" (low-frequency view)")[0],
            out,
            "fig_3_8_position_root_locus_low.png",
            "Seed fig. 3.8: the same root locus near the origin, where the position-loop poles set the "
            "command response.",
        )
        section.add_figure(
            plot_loop_bode(responses, "position")[0],
            out,
            "fig_3_6_position_bode.png",
            "Bode of the position loop, open (L) and closed (T), with the speed loop closed inside it.",
        )

    progress("  actuators: stiffness and responses")
    stiffness = dynamic_stiffness(design, kinds, with_rigid_ema="ema" in kinds)
    marks = {f"flutter {flutter_hz:.2f} Hz": flutter_hz} if flutter_hz else None
    if "ema" in kinds:
        ema_only = StiffnessResult(stiffness.frequency_hz, ("ema",), stiffness.stiffness[:1])
        section.add_figure(
            plot_stiffness(ema_only, compliance=True, marks=marks)[0],
            out,
            "fig_3_14_ema_compliance.png",
            "Seed fig. 3.14: compliance β/T of the EMA. Its integral action makes it vanish at low frequency; "
            "its peak is where the actuator is softest.",
        )
        section.add_figure(
            plot_stiffness(ema_only, marks=marks)[0],
            out,
            "fig_3_15_ema_stiffness.png",
            "Seed fig. 3.15: dynamic stiffness T/β of the EMA. Below a few Hz the speed-loop integrator gives "
            "|S| ~ 1/f with a phase near −90°: a lag, a negative damping on any slow hinge oscillation; at "
            "high frequency S tends to the drive train, k_t + jω c_t.",
        )
        for input_name, number, what in (("T_ext", "3_16", "torque"), ("beta_cmd", "3_17", "command")):
            steps = step_responses(design, input_name)
            section.add_figure(
                steps.plot()[0],
                out,
                f"fig_{number}_ema_{what}_step.png",
                f"Seed fig. {number.replace('_', '.')}: EMA output rotation after a unit {what} step, "
                "the surface inertia as load.",
            )
        rigid = StiffnessResult(stiffness.frequency_hz, stiffness.labels[:2], stiffness.stiffness[:2])
        section.add_figure(
            plot_stiffness(rigid, marks=marks)[0],
            out,
            "fig_3_19_ema_stiffness_mechanical_mode.png",
            "Seed fig. 3.19: EMA dynamic stiffness with and without its first mechanical mode (the drive "
            "train made 10⁴ times stiffer). The mode caps the stiffness near k_t from a few tens of Hz on.",
        )
        for input_name, number, what in (("T_ext", "3_20", "torque"), ("beta_cmd", "3_21", "command")):
            steps = step_responses(design, input_name, rigid_ema=True)
            section.add_figure(
                steps.plot()[0],
                out,
                f"fig_{number}_ema_{what}_step_mechanical_mode.png",
                f"Seed fig. {number.replace('_', '.')}: unit {what} step with and without the first mechanical mode.",
            )
    if "ema" in kinds:
        with_freeplay = freeplay_stiffness(design, FREEPLAY_RATIOS, stiffness.frequency_hz)
        section.add_figure(
            plot_stiffness(
                with_freeplay,
                compliance=True,
                marks=marks,
                title="EMA compliance β/T through a hinge freeplay (describing function)",
            )[0],
            out,
            "fig_3_27_ema_compliance_freeplay.png",
            "Seed figs. 3.24–3.27: compliance of the EMA seen through its hinge freeplay, from the describing "
            "function, for sinusoids of amplitude A across the gap of 1.2, 2, 5 and 20 half-gaps (the same "
            "curves for every gap). Near the gap the actuator all but lets go of the surface; the freeplay "
            "is outside the position loop, so the loop cannot stiffen it.",
        )
    if "sha" in kinds:
        sha_only = StiffnessResult(stiffness.frequency_hz, ("sha",), stiffness.stiffness[-1:])
        section.add_figure(
            plot_stiffness(sha_only, marks=marks)[0],
            out,
            "fig_3_31_sha_stiffness.png",
            "Seed fig. 3.31: dynamic stiffness of the SHA. Finite and in phase at low frequency (leakage and "
            "valve pressure-flow coefficient), rising with a damper-like lead to the oil column "
            "4β_eA²/V·r² above the valve's band, then the piston inertia.",
        )
    if set(kinds) == {"ema", "sha"}:
        _ema_against_sha(design, section, out, stiffness, flutter_hz=flutter_hz)
    if flutter_hz:
        at = dynamic_stiffness(design, kinds, [flutter_hz])
        section.tables.append(_stiffness_table(at, design.wing.semi_span))
        summary["stiffness_at_flutter"] = {
            "frequency_hz": flutter_hz,
            **{k: {"magnitude": float(at.magnitude(k)[0]), "phase_deg": float(at.phase_deg(k)[0])} for k in kinds},
        }
    return section, summary


GUST_SPEEDS = (0.8, 0.97, 1.03)  # fractions of the flutter speed: below, near and above
FFT_SPEEDS = (0.4, 0.7, 0.9, 0.97)
GUST_BY_ACTUATOR_FRACTION = 0.97  # figs. 4.35-4.43: the hinges compared near the lowest of their flutter speeds


def _flutter_table_with_margin(cases: list[_Case], dive_speed: float | None) -> str:
    clearance = None if dive_speed is None else 1.15 * dive_speed
    head = "<tr><th>hinge</th><th>flutter speed [m/s]</th><th>frequency [Hz]</th><th>mode</th>"
    head += "<th>margin to 1.15 V_D</th></tr>" if clearance else "</tr>"
    rows = [head]
    for case in cases:
        r = case.result
        margin = ""
        if clearance:
            value = (
                "flutter free in range" if r.flutter is None else f"{100 * (r.flutter.speed / clearance - 1):+.1f} %"
            )
            margin = f"<td>{value}</td>"
        mode = "—" if r.flutter is None else f"{r.flutter.mode} ({r.mode_labels[r.flutter.mode]})"
        freq = "—" if r.flutter is None else f"{r.flutter.frequency_hz:.3f}"
        rows.append(
            f"<tr><td>{html.escape(case.title)}</td><td>{_speed(r.flutter_speed)}</td><td>{freq}</td>"
            f"<td>{html.escape(mode)}</td>{margin}</tr>"
        )
    caption = f"<caption>1.15 V_D = {clearance:.2f} m/s</caption>" if clearance else ""
    return "<table>" + caption + "\n" + "\n".join(rows) + "\n</table>"


def _flutter_section(design: Design, out: Path, progress: Callable[[str], None]) -> tuple[_Section, list[_Case]]:
    """The design as designed (seed figs. 4.6-4.9) and, with a control surface, every available
    hinge side by side (4.38-4.43), gust responses (4.12-4.20) and spectra."""
    kind = design.actuator
    section = _Section(
        "Aeroservoelastic flutter (seed chapter 4)",
        "The wing with its control surface held by the actuator: the actuator's drive block and the "
        "wing block joined with python-control's interconnect (the sweep uses the same system built by "
        "block algebra). Actuator modes (current loop, valve, integrators) are tracked with the wing's; "
        "only the wing's modes are drawn in the comparisons.",
    )
    cases: list[_Case] = []
    progress(f"  sweep: {design.name} as designed ({kind or 'binary'})")
    result = flutter_sweep(design, title=f"{design.name} ({actuator_name(kind) if kind else 'binary'})")
    cases.append(_Case("design", f"{design.name} as designed ({kind or 'binary'} hinge)", result))
    for figure, plot, file, caption in (
        (
            4.6,
            plot_real_part,
            "fig_4_6_real_part.png",
            "Real part of the poles against airspeed, the design as designed. A root above zero grows; the "
            "dashed line marks flutter onset, the dotted one divergence.",
        ),
        (
            4.7,
            plot_root_locus,
            "fig_4_7_root_locus.png",
            "Root locus against airspeed: every eigenvalue of the upper half-plane coloured by airspeed. "
            "Flutter is the branch that crosses the imaginary axis.",
        ),
        (4.8, plot_vg, "fig_4_8_damping.png", "Damping ratio against airspeed of every tracked mode."),
        (4.9, plot_vf, "fig_4_9_frequency.png", "Frequency against airspeed of every tracked mode."),
    ):
        section.add_figure(plot(result)[0], out, file, f"Seed fig. {figure}: {caption}")
    if design.control_surface is None:
        return section, cases

    for other in ("spring", "ema", "sha"):
        if other != "spring" and getattr(design, other) is None:
            continue
        progress(f"  sweep: {other} hinge")
        title = actuator_name(other)
        if other == "spring":
            title += f", k_β = {_stiffness(design.control_surface.stiffness_per_span)} N m/rad/m"
        cases.append(_Case(f"ase_{other}", title, flutter_sweep(design, actuator=other, title=title)))
    comparison = [(c.key.removeprefix("ase_"), c.result) for c in cases[1:]]
    section.tables.append(
        _flutter_table_with_margin(cases[1:], None if design.envelope is None else design.envelope.dive_speed)
    )
    section.add_figure(
        plot_actuator_comparison(comparison, "damping")[0],
        out,
        "fig_4_38_damping_by_actuator.png",
        "Seed figs. 4.38–4.43: damping of the wing's modes against airspeed with each hinge (colour) and "
        "mode (line style); the vertical lines are the flutter speeds. The actuator's dynamic stiffness at "
        "the flutter frequency decides the order: see the actuator section.",
    )
    section.add_figure(
        plot_actuator_comparison(comparison, "frequency")[0],
        out,
        "fig_4_39_frequency_by_actuator.png",
        "Frequencies of the wing's modes against airspeed with each hinge.",
    )

    flutter = result.flutter_speed
    if design.gust is not None and flutter is not None:
        progress("  gust responses")
        speeds = [f * flutter for f in GUST_SPEEDS]
        responses = [gust_response(design, v, t_end=4.0) for v in speeds]
        labels = [f"V = {v:.1f} m/s ({f:.2f} V_f)" for v, f in zip(speeds, GUST_SPEEDS, strict=True)]
        section.add_figure(
            plot_gust_responses(responses, labels=labels)[0],
            out,
            "fig_4_12_gust_responses.png",
            "Seed figs. 4.12–4.20: tip deflection, tip twist and control rotation after the design gust at "
            "speeds below, near and above the flutter speed V_f of the design (linear model): the response "
            "dies out below V_f and grows above it.",
        )
        spectra = []
        for f in FFT_SPEEDS:
            r = gust_response(design, f * flutter, t_end=8.0)
            spectra.append(amplitude_spectrum(r.t, r.z_tip, f"V = {f * flutter:.1f} m/s ({f:.2f} V_f)"))
        section.add_figure(
            plot_spectra(spectra, title="Spectrum of the tip deflection after the gust")[0],
            out,
            "fig_4_16_fft_z.png",
            "FFT of the tip deflection z after the gust at several speeds: the peak of the flutter mode "
            "sharpens and grows as its damping falls towards V_f.",
        )
    speeds = [r.flutter_speed for _, r in comparison if r.flutter_speed is not None]
    if design.gust is not None and len(comparison) > 1 and speeds:
        progress("  gust responses by actuator")
        speed = GUST_BY_ACTUATOR_FRACTION * min(speeds)
        responses = [gust_response(design, speed, actuator=k, t_end=4.0) for k, _ in comparison]
        section.add_figure(
            plot_gust_responses(
                responses,
                labels=[
                    f"{actuator_name(k)}: "
                    + ("no flutter" if r.flutter_speed is None else f"flutter {r.flutter_speed:.1f} m/s")
                    for k, r in comparison
                ],
                title=f"Design gust at V = {speed:.1f} m/s by actuator",
                by_actuator=True,
            )[0],
            out,
            "fig_4_35_4_43_gust_by_actuator.png",
            "Seed figs. 4.35–4.36 and 4.39–4.43: tip deflection, tip twist and control rotation after the design "
            f"gust with each hinge (colour), all at V = {speed:.1f} m/s ({GUST_BY_ACTUATOR_FRACTION:g} × the lowest "
            "of their flutter speeds): the hinge nearest its flutter speed rings longest. Bending and twist differ "
            "less between the hinges than the control rotation, which follows each hinge's dynamic stiffness.",
        )
    return section, cases


FREEPLAY_GAPS_DEG = (0.3, 0.6, 1.0)  # the gaps the report studies besides none
FREEPLAY_VALIDATION_GAP_DEG = 0.3  # the gap of the freeplay section when the design has none
FREEPLAY_RATIOS = (1.2, 2.0, 5.0, 20.0)  # A/delta of the describing-function stiffness curves
SINE_RATIOS, SINE_HZ = (2.0, 5.0, 20.0), 2.0  # command amplitudes (in delta) and frequency of the sine test


def _freeplay_section(design: Design, out: Path, progress: Callable[[str], None]) -> tuple[_Section, dict[str, object]]:
    """DF LCO branches against simulation (spring and, with one, the EMA) and the seed's Table 4.1."""
    has_gap = design.freeplay is not None and design.freeplay.gap_deg > 0
    gap = design.freeplay.gap_deg if has_gap else FREEPLAY_VALIDATION_GAP_DEG
    with_gap = design.with_values({"freeplay.gap_deg": gap})
    section = _Section(
        "Hinge freeplay (seed §3.1.6, §4.5.2)",
        "Describing-function limit cycles, checked by the nonlinear time simulation. The freeplay sits "
        "between the drive train (or the spring) and the surface; A is the amplitude of the relative "
        "rotation across it and δ its half-gap, so A/δ holds for every gap. The simulation propagates "
        "each linear piece exactly and locates every opening and closing of the gap by root-finding; "
        "it starts from rest with the surface turned by 2, 4, 8 and 16 δ and keeps the largest settled "
        f"cycle (the freeplay makes several attractors). Gap {gap:g}°.",
    )
    summary: dict[str, object] = {"validation_gap_deg": gap}
    kinds = ["spring"] + [k for k in ("ema", "sha") if getattr(design, k) is not None]
    rows = [
        "<tr><th>hinge</th><th>speed [m/s]</th><th>DF A/δ</th><th>simulated A/δ</th><th>DF f [Hz]</th>"
        "<th>simulated f [Hz]</th><th>amplitude error</th><th>frequency error</th></tr>"
    ]

    def pct(x: float | None) -> str:
        return "—" if x is None else f"{100 * x:+.1f} %"

    def num(x: float | None, fmt: str = ".4g") -> str:
        return "—" if x is None else format(x, fmt)

    for kind in kinds:
        progress(f"  freeplay: DF against simulation ({kind})")
        validation = validate_lco(with_gap, actuator=kind)
        summary[kind] = {
            "lco_onset_speed": validation.df.onset_speed,
            "flutter_branch_onset_speed": flutter_branch_onset(validation.df),
            "linear_flutter_speed": validation.df.linear_flutter_speed,
            "max_amplitude_error": validation.max_amplitude_error,
            "max_frequency_error": validation.max_frequency_error,
            "disagreements": list(validation.disagreements),
        }
        section.add_figure(
            validation.plot()[0],
            out,
            f"fig_lco_{kind}.png",
            f"DF LCO branches of the {actuator_name(kind)} hinge (stable solid, unstable dashed) with the "
            "simulated settled cycles. A cycle lives between the onset of the stable branch and the linear "
            "flutter speed, where the DF amplitude grows without bound; crosses mark speeds where no "
            "simulation settled on a cycle (all died out in the gap, or were still changing after "
            f"{validation.t_end:g} s).",
        )
        for p in validation.points:
            rows.append(
                f"<tr><td>{html.escape(actuator_name(kind))}</td><td>{p.speed:.2f}</td>"
                f"<td>{num(p.df_amplitude_ratio)}</td>"
                f"<td>{p.sim_amplitude_ratio:.4g}{'' if p.settled else ' (not settled)'}</td>"
                f"<td>{num(p.df_frequency_hz)}</td><td>{num(p.sim_frequency_hz)}</td>"
                f"<td>{pct(p.amplitude_error)}</td><td>{pct(p.frequency_error)}</td></tr>"
            )
    if design.ema is not None:
        progress("  freeplay: sine-excited EMA on the wing at rest")
        spectra = []
        for ratio in SINE_RATIOS:
            r = simulate_freeplay(
                with_gap,
                0.0,
                actuator="ema",
                command_amplitude=ratio * with_gap.freeplay.half_gap,
                command_frequency_hz=SINE_HZ,
                t_end=24.0,
                dt=1e-3,
            )
            late = r.t >= 8.0  # 32 whole periods after the transient
            spectra.append(amplitude_spectrum(r.t[late], r.beta[late], f"command amplitude {ratio:g} δ", unit="rad"))
        section.add_figure(
            plot_beta_spectra(
                spectra,
                title=f"Surface rotation under a {SINE_HZ:g} Hz command, {gap:g}° freeplay, wing at rest",
                f_max=25.0,
            )[0],
            out,
            "fig_3_26_sine_fft.png",
            "Seed figs. 3.24–3.26: spectrum of the surface rotation when the EMA on the wing at rest (V = 0) "
            f"follows a {SINE_HZ:g} Hz sinusoidal command through its {gap:g}° freeplay. The freeplay's odd "
            f"harmonics stand at {3 * SINE_HZ:g} and {5 * SINE_HZ:g} Hz, relatively strongest for the small "
            "commands that barely cross the gap; the other lines are the wing's modes excited by the impacts.",
        )
    section.tables.append(
        "<table>\n<caption>DF against simulation (errors = DF/simulation − 1, where both find a cycle; a DF "
        "cycle with no simulated one, or the reverse, is a disagreement)</caption>\n" + "\n".join(rows) + "\n</table>"
    )

    if design.gust is not None:
        kind = design.actuator
        progress(f"  freeplay: gust onset by gap ({kind})")
        onsets = gust_onsets(design, (0.0, *FREEPLAY_GAPS_DEG), actuator=kind)
        summary["gust_onset"] = [
            {"gap_deg": o.gap_deg, "simulated_speed": o.simulated_speed, "df_speed": o.df_speed} for o in onsets
        ]
        table = [
            f"<tr><th>total gap [deg]</th><th>simulated: lowest speed the {design.gust.amplitude:g} m/s gust "
            "response does not die out [m/s]</th><th>DF: onset of the stable branch [m/s]</th></tr>"
        ]
        table += [
            f"<tr><td>{o.gap_deg:g}</td><td>{_speed(o.simulated_speed)}</td><td>{_speed(o.df_speed)}</td></tr>"
            for o in onsets
        ]
        section.tables.append(
            f"<table>\n<caption>Seed Table 4.1: flutter onset against freeplay, {html.escape(actuator_name(kind))} "
            "hinge (gap 0: the linear flutter speed)</caption>\n" + "\n".join(table) + "\n</table>"
        )
        linear = onsets[0].simulated_speed
        if linear is not None:
            speed = 0.9 * linear
            responses = [
                simulate_freeplay(
                    design.with_values({"freeplay.gap_deg": g}), speed, gust_amplitude=design.gust.amplitude, t_end=10.0
                )
                for g in FREEPLAY_GAPS_DEG
            ]
            labels = [f"gap {g:g}°" for g in FREEPLAY_GAPS_DEG]
            summary["gust_response_limit_use"] = [
                {"gap_deg": g, "current": r.limit_use[0], "speed": r.limit_use[1]}
                for g, r in zip(FREEPLAY_GAPS_DEG, responses, strict=True)
                if r.limit_use is not None
            ]
            limit_text = "; ".join(
                f"{g:g}°: current {100 * r.limit_use[0]:.0f} %, speed {100 * r.limit_use[1]:.0f} %"
                for g, r in zip(FREEPLAY_GAPS_DEG, responses, strict=True)
                if r.limit_use is not None
            )
            section.add_figure(
                plot_gust_responses(
                    responses,
                    labels=labels,
                    title=f"Design gust with freeplay at V = {speed:.1f} m/s "
                    f"(0.9 × linear flutter), {actuator_name(kind)} hinge",
                )[0],
                out,
                "fig_4_21_freeplay_gust_responses.png",
                "Seed figs. 4.21–4.37: tip deflection, twist and control rotation after the design gust with "
                "several gaps, below the linear flutter speed: the linear model would let it die out, the "
                "freeplay sustains a limit cycle whose amplitude scales with the gap. Peak EMA current and speed "
                "demand (before the limits, which are simulated) against the limits: "
                f"{limit_text or 'n/a'}.",
            )
            if kind == "ema":
                _limits_figure(design, section, out, summary, speed)
            spectra = [
                amplitude_spectrum(r.t[r.t > 3.0], r.z_tip[r.t > 3.0], lbl)
                for r, lbl in zip(responses, labels, strict=True)
            ]
            section.add_figure(
                plot_spectra(spectra, title="Spectrum of the tip deflection with freeplay")[0],
                out,
                "fig_4_35_freeplay_fft_z.png",
                "FFT of the tip deflection after the gust (from 3 s on) for several gaps: the cycle's frequency "
                "and its harmonics (the freeplay's odd harmonics appear at 3f).",
            )
            _freeplay_speeds_figures(design, section, out, linear, onsets[1])
    return section, summary


FREEPLAY_GUST_SPEEDS = (0.45, 0.75, 0.97)  # fractions of the linear flutter speed: below the onset, in the LCO range
FREEPLAY_GUST_T_END = 40.0  # [s]: near V_f the flutter-mode transient takes ~30 s to decay onto the cycle
FREEPLAY_SPECTRUM_WINDOW = 10.0  # [s]: the settled end of those responses, for their spectra


def _freeplay_speeds_figures(design: Design, section: _Section, out: Path, linear: float, onset: GustOnset) -> None:
    """Seed figs. 4.25-4.34: one gap, the design gust at several speeds, and the spectra."""
    gap = onset.gap_deg
    with_gap = design.with_values({"freeplay.gap_deg": gap})
    speeds = [f * linear for f in FREEPLAY_GUST_SPEEDS]
    responses = [
        simulate_freeplay(with_gap, v, gust_amplitude=design.gust.amplitude, t_end=FREEPLAY_GUST_T_END) for v in speeds
    ]
    labels = [f"V = {v:.1f} m/s ({f:g} V_f)" for v, f in zip(speeds, FREEPLAY_GUST_SPEEDS, strict=True)]

    def cycle(r: NonlinearResponse) -> str:
        if r.lco.amplitude_ratio < 1.0:  # back inside the gap: no contact, no cycle
            return "dies out"
        if not r.lco.settled:
            return "not settled"
        return f"A/δ = {r.lco.amplitude_ratio:.2f} at {r.lco.frequency_hz:.2f} Hz"

    cycles = "; ".join(f"{v:.1f} m/s: {cycle(r)}" for v, r in zip(speeds, responses, strict=True))
    kind = actuator_name(design.actuator)
    section.add_figure(
        plot_beta_panels(
            [[r] for r in responses],
            [f"{gap:g}° of freeplay"],
            title=f"Design gust with {gap:g}° of freeplay at several speeds, {kind} hinge",
        )[0],
        out,
        "fig_4_25_4_34_freeplay_gust_by_speed.png",
        f"Seed figs. 4.25–4.34: the design gust with {gap:g}° of freeplay at "
        f"{', '.join(f'{f:g}' for f in FREEPLAY_GUST_SPEEDS)} "
        f"× the linear flutter speed V_f = {linear:.1f} m/s. Below the onset of Table 4.1 "
        f"({_speed(onset.simulated_speed)} m/s for this gap) the response dies out as in the linear model; above it "
        "a limit cycle settles; near V_f the lightly damped flutter mode takes tens of seconds to decay onto it. "
        f"Settled cycles (as aselin simulate --nonlinear extracts them): {cycles}.",
    )
    late = [r.t > r.t[-1] - FREEPLAY_SPECTRUM_WINDOW for r in responses]
    spectra = [
        amplitude_spectrum(r.t[m], r.beta[m], lbl, unit="rad")
        for r, m, lbl in zip(responses, late, labels, strict=True)
    ]
    section.add_figure(
        plot_beta_spectra(spectra, title=f"Spectrum of the control rotation, {gap:g}° of freeplay, several speeds")[0],
        out,
        "fig_4_37_freeplay_fft_beta_by_speed.png",
        f"FFT of the control rotation over the last {FREEPLAY_SPECTRUM_WINDOW:g} s at the same speeds: the settled "
        "cycle's frequency and the freeplay's odd harmonics (3f, 5f), decades below it.",
    )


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
FAILURE_DAMPER_RATIOS = (0.9, 1.0, 2.0)  # times the minimum damper, for the responses


def _failure_section(design: Design, out: Path, progress: Callable[[str], None]) -> tuple[_Section, dict[str, object]]:
    """Seed §4.7: the failed EMA, its fail-safe damper (figs. 4.47-4.54, Table 4.2)."""
    failure = design.failure
    sized = (failure.mode, failure.short_circuit)
    section = _Section(
        "Actuator failure (seed §4.7)",
        "After a detected failure the EMA's motor torque is shut off and the surface is held only by what "
        "remains of the actuator and a passive damper D at the hinge. The flutter speed is swept over D on a "
        "logarithmic grid (with D = 0); the minimum damper, the smallest D above which the model stays flutter "
        "free up to 1.15 V_D over the whole grid, is located by root-finding on that curve and confirmed on the "
        f"eigenvalues (and 0.9 × it checked to fail). The baseline sizes its damper for '{failure.mode}'"
        + (" (windings shorted)" if failure.short_circuit else "")
        + f" and carries D = {failure.damper:g} N m s/rad.",
    )
    results = []
    for mode, short, _, _ in FAILURE_CASES:
        progress(f"  failure: damper curve ({mode}{', shorted' if short else ''})")
        variant = design.with_values({"failure.mode": mode, "failure.short_circuit": short})
        results.append(damper_design(variant))
    rows = [
        "<tr><th>failure mode</th><th>what holds the surface</th><th>why considered</th>"
        "<th>flutter speed, no damper [m/s]</th><th>minimum damper [N m s/rad]</th>"
        "<th>flutter speed there [m/s]</th><th>shape of the curve</th></tr>"
    ]
    summary: dict[str, object] = {"required_speed": results[0].required_speed, "sized_for": failure.mode, "cases": []}
    for (mode, short, holds, why), r in zip(FAILURE_CASES, results, strict=True):
        low_d, low_v = r.lowest
        shape = "monotonic" if r.monotonic else "not monotonic"
        if low_v < r.undamped_flutter_speed:
            shape += f"; lowest {_speed(low_v)} m/s at D = {low_d:.4g} N m s/rad (worse than none)"
        minimum = "not achievable" if r.min_damper is None else f"{r.min_damper:.4g}"
        rows.append(
            f"<tr><td>{html.escape(r.failure_label)}{' (sized for)' if (mode, short) == sized else ''}</td>"
            f"<td>{html.escape(holds)}</td><td>{html.escape(why)}</td><td>{_speed(r.undamped_flutter_speed)}</td>"
            f"<td>{minimum}</td><td>{_speed(r.min_damper_flutter_speed)}</td><td>{html.escape(shape)}</td></tr>"
        )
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
    section.tables.append(
        "<table>\n<caption>Seed Table 4.2: the failure modes considered (requirement 1.15 V_D = "
        f"{results[0].required_speed:.2f} m/s)</caption>\n" + "\n".join(rows) + "\n</table>"
    )
    design_result = results[[(m, sc) for m, sc, _, _ in FAILURE_CASES].index(sized)]
    section.add_figure(
        plot_damper(results)[0],
        out,
        "fig_4_47_damper_flutter_speed.png",
        "Seed figs. 4.47–4.49: flutter speed of the failed EMA against the hinge damper D, for the three failure "
        "modes, with the requirement 1.15 V_D; right, a zoom on the requirement. D = 0 sits at the left end of "
        "the axis. The curves need not be monotonic: the free surface's own mode loses damping first as a small "
        "damper couples it to the wing, and only a damper large enough to hold the surface against the torsion "
        "mode clears the requirement.",
    )
    summary["min_damper"] = design_result.min_damper
    if design_result.min_damper and design.gust is not None:
        progress("  failure: gust responses by damper")
        required = design_result.required_speed
        speeds = (0.9 * required, required)
        dampers = [ratio * design_result.min_damper for ratio in FAILURE_DAMPER_RATIOS]
        responses = [
            [
                gust_response(design.with_values({"failure.damper": d}), v, actuator="ema-failed", t_end=10.0)
                for d in dampers
            ]
            for v in speeds
        ]
        below = critical_speed(flutter_sweep(design.with_values({"failure.damper": dampers[0]}), actuator="ema-failed"))
        labels = [
            f"D = {d:.0f} N m s/rad ({ratio:g} × minimum)"
            for d, ratio in zip(dampers, FAILURE_DAMPER_RATIOS, strict=True)
        ]
        section.add_figure(
            plot_beta_panels(responses, labels, title=f"Failed EMA ({design_result.failure_label}), design gust")[0],
            out,
            "fig_4_50_failure_gust_beta.png",
            "Seed figs. 4.50–4.54: control rotation after the design gust with the EMA failed, for dampers of "
            + ", ".join(f"{x:g}" for x in FAILURE_DAMPER_RATIOS)
            + " times the minimum, at 0.9 × 1.15 V_D and at 1.15 V_D itself. At the requirement the minimum damper "
            "leaves the critical mode neutral (a sustained oscillation), less lets it grow, twice the minimum damps "
            f"it. The curve rises steeply just below the minimum: {FAILURE_DAMPER_RATIOS[0]:g} × the minimum "
            f"flutters from {below:.2f} m/s already.",
        )
        late = [(r.t >= 2.0) for r in responses[1]]
        spectra = [
            amplitude_spectrum(r.t[m], r.beta[m], label, unit="rad")
            for r, m, label in zip(responses[1], late, labels, strict=True)
        ]
        section.add_figure(
            plot_beta_spectra(spectra, title=f"Control rotation at {required:.2f} m/s, failed EMA")[0],
            out,
            "fig_4_52_failure_fft.png",
            "FFT of the control rotation after the gust (from 2 s on) at 1.15 V_D for the three damper ratios: the "
            "line of the critical mode (the surface's own, near 4 Hz) grows as the damper falls to and below the "
            "minimum; with twice the minimum the torsion mode near 5.6 Hz is what remains.",
        )
    return section, summary


LIMIT_GUST_FACTOR = 2.0  # the design gust times this, to show the EMA's limits at work


def _limits_figure(design: Design, section: _Section, out: Path, summary: dict, speed: float) -> None:
    """The EMA with and without its current and speed limits, after a gust that reaches them."""
    gap = FREEPLAY_GAPS_DEG[0]
    with_gap = design.with_values({"freeplay.gap_deg": gap})
    gust = LIMIT_GUST_FACTOR * design.gust.amplitude
    limited, linear = (
        simulate_freeplay(with_gap, speed, gust_amplitude=gust, t_end=6.0, saturate=s) for s in (True, False)
    )
    peak = [float(np.degrees(np.abs(r.beta).max())) for r in (limited, linear)]
    summary["limited_gust"] = {
        "gust_amplitude": gust,
        "speed": speed,
        "gap_deg": gap,
        "current_use": limited.limit_use[0],
        "speed_use": limited.limit_use[1],
        "peak_beta_deg_limited": peak[0],
        "peak_beta_deg_linear": peak[1],
    }
    section.add_figure(
        plot_limited_response(
            limited,
            linear,
            title=f"EMA limits: {gust:g} m/s gust at V = {speed:.1f} m/s, {gap:g}° freeplay",
        )[0],
        out,
        "fig_ema_limits.png",
        f"The EMA's current ({design.ema.current_limit:g} A) and motor-speed ({design.ema.speed_limit:g} rad/s) "
        f"limits at work: a gust of {LIMIT_GUST_FACTOR:g} × the design gust asks "
        f"{100 * limited.limit_use[0]:.0f} % of the current and {100 * limited.limit_use[1]:.0f} % of the speed. "
        f"Limited, the actuator gives way and the surface peaks at {peak[0]:.2f}° against {peak[1]:.2f}° with "
        "linear loops. Once the demand is back within the limits the back-calculation anti-windup has kept the "
        "speed integral near its unlimited value, and the two responses come together on the same freeplay cycle.",
    )


def _render(design: Design, work: Path, progress: Callable[[str], None]) -> dict[str, object]:
    """Every section of the report of ``design`` into the directory ``work``; returns its summary."""
    literature, cases = _literature_section(design, work, progress)
    flutter, flutter_cases = _flutter_section(design, work, progress)
    cases += flutter_cases
    sections = [literature]
    summary: dict[str, object] = {"design": design.name, "source": design.source, "aselin_version": __version__}
    if design.ema is not None or design.sha is not None:
        spring = next(c.result for c in cases if c.key == "ase_spring")
        actuators, actuator_summary = _actuator_section(design, work, progress, spring.flutter_frequency_hz)
        sections.append(actuators)
        summary["actuators"] = actuator_summary
    sections.append(flutter)
    if design.control_surface is not None:
        freeplay, freeplay_summary = _freeplay_section(design, work, progress)
        sections.append(freeplay)
        summary["freeplay"] = freeplay_summary
    if design.failure is not None and design.ema is not None and design.envelope is not None:
        failure, failure_summary = _failure_section(design, work, progress)
        sections.append(failure)
        summary["failure"] = failure_summary
    summary["cases"] = {case.key: _case_summary(case) for case in cases}
    if design.envelope is not None:
        summary["required_speed"] = 1.15 * design.envelope.dive_speed
    (work / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    (work / "index.html").write_text(_html(design, sections), encoding="utf-8")
    return summary


def write_report(design: Design, out: Path, progress: Callable[[str], None] = lambda _msg: None) -> Path:
    """Regenerate the report of ``design`` into ``out``; returns ``out``.

    ``out`` is checked before anything is computed and replaced atomically
    (:func:`aselin.outputs.write_report_dir`): a directory that is neither new, empty nor an
    earlier aselin report is refused with :class:`aselin.errors.InputError`."""
    progress(f"aselin report: {design.source or design.name} -> {Path(out).resolve()}")
    return write_report_dir(out, lambda work: _render(design, work, progress), [design.source])
