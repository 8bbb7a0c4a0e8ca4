"""The report's pages: frozen sections of figures and tables, rendered to HTML by Jinja2.

Every text a section holds is plain text; the templates escape it, so a design name or a caption
cannot break the page.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import jinja2
import matplotlib.pyplot as plt
from matplotlib.figure import Figure

from aselin import __version__
from aselin.report.traceability import Traceability

__all__ = [
    "FigureEntry",
    "Finding",
    "ReportSection",
    "Row",
    "Table",
    "render_comparison_page",
    "render_report_page",
    "save_figure",
]


@dataclass(frozen=True)
class FigureEntry:
    """A figure of the report: its PNG (the SVG twin has the same stem) and its caption."""

    file: str
    caption: str

    @property
    def svg(self) -> str:
        return Path(self.file).with_suffix(".svg").name


@dataclass(frozen=True)
class Row:
    """A table row of plain-text cells; a row shorter than the table spans its last cell."""

    cells: tuple[str, ...]
    header: bool = False


@dataclass(frozen=True)
class Table:
    rows: tuple[Row, ...]
    caption: str | None = None
    prose: bool = False  # cells of sentences, set flush left (a table of numbers aligns them right)

    @property
    def width(self) -> int:
        return max(len(r.cells) for r in self.rows)


@dataclass(frozen=True)
class Finding:
    """A headline result and the anchor of the section that shows it."""

    text: str
    anchor: str


@dataclass(frozen=True)
class ReportSection:
    """One section of the report: what it says, shows and adds to ``summary.json``; its
    ``anchor`` is the page's id for links to it, ``findings`` a list of linked results."""

    title: str
    text: str
    figures: tuple[FigureEntry, ...] = ()
    tables: tuple[Table, ...] = ()
    summary: Mapping[str, object] = field(default_factory=dict)
    anchor: str = ""
    findings: tuple[Finding, ...] = ()


PNG_DPI = 110  # [dots per inch] of the report's PNG figures


def save_figure(fig: Figure, out: Path, file: str, caption: str) -> FigureEntry:
    """Save ``fig`` as ``file`` (PNG) and as its SVG twin in ``out``, close it, and return its entry.
    Both files are reproducible: no date in their metadata, fixed SVG ids.

    The figure is laid out once, at the PNG's resolution, and both files are drawn with that
    layout. Matplotlib's ``savefig`` would draw a figure that has a layout engine (even the inert
    "none") twice for each file, once without rendering to lay it out: laid out here, the 53
    figures of the baseline's report take 23-25 s of CPU to save instead of 31-34 s, the same to
    the byte. (The rc settings keep the layout engine off once it is, whatever a matplotlibrc says.)"""
    rc = {"svg.hashsalt": "aselin", "svg.fonttype": "path", "figure.constrained_layout.use": False}
    with plt.rc_context({**rc, "figure.autolayout": False}):
        fig.set_dpi(PNG_DPI)
        engine = fig.get_layout_engine()
        if engine is not None:
            engine.execute(fig)
            fig.set_layout_engine(None)
        fig.savefig(out / file, dpi=PNG_DPI)
        fig.savefig((out / file).with_suffix(".svg"), metadata={"Date": None})
    plt.close(fig)
    return FigureEntry(file, caption)


CSS = """
body { font-family: sans-serif; max-width: 980px; margin: 2em auto; color: #222; line-height: 1.45; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: .92em; color: #444; } .files { white-space: nowrap; }
table { border-collapse: collapse; margin: 1em 0; font-size: .92em; }
th, td { border: 1px solid #bbb; padding: .3em .6em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
table.prose th, table.prose td { text-align: left; vertical-align: top; }
"""

_MACROS = """
{%- macro table(t) -%}
<table{% if t.prose %} class="prose"{% endif %}>
{% if t.caption %}<caption>{{ t.caption }}</caption>
{% endif -%}
{% for row in t.rows %}<tr>
{%- for cell in row.cells -%}
{%- set tag = "th" if row.header else "td" -%}
{%- set span = t.width - row.cells|length + 1 if loop.last else 1 -%}
<{{ tag }}{% if span > 1 %} colspan={{ span }}{% endif %}>{{ cell }}</{{ tag }}>
{%- endfor -%}
</tr>
{% endfor -%}
</table>
{%- endmacro -%}
{%- macro figure(number, f) -%}
<figure id="fig{{ number }}"><a href="{{ f.svg }}"><img src="{{ f.file }}" alt="{{ f.caption }}"></a>
{{- "" }}<figcaption><b>Figure {{ number }}.</b> {{ f.caption }} <span class="files">[<a href="{{ f.file }}">PNG</a>
{{- "" }} · <a href="{{ f.svg }}">SVG</a>]</span></figcaption></figure>
{%- endmacro -%}
{%- macro render_sections(all) -%}
{%- set number = namespace(n=0) -%}
{%- for s in all %}
<h2{% if s.anchor %} id="{{ s.anchor }}"{% endif %}>{{ s.title }}</h2>
<p>{{ s.text }}</p>
{%- if s.findings %}
<ul>
{%- for f in s.findings %}
<li>{{ f.text }} <a href="#{{ f.anchor }}">(see)</a></li>
{%- endfor %}
</ul>
{%- endif -%}
{%- for t in s.tables %}
{{ table(t) }}
{%- endfor -%}
{%- for f in s.figures %}{% set number.n = number.n + 1 %}
{{ figure(number.n, f) }}
{%- endfor -%}
{%- endfor -%}
{%- endmacro -%}
"""

REPORT_PAGE = (
    _MACROS
    + """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>aselin report: {{ name }}</title>
<style>{{ css }}</style></head><body>
<h1>aselin report: {{ name }}</h1>
<p>Design file <code>{{ source }}</code>
{%- if trace and trace.design_sha256 %} (SHA-256 <code>{{ trace.design_sha256 }}</code>){% endif -%}
; aselin {{ version }}
{%- if trace and trace.git_commit %}; git commit <code>{{ trace.git_commit }}</code>{% endif %}
{%- if trace and trace.command %}; command <code>{{ trace.command }}</code>{% endif %}
{%- if trace and trace.date %}; date {{ trace.date }}{% endif %}. SI units; speeds in m/s, frequencies in Hz, \
damping as the ratio ζ = −Re λ/|λ|. Numbers are also in <a href="summary.json">summary.json</a>.</p>
{{- render_sections(sections) }}
</body></html>"""
)

COMPARE_PAGE = (
    _MACROS
    + """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>aselin comparison: {{ names[0] }} against {{ names[1] }}</title>
<style>{{ css }}</style></head><body>
<h1>aselin comparison: {{ names[0] }} against {{ names[1] }}</h1>
<p>A: <a href="{{ names[0] }}/index.html">{{ names[0] }}</a> (<code>{{ sources[0] }}</code>); B: \
<a href="{{ names[1] }}/index.html">{{ names[1] }}</a> (<code>{{ sources[1] }}</code>); aselin {{ version }}. \
{{ rows|length }} headline numbers differ; all are in <a href="summary.json">summary.json</a>.</p>
{{- render_sections([section]) }}
<h2>Differences</h2>
<table>
<caption>Every headline number that differs (from the two summary.json; B − A)</caption>
<tr><th>quantity</th><th>A</th><th>B</th><th>B − A</th></tr>
{% for r in rows -%}
<tr><td><code>{{ r.quantity }}</code></td><td>{{ r.a }}</td><td>{{ r.b }}</td><td>{{ r.change }}</td></tr>
{% endfor -%}
</table>
</body></html>"""
)

_ENV = jinja2.Environment(autoescape=True, undefined=jinja2.StrictUndefined, keep_trailing_newline=False)


def render_report_page(
    name: str, source: str, sections: Sequence[ReportSection], trace: Traceability | None = None
) -> str:
    """``index.html`` of one report; ``trace`` (the design file's SHA-256, the git commit, the
    command and the date) goes in its header, each item only where the report has it."""
    template = _ENV.from_string(REPORT_PAGE)
    return template.render(name=name, source=source, version=__version__, css=CSS, sections=sections, trace=trace)


def render_comparison_page(
    names: tuple[str, str], sources: tuple[str, str], section: ReportSection, rows: Sequence[Mapping[str, str]]
) -> str:
    """``index.html`` of a comparison: the overlaid figures and the table of differences (``rows``:
    quantity, a, b, change, as text)."""
    template = _ENV.from_string(COMPARE_PAGE)
    return template.render(names=names, sources=sources, version=__version__, css=CSS, section=section, rows=rows)
