"""The report's page and its computed captions, without computing a report."""

from __future__ import annotations

import numpy as np

from aselin.analysis.actuators import RootLocus, StiffnessResult
from aselin.report.actuators import drive_train_text, power_of_ten, stiffer_text
from aselin.report.freeplay import listed_text
from aselin.report.page import FigureEntry, ReportSection, Row, Table, render_report_page


def test_page_escapes_every_text_and_numbers_figures_across_sections():
    hostile = "<script>alert('x')</script> & co"
    sections = [
        ReportSection(hostile, hostile, (FigureEntry("fig_a.png", hostile),), (Table((Row((hostile,)),), hostile),)),
        ReportSection("second", "plain", (FigureEntry("fig_b.png", "b"), FigureEntry("fig_c.png", "c"))),
    ]
    page = render_report_page(hostile, hostile, sections)
    assert "<script>" not in page
    assert (
        page.count("&lt;script&gt;") == 9
    )  # title, h1, source, section title and text, caption, cell, alt, figcaption
    assert [s for s in ('id="fig1"', 'id="fig2"', 'id="fig3"') if s in page] == ['id="fig1"', 'id="fig2"', 'id="fig3"']
    assert '<a href="fig_c.svg"><img src="fig_c.png"' in page


def test_a_short_row_spans_the_rest_of_its_table():
    table = Table((Row(("gain", "5")), Row(("figure", "target", "NLP", "measured"), header=True)), "gains")
    page = render_report_page("d", "d.toml", [ReportSection("s", "t", tables=(table,))])
    assert "<tr><td>gain</td><td colspan=3>5</td></tr>" in page
    assert "<tr><th>figure</th><th>target</th><th>NLP</th><th>measured</th></tr>" in page
    assert "<caption>gains</caption>" in page


def test_stiffer_bands_are_read_off_the_curves():
    f = np.array([0.1, 1.0, 10.0, 100.0])
    both = StiffnessResult(f, ("ema", "sha"), np.array([[5.0, 1.0, 1.0, 5.0], [2.0, 2.0, 2.0, 2.0]]))
    assert stiffer_text(both) == "The EMA is stiffer below 1 Hz and above 100 Hz, the SHA elsewhere"
    never = StiffnessResult(f, ("ema", "sha"), np.array([[1.0] * 4, [2.0] * 4]))
    assert stiffer_text(never) == "The SHA is stiffer at every frequency shown"
    always = StiffnessResult(f, ("ema", "sha"), np.array([[3.0] * 4, [2.0] * 4]))
    assert stiffer_text(always) == "The EMA is stiffer at every frequency shown, the SHA elsewhere"


def test_drive_train_frequencies_are_the_lightest_zero_and_pole():
    w_zero, w_pole = 2 * np.pi * 35.0, 2 * np.pi * 57.0
    light = lambda w: -0.02 * w + 1j * w * np.sqrt(1 - 0.02**2)  # noqa: E731
    locus = RootLocus(
        "speed",
        np.ones(1),
        np.zeros((1, 1)),
        open_poles=np.array([-10.0, light(w_pole), np.conj(light(w_pole)), -5.0 + 50j]),
        zeros=np.array([light(w_zero), np.conj(light(w_zero)), -100.0]),
        design_poles=np.zeros(1),
    )
    assert drive_train_text(locus).startswith("; the notch near 35 Hz and the peak near 57 Hz")
    rigid = RootLocus("speed", np.ones(1), np.zeros((1, 1)), np.array([-1.0]), np.array([-2.0]), np.zeros(1))
    assert drive_train_text(rigid) == ""


def test_numbers_written_as_engineers_write_them():
    assert power_of_ten(1e4) == "10⁴"
    assert power_of_ten(1e-3) == "10⁻³"
    assert power_of_ten(2.5e3) == "2500"
    assert listed_text((2.0, 4.0, 8.0, 16.0)) == "2, 4, 8 and 16"
    assert listed_text((1.2,)) == "1.2"
