"""The report: figures, ``index.html`` and ``summary.json`` regenerated from one design.

The directory is written atomically: everything goes to a temporary sibling that replaces
the old report only once complete, so a failed run leaves the previous report as it was.
"""

from __future__ import annotations

import html
import json
import os
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib.pyplot as plt

from aselin import __version__
from aselin.analysis.flutter import FlutterResult, flutter_sweep
from aselin.design import Design
from aselin.plots.flutter import plot_real_part, plot_root_locus, plot_vf_vg

# Literature control stiffnesses of the seed's figures 2.3-2.5 [N m/rad per m of span].
CONTROL_STIFFNESS = {"low": 1e3, "medium": 1e4, "high": 1e5}


@dataclass
class _Section:
    title: str
    text: str
    figures: list[tuple[str, str]] = field(default_factory=list)  # (file, caption)
    tables: list[str] = field(default_factory=list)  # HTML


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
figcaption { font-size: .92em; color: #444; }
table { border-collapse: collapse; margin: 1em 0; font-size: .92em; }
th, td { border: 1px solid #bbb; padding: .3em .6em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
"""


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
    for section in sections:
        parts.append(f"<h2>{html.escape(section.title)}</h2>")
        parts.append(f"<p>{section.text}</p>")
        parts.extend(section.tables)
        for file, caption in section.figures:
            parts.append(
                f'<figure><img src="{file}" alt="{html.escape(caption)}">'
                f"<figcaption>{html.escape(caption)}</figcaption></figure>"
            )
    parts.append("</body></html>")
    return "\n".join(parts)


def _literature_section(design: Design, out: Path, progress: Callable[[str], None]) -> tuple[_Section, list[_Case]]:
    section = _Section(
        "Literature model (seed chapter 2, appendix B)",
        "The Wright &amp; Cooper wing with strip-theory aerodynamics and the simplified unsteady damping "
        "derivatives. Modes are tracked by eigenvector correlation; every change of sign of a mode's "
        "damping is located by root-finding between grid points. Divergence is a real root through zero; "
        "reversal is the static speed at which a held control rotation no longer changes the wing's lift.",
    )
    cases: list[_Case] = []

    def add(key: str, title: str, variant: Design, figure: str | None, caption: str) -> FlutterResult:
        progress(f"  sweep: {title}")
        result = flutter_sweep(variant, title=title)
        cases.append(_Case(key, title, result))
        if figure is not None:
            fig, _ = plot_vf_vg(result)
            fig.savefig(out / figure, dpi=110)
            plt.close(fig)
            section.figures.append((figure, caption))
        return result

    design_result = add("design", f"{design.name} (as designed)", design, None, "")
    for name, figure in (("root_locus.png", plot_root_locus), ("real_part.png", plot_real_part)):
        fig, _ = figure(design_result)
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
    section.figures.append(
        (
            "root_locus.png",
            "Root locus against airspeed of the design: every eigenvalue of the upper half-plane, coloured "
            "by airspeed. Flutter is a branch crossing the imaginary axis (Re λ = 0) into the right half-plane.",
        )
    )
    section.figures.append(
        (
            "real_part.png",
            "Real part of the poles against airspeed. A mode is unstable where its curve is above zero; the "
            "dashed line marks flutter onset and the dotted line divergence.",
        )
    )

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


def write_report(design: Design, out: Path, progress: Callable[[str], None] = lambda _msg: None) -> Path:
    """Regenerate the report of ``design`` into ``out``; returns ``out``."""
    out = Path(out).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent))
    try:
        progress(f"aselin report: {design.source or design.name} -> {out}")
        section, cases = _literature_section(design, work, progress)
        summary = {
            "design": design.name,
            "source": design.source,
            "aselin_version": __version__,
            "cases": {case.key: _case_summary(case) for case in cases},
        }
        (work / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
        (work / "index.html").write_text(_html(design, [section]), encoding="utf-8")
        os.chmod(work, 0o755)
        _replace_dir(work, out)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    return out


def _replace_dir(new: Path, out: Path) -> None:
    """Put ``new`` in place of ``out``: two renames, the old report removed only after."""
    if out.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
        old.rmdir()
        out.rename(old)
        new.rename(out)
        shutil.rmtree(old, ignore_errors=True)
    else:
        new.rename(out)
