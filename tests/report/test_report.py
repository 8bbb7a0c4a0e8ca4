"""The report of the baseline design: its files, its numbers, its page (one report shared)."""

from __future__ import annotations

import html
import json
import re

import numpy as np
import pytest

from aselin.analysis.flutter import flutter_sweep
from aselin.analysis.validation import ONSET_RESOLUTION
from aselin.report import ReportSettings, write_report
from aselin.sim.freeplay import simulate_freeplay

from ..conftest import binary_divergence_speed, reversal_speed_by_hand

# One report for the whole module: xdist keeps these tests on one worker. The whole baseline
# report is a long run: make validate (and CI) runs it, not make test.
pytestmark = [pytest.mark.xdist_group("baseline_report"), pytest.mark.slow]

ACTUATOR_FIGURES = {
    "fig_ema_speed_loop_root_locus.png",
    "fig_ema_speed_loop_bode.png",
    "fig_ema_position_loop_root_locus.png",
    "fig_ema_position_loop_root_locus_slow.png",
    "fig_ema_position_loop_bode.png",
    "fig_ema_compliance.png",
    "fig_ema_stiffness.png",
    "fig_ema_torque_step.png",
    "fig_ema_command_step.png",
    "fig_ema_stiffness_drive_train_mode.png",
    "fig_ema_torque_step_drive_train_mode.png",
    "fig_ema_command_step_drive_train_mode.png",
    "fig_sha_stiffness.png",
    "fig_stiffness_ema_vs_sha.png",
    "fig_stiffness_ema_vs_sha_freeplay.png",
    "fig_ema_compliance_freeplay.png",
    "fig_ema_freeplay_sine_spectrum.png",
}

DESIGN_FIGURES = {
    "fig_design_real_part.png",
    "fig_design_root_locus.png",
    "fig_design_damping.png",
    "fig_design_frequency.png",
}

ASE_FIGURES = {
    "fig_clearance_damping.png",  # issue 31: the clearance on the governing model
    "fig_lco_spring.png",
    "fig_lco_ema.png",
    "fig_lco_sha.png",
    "fig_freeplay_gust_by_gap.png",
    "fig_freeplay_spectra_by_gap.png",
    "fig_freeplay_gust_by_speed.png",
    "fig_freeplay_spectra_by_speed.png",
    "fig_ema_limits.png",
    "fig_failure_damper_flutter_speed.png",
    "fig_failure_gust_by_damper.png",
    "fig_failure_spectra.png",
    "fig_failure_small_and_large_damper.png",
    "fig_damping_by_actuator.png",
    "fig_frequency_by_actuator.png",
    "fig_gust_design_by_speed.png",
    "fig_gust_design_spectra.png",
    "fig_gust_by_actuator.png",
    "fig_gust_literature_by_stiffness.png",  # the literature model needs the baseline's [gust]
    "fig_gust_literature_at_flutter.png",
    "fig_aero_literature.png",  # issue 14: both aerodynamic models, each hinge
    "fig_aero_spring.png",
    "fig_aero_ema.png",
    "fig_aero_sha.png",
    "fig_aero_ema_failed.png",
    "fig_loops_flutter_tradeoff.png",  # issue 16: the loops designed for flutter
    "fig_loops_flutter_vg.png",
    "fig_loops_flutter_stiffness.png",
}

EXPECTED_FIGURES = {
    "fig_vg_literature_low.png",
    "fig_vg_literature_medium.png",
    "fig_vg_literature_high.png",
    "fig_vg_binary_no_aero_damping.png",
    "fig_vg_binary_quasi_steady.png",
    "fig_vg_binary_unsteady.png",
    "fig_benchmark_hodges_pierce.png",
    "fig_benchmark_conner.png",
    "fig_benchmark_conner_lco.png",  # issue 15: the exact cycles against the experiment
    *DESIGN_FIGURES,
}


# The baseline's report with shorter simulations where these tests read no number (the freeplay
# gusts by speed, the sine test, the failed EMA's gusts): its structure and every summary value
# the tests check are the full report's; `make report` renders the full one.
SHORTER = ReportSettings(
    validation_t_end=15.0,
    exact_speeds=20,
    onset_scan=8,
    onset_t_end=12.0,
    freeplay_speeds_t_end=12.0,
    freeplay_spectrum_window=6.0,
    sine_t_end=12.0,
    freeplay_gust_t_end=6.0,
    failure_gust_t_end=6.0,
    tradeoff_points=2,  # the design's own bandwidth and a third of it
)


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory, baseline):
    out = tmp_path_factory.mktemp("report") / "baseline"
    write_report(baseline, out, settings=SHORTER)
    return out


def test_report_contents(report_dir, baseline):
    files = {p.name for p in report_dir.iterdir()}
    figures = EXPECTED_FIGURES | ACTUATOR_FIGURES | ASE_FIGURES
    svg = {name.replace(".png", ".svg") for name in figures}  # every figure also as SVG
    assert files == figures | svg | {"index.html", "summary.json", ".aselin-report"}
    assert all((report_dir / name).read_text()[:200].lstrip().startswith("<?xml") for name in svg)
    for name in EXPECTED_FIGURES:
        assert (report_dir / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = json.loads((report_dir / "summary.json").read_text())
    cases = summary["cases"]
    assert cases["literature_low"]["flutter_speed"] == pytest.approx(37.4245, abs=1e-4)  # REGRESSION
    assert cases["literature_high"]["flutter_speed"] == pytest.approx(82.2195, abs=1e-4)  # REGRESSION
    assert cases["binary_unsteady"]["divergence_speed"] == pytest.approx(binary_divergence_speed(baseline), rel=1e-8)
    assert cases["design"]["reversal_speed"] == pytest.approx(reversal_speed_by_hand(baseline), rel=1e-10)
    assert cases["design"] == {**cases["ase_ema"], "title": cases["design"]["title"]}
    assert cases["ase_spring"]["flutter_speed"] == cases["literature_high"]["flutter_speed"]  # the same hinge
    assert summary["required_speed"] == pytest.approx(1.15 * 65.0)
    freeplay = summary["freeplay"]
    assert [o["gap_deg"] for o in freeplay["gust_onset"]] == [0.0, 0.3, 0.6, 1.0]
    assert freeplay["gust_onset"][0]["simulated_speed"] == pytest.approx(cases["design"]["flutter_speed"])
    for o in freeplay["gust_onset"][1:]:  # freeplay lowers the speed at which the gust response lives on
        assert o["simulated_speed"] < freeplay["gust_onset"][0]["simulated_speed"]
    assert freeplay["ema"]["max_amplitude_error"] < 0.3
    assert cases["binary_no_aero_damping"]["crossings"][1]["kind"] == "recovery"
    actuators = summary["actuators"]
    assert actuators["loops"]["achieved"]["speed_bandwidth_hz"] == pytest.approx(15.0, rel=0.02)
    at = actuators["stiffness_at_flutter"]
    assert at["frequency_hz"] == pytest.approx(cases["ase_spring"]["flutter_frequency_hz"], rel=1e-12)
    assert at["sha"]["phase_deg"] > 0  # the SHA damps the hinge at the flutter frequency
    failure = summary["failure"]
    assert failure["sized_for"] == "declutched"
    assert [(c["mode"], c["short_circuit"]) for c in failure["cases"]] == [
        ("motor-off", False),
        ("motor-off", True),
        ("declutched", False),
    ]
    assert all(c["confirmed"] for c in failure["cases"])
    assert failure["min_damper"] == failure["cases"][2]["min_damper"] > 0


def test_report_html_is_offline_and_shows_every_figure(report_dir):
    page = (report_dir / "index.html").read_text()
    assert "http://" not in page and "https://" not in page
    for number, name in enumerate(sorted(EXPECTED_FIGURES | ACTUATOR_FIGURES | ASE_FIGURES), start=1):
        assert f'src="{name}"' in page and f'href="{name.replace(".png", ".svg")}"' in page
        assert f"<b>Figure {number}.</b>" in page  # numbered, one caption each
    assert "<table>" in page and "flutter speed [m/s]" in page


# --- captions state what their figures draw (issue 13) --------------------------------------


def _caption(page: str, figure: str) -> str:
    start = page.index(f'src="{figure}"')
    caption = page[page.index("<figcaption>", start) : page.index("</figcaption>", start)]
    return html.unescape(re.sub(r"<[^>]+>", "", caption))


def test_the_limits_caption_quotes_the_demand_the_figure_draws(report_dir, baseline):
    """The grey curves are the linear loops' commands: the caption's percentages are their
    peaks over the limits, recomputed here from a new simulation of the same case."""
    page = (report_dir / "index.html").read_text()
    case = json.loads((report_dir / "summary.json").read_text())["freeplay"]["limited_gust"]
    design = baseline.with_values({"freeplay.gap_deg": case["gap_deg"]})
    linear = simulate_freeplay(
        design, case["speed"], gust_amplitude=case["gust_amplitude"], t_end=SHORTER.limits_t_end, saturate=False
    )
    use = np.abs(linear.commands).max(axis=0) / np.array(linear.limits)
    text = _caption(page, "fig_ema_limits.png")
    current, speed = (
        float(x) for x in re.search(r"asks (\d+) % of the current limit and (\d+) % of the speed", text).groups()
    )
    assert (current, speed) == (round(100 * use[0]), round(100 * use[1]))
    assert use[0] == pytest.approx(case["linear_current_use"], rel=1e-12)


def test_the_onset_table_and_gust_captions_state_the_summary(report_dir):
    page = (report_dir / "index.html").read_text()
    freeplay = json.loads((report_dir / "summary.json").read_text())["freeplay"]
    onsets = freeplay["gust_onset"]
    assert onsets[0]["method"] == "eigenvalues" and all(o["method"] == "simulation" for o in onsets[1:])
    for o in onsets[1:]:  # bracketed to the stated resolution
        assert 0 < o["resolution"] <= ONSET_RESOLUTION * o["simulated_speed"] + 1e-12
        assert f"between {o['below_speed']:.2f} and {o['simulated_speed']:.2f}" in html.unescape(page)
    text = _caption(page, "fig_freeplay_gust_by_gap.png")
    for cycle in freeplay["gust_response_cycles"]:
        assert f"{cycle['gap_deg']:g}°: A/δ = {cycle['amplitude_ratio']:.3f}" in text
        assert f"tip ±{1e3 * cycle['z_tip_amplitude_m']:.2f} mm" in text


def test_the_lco_captions_state_the_errors_on_the_dfs_branch(report_dir):
    page = (report_dir / "index.html").read_text()
    freeplay = json.loads((report_dir / "summary.json").read_text())["freeplay"]
    for kind in ("spring", "ema", "sha"):
        entry = freeplay[kind]
        text = _caption(page, f"fig_lco_{kind}.png")
        assert entry["branches"]
        for branch in entry["branches"]:  # each simulated branch with the DF's signed error along it
            if branch["amplitude_error"] is not None:
                assert f"{100 * branch['amplitude_error']:+.1f} % in A/δ" in text
                assert f"{100 * branch['frequency_error']:+.1f} % in frequency" in text
        errors = [abs(b["frequency_error"]) for b in entry["branches"] if b["frequency_error"] is not None]
        assert max(errors) == pytest.approx(entry["max_frequency_error"], rel=1e-12)
        assert entry["lco_onset_speed"] == entry["flutter_branch_onset_speed"] >= entry["lowest_df_cycle_speed"]
    assert freeplay["ema"]["isolated_df_branches"]  # the near-zero-speed DF cycle, explained in its caption
    caption = _caption(page, "fig_lco_ema.png")
    assert "isolated stable cycle" in caption
    # issue 15: the exact method settles it (no orbit at the near-zero-speed DF cycle) and counts the
    # settled cycles that are stable exact orbits
    assert freeplay["ema"]["isolated_exact_orbits"] == 0 and "finds no periodic orbit there" in caption
    ema = freeplay["ema"]  # (issue 31: the counts are the points', tests/report/test_freeplay_captions.py)
    on = ema["settled_on_stable_orbits"]
    orbits = "lies on a stable exact periodic orbit" if on == 1 else "lie on stable exact periodic orbits"
    assert f"Of the {ema['settled_cycles']} settled simulated cycles, {on} {orbits}" in caption


def _numbers(value) -> list[float]:
    """Every number of a JSON value (keys too: a few, such as the tolerance's multiples, are numbers)."""
    if isinstance(value, dict):
        return [x for k, v in value.items() for x in _numbers(k) + _numbers(v)]
    if isinstance(value, list):
        return [x for v in value for x in _numbers(v)]
    if isinstance(value, bool) or value is None:
        return []
    if isinstance(value, int | float):
        return [float(value)]
    try:
        return [float(value)]
    except ValueError:
        return []


# What the findings may say without a summary key: the clearance factor's label and named things.
_LABELS = re.compile(r"1\.15 V_D|p-k|1-cosine|C\(k\)|CS[- ]25\.\d+\S*|MIL-A-8870C|AC 25\.629-1B|[A-Za-z]+\d+[A-Za-z]*")


def test_every_number_in_the_findings_is_in_the_summary(report_dir):
    """Issue 31: each number a finding quotes is a summary.json value at the finding's precision
    (as printed, as a percentage or in millimetres), so the findings cannot drift from the results."""
    page = html.unescape((report_dir / "index.html").read_text())
    summary = json.loads((report_dir / "summary.json").read_text())
    values = np.array(_numbers(summary))
    findings = page[page.index('id="findings"') : page.index('id="limitations"')]
    text = _LABELS.sub(" ", re.sub(r"<[^>]+>", " ", findings))
    tokens = re.findall(r"[-+]?\d+(?:\.\d+)?", text)
    assert len(tokens) > 20
    for token in tokens:
        decimals = len(token.split(".")[1]) if "." in token else 0
        x = abs(float(token))
        close = [
            np.any(np.abs(np.abs(values) * scale - x) <= 0.5 * 10.0**-decimals * (1 + 1e-9)) for scale in (1, 100, 1e3)
        ]
        assert any(close), f"{token} in the findings is in no summary value"
    clearance = summary["clearance"]
    failed = clearance["hinges"]["ema-failed"]
    assert failed["governing_model"] in ("theodorsen", "pk") and not failed["damper"]["passes"]
    assert f"at least {failed['damper']['min_damper']:.1f} N m s/rad" in findings and "NOT enough" in findings
    assert page.index('id="clearance"') < page.index('id="findings"') < page.index('id="limitations"')
    assert "V_D = 65 m/s" in page  # the inputs state the dive speed


def test_the_aerodynamic_model_and_benchmark_sections_hold_what_the_library_computes(report_dir, baseline):
    """Issue 14: both models side by side for each hinge, the benchmarks within 1 % of their
    published flutter speeds, and a finding that says what Theodorsen's model changes."""
    summary = json.loads((report_dir / "summary.json").read_text())
    theodorsen = baseline.with_values({"aero.model": "theodorsen"})
    for kind in ("spring", "ema", "sha", "ema-failed"):
        row = summary["aerodynamics"][kind]
        assert row["quasi_steady"] == flutter_sweep(baseline, actuator=kind).flutter_speed
        assert row["theodorsen"] == flutter_sweep(theodorsen, actuator=kind).flutter_speed
        assert row["pk"] == pytest.approx(row["theodorsen"], rel=0.02)
    benchmarks = summary["benchmarks"]
    assert benchmarks["worst_error"] < 0.01
    for row in benchmarks["strip_wing"].values():
        assert row["pk_lag"] == pytest.approx(row["state_space"], rel=5e-4)
    page = html.unescape((report_dir / "index.html").read_text(encoding="utf-8"))
    assert (
        "Aerodynamic model: the flutter speeds go from the thesis's quasi-steady strips to Theodorsen's" in page
        and "Theodorsen's is the lower for the failed EMA, so the thesis's model is not conservative there" in page
        and "the clearance takes the lower of each hinge's" in page
        and 'id="aerodynamics"' in page
        and 'id="benchmarks"' in page
    )


def test_the_benchmarks_memoised_in_a_process_are_the_same_files(report_dir, literature, tmp_path):
    """The benchmark sections are the same for every design, computed once in a process (a
    comparison's second report, a study's): drawn again from the memo for another design (the
    literature wing), their figures are the baseline report's to the byte (no date, fixed ids)
    and their summary is the report's."""
    from aselin.report.aerodynamics import _benchmark_sweeps, _conner_survey, benchmarks_section

    misses = _benchmark_sweeps.cache_info().misses, _conner_survey.cache_info().misses
    section = benchmarks_section(literature, tmp_path, SHORTER, lambda _message: None)
    assert (_benchmark_sweeps.cache_info().misses, _conner_survey.cache_info().misses) == misses  # from the memo
    figures = sorted(p.name for p in tmp_path.iterdir())
    assert len(figures) == 6 and all(name.startswith("fig_benchmark_") for name in figures)  # 3 PNG, 3 SVG
    for name in figures:
        assert (tmp_path / name).read_bytes() == (report_dir / name).read_bytes(), name
    summary = json.loads((report_dir / "summary.json").read_text())["benchmarks"]
    assert json.loads(json.dumps(dict(section.summary))) == summary


def test_the_loops_for_flutter_section_holds_what_the_library_computes(report_dir, baseline):
    """Issue 16's section: the trade-off's front and the two designs as the library finds them
    (the gains for flutter reach a higher flutter speed than the plain ones at the same
    bandwidths), the allowance's criteria, and the finding that quotes them."""
    import json

    from aselin.analysis.loops import design_loops

    summary = json.loads((report_dir / "summary.json").read_text())["loops_flutter"]
    plain = design_loops(baseline)
    assert summary["plain"]["gains"]["speed_ki"] == plain.gains.speed_ki
    assert summary["for_flutter"]["achieved"]["flutter_speed"] > plain.achieved.flutter_speed
    for key in ("speed_bandwidth_hz", "position_bandwidth_hz"):
        assert summary["for_flutter"]["achieved"][key] == pytest.approx(summary["plain"]["achieved"][key], rel=0.02)
    assert len(summary["tradeoff"]["points"]) == 2  # the shorter report's; 9 in make report
    allowance = summary["allowance"]
    assert allowance["gap_deg"] == allowance["gap_deg_lco"] and "gap_deg_gust" not in allowance
    page = (report_dir / "index.html").read_text()
    assert "Designing the loops for flutter" in page
    assert f"freeplay allowance {allowance['gap_deg']:.3g}°" in page
    assert f"limit cycles exist from {allowance['lco_free_speed']:.1f} m/s" in page


# --- the page in a real browser (issue 31) ---------------------------------------------------


PAGE_SCRIPT = """(() => ({
  images: [...document.images].map(i => ({src: i.getAttribute("src"), loaded: i.complete && i.naturalWidth > 0})),
  links: [...document.querySelectorAll("a[href]")].map(a => a.getAttribute("href")),
  ids: [...document.querySelectorAll("[id]")].map(e => e.id),
  title: document.title,
}))()"""


def test_the_page_in_headless_chromium(report_dir, tmp_path):
    """Issue 31: index.html opened in headless Chromium (Debian's package; .ci/run installs it):
    every image loads (naturalWidth > 0 once the page's load event has fired), every internal
    link resolves (an #anchor to an element of the page, a relative link to a file of the report),
    and the browser logs no console error, exception or failed load. The screenshot of the top
    of the page is written to $ASELIN_BROWSER_SCREENSHOT when set, for a person to look at."""
    import io
    import os
    from pathlib import Path
    from urllib.parse import unquote, urlsplit

    import matplotlib.image

    from .chromium import CHROMIUM, open_page

    if CHROMIUM is None:
        if os.environ.get("CI"):
            pytest.fail("no chromium in CI: .ci/run installs Debian's chromium package")
        pytest.skip("no chromium on PATH (apt-get install chromium)")
    visit = open_page(report_dir / "index.html", PAGE_SCRIPT)
    page = visit.value
    assert visit.errors == ()
    assert page["title"] == "aselin report: baseline"
    figures = {p.name for p in report_dir.glob("*.png")}
    assert {i["src"] for i in page["images"]} == figures  # every figure on the page, each once
    assert [i["src"] for i in page["images"] if not i["loaded"]] == []
    ids = set(page["ids"])
    assert len(page["ids"]) == len(ids)  # no id twice: an anchor names one place
    anchors = [h for h in page["links"] if h.startswith("#")]
    files = [h for h in page["links"] if not h.startswith("#")]
    assert {"#clearance", "#aerodynamics", "#freeplay"} <= set(anchors)  # the findings' links, among others
    assert [h for h in anchors if h[1:] not in ids] == []
    assert all(urlsplit(h).scheme == "" and not h.startswith("/") for h in files)  # relative, offline
    assert [h for h in files if not (report_dir / unquote(urlsplit(h).path)).is_file()] == []
    assert "summary.json" in files
    shot = matplotlib.image.imread(io.BytesIO(visit.screenshot), format="png")
    assert shot.shape[:2] == (1600, 1200) and shot[..., :3].std() > 0.05  # drawn, not a blank page
    target = os.environ.get("ASELIN_BROWSER_SCREENSHOT")
    (Path(target) if target else tmp_path / "index.png").write_bytes(visit.screenshot)
