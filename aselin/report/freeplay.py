"""Report section: hinge freeplay, the describing function checked by simulation (seed §3.1.6, §4.5.2)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from aselin.analysis.gust import amplitude_spectrum
from aselin.design import Design
from aselin.plots.gust import (
    plot_beta_panels,
    plot_beta_spectra,
    plot_gust_responses,
    plot_limited_response,
    plot_spectra,
)
from aselin.plots.lco import plot_lco
from aselin.plots.style import actuator_name
from aselin.report.format import number_text, percent_text, speed_text
from aselin.report.page import FigureEntry, ReportSection, Row, Table, save_figure
from aselin.report.settings import ReportSettings
from aselin.sim.freeplay import NonlinearResponse, simulate_freeplay
from aselin.sim.validation import START_RATIOS, GustOnset, flutter_branch_onset, gust_onsets, validate_lco

__all__ = ["freeplay_section", "listed_text"]


def listed_text(values: tuple[float, ...], unit: str = "") -> str:
    """(2, 4, 8) -> '2, 4 and 8' (each followed by ``unit``)."""
    text = [f"{v:g}{unit}" for v in values]
    return text[0] if len(text) == 1 else ", ".join(text[:-1]) + " and " + text[-1]


def _validation(
    design: Design,
    with_gap: Design,
    out: Path,
    summary: dict,
    *,
    settings: ReportSettings,
    progress: Callable[[str], None],
) -> tuple[list[FigureEntry], Table]:
    """The DF branches of every hinge against the simulated cycles."""
    kinds = ["spring"] + [k for k in ("ema", "sha") if getattr(design, k) is not None]
    header = (
        "hinge",
        "speed [m/s]",
        "DF A/δ",
        "simulated A/δ",
        "DF f [Hz]",
        "simulated f [Hz]",
        "amplitude error",
        "frequency error",
    )
    rows = [Row(header, header=True)]
    figures = []
    for kind in kinds:
        progress(f"  freeplay: DF against simulation ({kind})")
        validation = validate_lco(with_gap, actuator=kind, t_end=settings.validation_t_end)
        summary[kind] = {
            "lco_onset_speed": validation.df.onset_speed,
            "flutter_branch_onset_speed": flutter_branch_onset(validation.df),
            "linear_flutter_speed": validation.df.linear_flutter_speed,
            "max_amplitude_error": validation.max_amplitude_error,
            "max_frequency_error": validation.max_frequency_error,
            "disagreements": list(validation.disagreements),
        }
        figures.append(
            save_figure(
                plot_lco(validation.df, validation=validation)[0],
                out,
                f"fig_lco_{kind}.png",
                f"DF LCO branches of the {actuator_name(kind)} hinge (stable solid, unstable dashed) with the "
                "simulated settled cycles. A cycle lives between the onset of the stable branch and the linear "
                "flutter speed, where the DF amplitude grows without bound; crosses mark speeds where no "
                "simulation settled on a cycle (all died out in the gap, or were still changing after "
                f"{validation.t_end:g} s).",
            )
        )
        for p in validation.points:
            rows.append(
                Row(
                    (
                        actuator_name(kind),
                        f"{p.speed:.2f}",
                        number_text(p.df_amplitude_ratio),
                        f"{p.sim_amplitude_ratio:.4g}{'' if p.settled else ' (not settled)'}",
                        number_text(p.df_frequency_hz),
                        number_text(p.sim_frequency_hz),
                        percent_text(p.amplitude_error),
                        percent_text(p.frequency_error),
                    )
                )
            )
    caption = (
        "DF against simulation (errors = DF/simulation − 1, where both find a cycle; a DF "
        "cycle with no simulated one, or the reverse, is a disagreement)"
    )
    return figures, Table(tuple(rows), caption)


def _sine_spectrum(with_gap: Design, gap: float, out: Path, settings: ReportSettings) -> FigureEntry:
    """Seed figs. 3.24-3.26: the EMA on the wing at rest following a sinusoidal command."""
    hz = settings.sine_hz
    spectra = []
    for ratio in settings.sine_ratios:
        r = simulate_freeplay(
            with_gap,
            0.0,
            actuator="ema",
            command_amplitude=ratio * with_gap.freeplay.half_gap,
            command_frequency_hz=hz,
            t_end=settings.sine_t_end,
            dt=settings.sine_dt,
        )
        late = r.t >= settings.sine_settled_from
        spectra.append(amplitude_spectrum(r.t[late], r.beta[late], f"command amplitude {ratio:g} δ", unit="rad"))
    return save_figure(
        plot_beta_spectra(
            spectra,
            title=f"Surface rotation under a {hz:g} Hz command, {gap:g}° freeplay, wing at rest",
            f_max=settings.sine_f_max,
        )[0],
        out,
        "fig_3_26_sine_fft.png",
        "Seed figs. 3.24–3.26: spectrum of the surface rotation when the EMA on the wing at rest (V = 0) "
        f"follows a {hz:g} Hz sinusoidal command through its {gap:g}° freeplay. The freeplay's odd "
        f"harmonics stand at {3 * hz:g} and {5 * hz:g} Hz, relatively strongest for the small "
        "commands that barely cross the gap; the other lines are the wing's modes excited by the impacts.",
    )


def _onset_table(design: Design, onsets: tuple[GustOnset, ...], kind: str) -> Table:
    header = (
        "total gap [deg]",
        f"simulated: lowest speed the {design.gust.amplitude:g} m/s gust response does not die out [m/s]",
        "DF: onset of the stable branch [m/s]",
    )
    rows = [Row(header, header=True)]
    rows += [Row((f"{o.gap_deg:g}", speed_text(o.simulated_speed), speed_text(o.df_speed))) for o in onsets]
    caption = (
        f"Seed Table 4.1: flutter onset against freeplay, {actuator_name(kind)} hinge (gap 0: the linear flutter speed)"
    )
    return Table(tuple(rows), caption)


def _gust_with_freeplay(
    design: Design, onsets: tuple[GustOnset, ...], out: Path, summary: dict, settings: ReportSettings
) -> list[FigureEntry]:
    """Seed figs. 4.21-4.37: the design gust with each gap below the linear flutter speed (the
    first onset, gap 0), and (4.25-4.37) with the first gap at several speeds."""
    kind, linear, onset = design.actuator, onsets[0].simulated_speed, onsets[1]
    fraction = settings.freeplay_gust_fraction
    speed = fraction * linear
    gaps = settings.freeplay_gaps_deg
    responses = [
        simulate_freeplay(
            design.with_values({"freeplay.gap_deg": g}),
            speed,
            gust_amplitude=design.gust.amplitude,
            t_end=settings.freeplay_gust_t_end,
        )
        for g in gaps
    ]
    labels = [f"gap {g:g}°" for g in gaps]
    summary["gust_response_limit_use"] = [
        {"gap_deg": g, "current": r.limit_use[0], "speed": r.limit_use[1]}
        for g, r in zip(gaps, responses, strict=True)
        if r.limit_use is not None
    ]
    limit_text = "; ".join(
        f"{g:g}°: current {100 * r.limit_use[0]:.0f} %, speed {100 * r.limit_use[1]:.0f} %"
        for g, r in zip(gaps, responses, strict=True)
        if r.limit_use is not None
    )
    figures = [
        save_figure(
            plot_gust_responses(
                responses,
                labels=labels,
                title=f"Design gust with freeplay at V = {speed:.1f} m/s "
                f"({fraction:g} × linear flutter), {actuator_name(kind)} hinge",
            )[0],
            out,
            "fig_4_21_freeplay_gust_responses.png",
            "Seed figs. 4.21–4.37: tip deflection, twist and control rotation after the design gust with "
            "several gaps, below the linear flutter speed: the linear model would let it die out, the "
            "freeplay sustains a limit cycle whose amplitude scales with the gap. Peak EMA current and speed "
            "demand (before the limits, which are simulated) against the limits: "
            f"{limit_text or 'n/a'}.",
        )
    ]
    if kind == "ema":
        figures.append(_limits_figure(design, out, summary, speed, settings))
    start = settings.freeplay_spectrum_from
    spectra = [
        amplitude_spectrum(r.t[r.t > start], r.z_tip[r.t > start], lbl)
        for r, lbl in zip(responses, labels, strict=True)
    ]
    figures.append(
        save_figure(
            plot_spectra(spectra, title="Spectrum of the tip deflection with freeplay")[0],
            out,
            "fig_4_35_freeplay_fft_z.png",
            f"FFT of the tip deflection after the gust (from {start:g} s on) for several gaps: the cycle's frequency "
            "and its harmonics (the freeplay's odd harmonics appear at 3f).",
        )
    )
    figures += _freeplay_speeds_figures(design, out, linear, onset, settings)
    return figures


def _freeplay_speeds_figures(
    design: Design, out: Path, linear: float, onset: GustOnset, settings: ReportSettings
) -> list[FigureEntry]:
    """Seed figs. 4.25-4.34: one gap, the design gust at several speeds, and the spectra."""
    gap = onset.gap_deg
    with_gap = design.with_values({"freeplay.gap_deg": gap})
    fractions = settings.freeplay_gust_speeds
    speeds = [f * linear for f in fractions]
    responses = [
        simulate_freeplay(with_gap, v, gust_amplitude=design.gust.amplitude, t_end=settings.freeplay_speeds_t_end)
        for v in speeds
    ]
    labels = [f"V = {v:.1f} m/s ({f:g} V_f)" for v, f in zip(speeds, fractions, strict=True)]

    def cycle(r: NonlinearResponse) -> str:
        if r.lco.amplitude_ratio < 1.0:  # back inside the gap: no contact, no cycle
            return "dies out"
        if not r.lco.settled:
            return "not settled"
        return f"A/δ = {r.lco.amplitude_ratio:.2f} at {r.lco.frequency_hz:.2f} Hz"

    cycles = "; ".join(f"{v:.1f} m/s: {cycle(r)}" for v, r in zip(speeds, responses, strict=True))
    kind = actuator_name(design.actuator)
    window = settings.freeplay_spectrum_window
    late = [r.t > r.t[-1] - window for r in responses]
    spectra = [
        amplitude_spectrum(r.t[m], r.beta[m], lbl, unit="rad")
        for r, m, lbl in zip(responses, late, labels, strict=True)
    ]
    return [
        save_figure(
            plot_beta_panels(
                [[r] for r in responses],
                [f"{gap:g}° of freeplay"],
                title=f"Design gust with {gap:g}° of freeplay at several speeds, {kind} hinge",
            )[0],
            out,
            "fig_4_25_4_34_freeplay_gust_by_speed.png",
            f"Seed figs. 4.25–4.34: the design gust with {gap:g}° of freeplay at "
            f"{', '.join(f'{f:g}' for f in fractions)} "
            f"× the linear flutter speed V_f = {linear:.1f} m/s. Below the onset of Table 4.1 "
            f"({speed_text(onset.simulated_speed)} m/s for this gap) the response dies out as in the linear model; "
            "above it a limit cycle settles; near V_f the lightly damped flutter mode takes tens of seconds to decay "
            f"onto it. Settled cycles (as aselin simulate --nonlinear extracts them): {cycles}.",
        ),
        save_figure(
            plot_beta_spectra(spectra, title=f"Spectrum of the control rotation, {gap:g}° of freeplay, several speeds")[
                0
            ],
            out,
            "fig_4_37_freeplay_fft_beta_by_speed.png",
            f"FFT of the control rotation over the last {window:g} s at the same speeds: the settled "
            "cycle's frequency and the freeplay's odd harmonics (3f, 5f), decades below it.",
        ),
    ]


def _limits_figure(design: Design, out: Path, summary: dict, speed: float, settings: ReportSettings) -> FigureEntry:
    """The EMA with and without its current and speed limits, after a gust that reaches them."""
    gap = settings.freeplay_gaps_deg[0]
    with_gap = design.with_values({"freeplay.gap_deg": gap})
    factor = settings.limit_gust_factor
    gust = factor * design.gust.amplitude
    limited, linear = (
        simulate_freeplay(with_gap, speed, gust_amplitude=gust, t_end=settings.limits_t_end, saturate=s)
        for s in (True, False)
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
    return save_figure(
        plot_limited_response(
            limited, linear, title=f"EMA limits: {gust:g} m/s gust at V = {speed:.1f} m/s, {gap:g}° freeplay"
        )[0],
        out,
        "fig_ema_limits.png",
        f"The EMA's current ({design.ema.current_limit:g} A) and motor-speed ({design.ema.speed_limit:g} rad/s) "
        f"limits at work: a gust of {factor:g} × the design gust asks "
        f"{100 * limited.limit_use[0]:.0f} % of the current and {100 * limited.limit_use[1]:.0f} % of the speed. "
        f"Limited, the actuator gives way and the surface peaks at {peak[0]:.2f}° against {peak[1]:.2f}° with "
        "linear loops. Once the demand is back within the limits the back-calculation anti-windup has kept the "
        "speed integral near its unlimited value, and the two responses come together on the same freeplay cycle.",
    )


def freeplay_section(
    design: Design, out: Path, settings: ReportSettings, progress: Callable[[str], None]
) -> ReportSection:
    """DF LCO branches against simulation (spring and, with one, the EMA) and the seed's Table 4.1."""
    has_gap = design.freeplay is not None and design.freeplay.gap_deg > 0
    gap = design.freeplay.gap_deg if has_gap else settings.validation_gap_deg
    with_gap = design.with_values({"freeplay.gap_deg": gap})
    summary: dict[str, object] = {"validation_gap_deg": gap}
    figures, validation_table = _validation(design, with_gap, out, summary, settings=settings, progress=progress)
    tables = [validation_table]
    if design.ema is not None:
        progress("  freeplay: sine-excited EMA on the wing at rest")
        figures.append(_sine_spectrum(with_gap, gap, out, settings))
    if design.gust is not None:
        kind = design.actuator
        progress(f"  freeplay: gust onset by gap ({kind})")
        onsets = gust_onsets(
            design,
            (0.0, *settings.freeplay_gaps_deg),
            actuator=kind,
            n_scan=settings.onset_scan,
            t_end=settings.onset_t_end,
        )
        summary["gust_onset"] = [o.to_json() for o in onsets]
        tables.append(_onset_table(design, onsets, kind))
        linear = onsets[0].simulated_speed
        if linear is not None:
            figures += _gust_with_freeplay(design, onsets, out, summary, settings)
    return ReportSection(
        "Hinge freeplay (seed §3.1.6, §4.5.2)",
        "Describing-function limit cycles, checked by the nonlinear time simulation. The freeplay sits "
        "between the drive train (or the spring) and the surface; A is the amplitude of the relative "
        "rotation across it and δ its half-gap, so A/δ holds for every gap. The simulation propagates "
        "each linear piece exactly and locates every opening and closing of the gap by root-finding; "
        f"it starts from rest with the surface turned by {listed_text(START_RATIOS)} δ and keeps the largest settled "
        f"cycle (the freeplay makes several attractors). Gap {gap:g}°.",
        tuple(figures),
        tuple(tables),
        summary,
    )
