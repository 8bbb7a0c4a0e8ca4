"""Reports as files: reproducible and atomic when they fail (binary design), and compared
(literature design against a stiffer hinge)."""

from __future__ import annotations

import dataclasses
import json
import shutil

import pytest

from aselin.report import ReportSettings, write_report
from aselin.report.compare import write_comparison

# One report for the whole module: xdist keeps these tests on one worker.
pytestmark = pytest.mark.xdist_group("report_files")
# These tests are about files, not about the freeplay figures' physics (tests/report/test_report.py reads
# the full baseline report): shorter simulations for the DF check and the gust onsets.
LIGHT = ReportSettings(validation_t_end=8.0, onset_scan=4, onset_t_end=8.0, freeplay_speeds_t_end=10.0)


@pytest.fixture(scope="module")
def binary_report(tmp_path_factory, binary):
    return write_report(binary, tmp_path_factory.mktemp("binary") / "binary", settings=LIGHT)


@pytest.fixture(scope="module")
def comparison(tmp_path_factory, literature):
    """Seed Table 2.2's medium control stiffness (the literature design) against the high one."""
    stiff = literature.with_values({"control_surface.stiffness_per_span": 1e5})
    return write_comparison(literature, stiff, tmp_path_factory.mktemp("compare") / "cmp", settings=LIGHT)


def test_report_is_reproducible(binary_report, comparison, binary, tmp_path):
    """The binary design's report rendered again in another process state (after the comparison,
    its benchmarks memoised): the same summary.json and byte-identical SVGs (no date, fixed ids)."""
    again = write_report(binary, tmp_path / "again", settings=LIGHT)
    assert (again / "summary.json").read_text() == (binary_report / "summary.json").read_text()
    svgs = sorted(binary_report.glob("*.svg"))
    assert svgs
    for svg in svgs:
        assert (again / svg.name).read_bytes() == svg.read_bytes(), svg.name


def test_failed_report_leaves_the_previous_one(binary_report, binary, tmp_path, monkeypatch):
    out = tmp_path / "rep"
    shutil.copytree(binary_report, out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def broken(*_args, **_kwargs):
        raise RuntimeError("plotting failed")

    monkeypatch.setattr("aselin.report.literature.plot_vf_vg", broken)
    with pytest.raises(RuntimeError, match="plotting failed"):
        write_report(binary, out, settings=LIGHT)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]  # no temporary left behind


def test_compare_report(comparison):
    out = comparison
    assert {p.name for p in out.iterdir()} >= {
        "A_literature",
        "B_literature",
        "index.html",
        "summary.json",
        "fig_compare_vg.png",
        "fig_compare_vg.svg",
        "fig_compare_lco.png",
    }
    for sub in ("A_literature", "B_literature"):  # each design's full report
        assert (out / sub / "index.html").exists() and (out / sub / "summary.json").exists()
    rows = {r["quantity"]: r for r in json.loads((out / "summary.json").read_text())["differences"]}
    design = rows["cases.design.flutter_speed"]  # seed Table 2.2: medium against high stiffness
    assert design["a"] == pytest.approx(74.81, abs=0.01) and design["b"] == pytest.approx(82.22, abs=0.01)  # REGRESSION
    assert "cases.literature_low.flutter_speed" not in rows  # the literature cases are the same
    page = (out / "index.html").read_text()
    assert "http" not in page and 'href="A_literature/index.html"' in page
    assert "cases.design.flutter_speed" in page and "+7.409 (+9.9 %)" in page


def test_compare_folders_are_never_the_reports_own_names(binary):
    from aselin.report.compare import report_folders as _folders

    def named(name: str):
        return dataclasses.replace(binary, name=name)

    assert _folders(named(".."), named("b")) == ("A_..", "B_b")
    assert _folders(named("index.html"), named("b")) == ("A_index.html", "B_b")
    assert _folders(named("a"), named("b")) == ("a", "b")
