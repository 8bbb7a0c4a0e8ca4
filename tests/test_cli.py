"""The command line and the report, end to end."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from aselin import flutter_sweep
from aselin.cli import main
from aselin.report import write_report

from .conftest import DATA, DESIGNS

SCRIPT = Path(sys.executable).with_name("aselin")


def _json(capsys, argv):
    assert main(argv) == 0
    out, _ = capsys.readouterr()
    return json.loads(out)


def test_flutter_json_is_the_library_result(capsys, literature):
    out = _json(capsys, ["flutter", str(DESIGNS / "literature.toml"), "--json"])
    assert out == json.loads(json.dumps(flutter_sweep(literature).to_json()))
    assert out["flutter_speed"] == pytest.approx(74.8107, abs=1e-4)


def test_flutter_set_overrides_a_design_key(capsys):
    out = _json(
        capsys,
        ["flutter", str(DESIGNS / "literature.toml"), "--json", "--set", "control_surface.stiffness_per_span=1e3"],
    )
    assert out["flutter_speed"] == pytest.approx(37.4245, abs=1e-4)
    assert out["crossings"][0] == {
        "speed": out["flutter_speed"],
        "frequency_hz": out["flutter_frequency_hz"],
        "mode": 0,
        "kind": "onset",
    }


def test_flutter_sweep_flags(capsys):
    out = _json(
        capsys, ["flutter", str(DESIGNS / "binary.toml"), "--json", "--v-min", "10", "--v-max", "60", "--n", "50"]
    )
    assert out == {
        "flutter_speed": None,
        "flutter_frequency_hz": None,
        "crossings": [],
        "divergence_speed": None,
        "reversal_speed": None,
        "unstable_at_v_min": False,
    }


def test_flutter_sweep_flags_are_validated(capsys):
    assert main(["flutter", str(DESIGNS / "binary.toml"), "--v-min", "90", "--v-max", "60"]) == 2
    _, err = capsys.readouterr()
    assert "sweep.v_min: got 90.0, expected less than v_max = 60.0" in err


def test_flutter_table(capsys):
    assert main(["flutter", str(DESIGNS / "literature.toml")]) == 0
    out, _ = capsys.readouterr()
    assert "flutter speed      74.81 m/s  at 5.621 Hz" in out
    assert "divergence speed   169.91 m/s" in out
    assert "reversal speed     137.04 m/s" in out
    assert "1 (torsion)" in out and "onset" in out


def test_bad_set_value_exits_2(capsys):
    assert main(["flutter", str(DESIGNS / "literature.toml"), "--set", "wing.GJ=-5"]) == 2
    _, err = capsys.readouterr()
    assert err.count("\n") == 1
    assert "literature.toml" in err and "wing.GJ: got -5.0, expected a number in [1, 1e+12] [N m^2]" in err


def test_console_script_bad_design_has_no_traceback():
    proc = subprocess.run(
        [str(SCRIPT), "flutter", str(DATA / "invalid_hinge_ahead_of_elastic_axis.toml")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert proc.stderr.strip().splitlines() == [
        f"aselin: {DATA / 'invalid_hinge_ahead_of_elastic_axis.toml'}: control_surface.hinge: got 0.4, "
        "expected a hinge aft of the elastic axis (wing.elastic_axis = 0.48)"
    ]


def test_console_script_json(tmp_path):
    proc = subprocess.run(
        [str(SCRIPT), "flutter", str(DESIGNS / "binary.toml"), "--json"], capture_output=True, text=True, check=True
    )
    out = json.loads(proc.stdout)
    assert out["flutter_speed"] == pytest.approx(82.8545, abs=1e-4)
    assert out["divergence_speed"] == pytest.approx(173.5711, abs=1e-4)


ACTUATOR_FIGURES = {
    "fig_3_5_speed_root_locus.png",
    "fig_3_6_speed_bode.png",
    "fig_3_7_position_root_locus_high.png",
    "fig_3_8_position_root_locus_low.png",
    "fig_3_6_position_bode.png",
    "fig_3_14_ema_compliance.png",
    "fig_3_15_ema_stiffness.png",
    "fig_3_16_ema_torque_step.png",
    "fig_3_17_ema_command_step.png",
    "fig_3_19_ema_stiffness_mechanical_mode.png",
    "fig_3_20_ema_torque_step_mechanical_mode.png",
    "fig_3_21_ema_command_step_mechanical_mode.png",
    "fig_3_31_sha_stiffness.png",
    "fig_3_32_ema_vs_sha_stiffness.png",
    "fig_3_33_ema_vs_sha_freeplay.png",
    "fig_3_27_ema_compliance_freeplay.png",
    "fig_3_26_sine_fft.png",
}

DESIGN_FIGURES = {"fig_4_6_real_part.png", "fig_4_7_root_locus.png", "fig_4_8_damping.png", "fig_4_9_frequency.png"}

ASE_FIGURES = {
    "fig_lco_spring.png",
    "fig_lco_ema.png",
    "fig_lco_sha.png",
    "fig_4_21_freeplay_gust_responses.png",
    "fig_4_35_freeplay_fft_z.png",
    "fig_4_25_4_34_freeplay_gust_by_speed.png",
    "fig_4_37_freeplay_fft_beta_by_speed.png",
    "fig_ema_limits.png",
    "fig_4_47_damper_flutter_speed.png",
    "fig_4_50_failure_gust_beta.png",
    "fig_4_52_failure_fft.png",
    "fig_4_38_damping_by_actuator.png",
    "fig_4_39_frequency_by_actuator.png",
    "fig_4_12_gust_responses.png",
    "fig_4_16_fft_z.png",
    "fig_4_35_4_43_gust_by_actuator.png",
    "fig_2_6_2_8_literature_gust.png",  # the literature model needs the baseline's [gust]
    "fig_2_9_literature_gust_flutter.png",
}

EXPECTED_FIGURES = {
    "fig_2_3_vg_low.png",
    "fig_2_4_vg_medium.png",
    "fig_2_5_vg_high.png",
    "fig_B_0_4_binary_no_aero_damping.png",
    "fig_B_0_5_binary_quasi_steady.png",
    "fig_B_0_6_binary_unsteady.png",
    *DESIGN_FIGURES,
}


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory, baseline):
    out = tmp_path_factory.mktemp("report") / "baseline"
    write_report(baseline, out)
    return out


def test_report_contents(report_dir):
    files = {p.name for p in report_dir.iterdir()}
    figures = EXPECTED_FIGURES | ACTUATOR_FIGURES | ASE_FIGURES
    svg = {name.replace(".png", ".svg") for name in figures}  # every figure also as SVG
    assert files == figures | svg | {"index.html", "summary.json", ".aselin-report"}
    assert all((report_dir / name).read_text()[:200].lstrip().startswith("<?xml") for name in svg)
    for name in EXPECTED_FIGURES:
        assert (report_dir / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = json.loads((report_dir / "summary.json").read_text())
    cases = summary["cases"]
    assert cases["literature_low"]["flutter_speed"] == pytest.approx(37.4245, abs=1e-4)
    assert cases["literature_high"]["flutter_speed"] == pytest.approx(82.2195, abs=1e-4)
    assert cases["binary_unsteady"]["divergence_speed"] == pytest.approx(173.5711, abs=1e-4)
    assert cases["design"]["reversal_speed"] == pytest.approx(137.044, abs=1e-3)
    assert cases["design"] == {**cases["ase_ema"], "title": cases["design"]["title"]}
    assert cases["ase_spring"]["flutter_speed"] == pytest.approx(82.2195, abs=1e-4)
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


def test_report_is_reproducible(report_dir, baseline, tmp_path):
    again = write_report(baseline, tmp_path / "again")
    assert (again / "summary.json").read_text() == (report_dir / "summary.json").read_text()
    for svg in report_dir.glob("*.svg"):  # no date, fixed ids: the vector figures are byte-identical
        assert (again / svg.name).read_bytes() == svg.read_bytes(), svg.name


def test_failed_report_leaves_the_previous_one(tmp_path, literature, monkeypatch):
    out = write_report(literature, tmp_path / "rep")
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def broken(*_args, **_kwargs):
        raise RuntimeError("plotting failed")

    monkeypatch.setattr("aselin.report.plot_vf_vg", broken)
    with pytest.raises(RuntimeError, match="plotting failed"):
        write_report(literature, out)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]  # no temporary left behind


def test_report_command(tmp_path, capsys):
    assert main(["report", str(DESIGNS / "binary.toml"), "--out", str(tmp_path / "bin")]) == 0
    _, err = capsys.readouterr()
    assert "sweep: binary model" in err  # progress on the terminal
    summary = json.loads((tmp_path / "bin" / "summary.json").read_text())
    assert "literature_low" not in summary["cases"]  # no control surface to stiffen
    assert summary["cases"]["design"]["flutter_speed"] == pytest.approx(82.8545, abs=1e-4)


def test_compare_report(tmp_path, literature):
    from aselin.compare import write_comparison

    stiff = literature.with_values({"control_surface.stiffness_per_span": 1e5})
    out = write_comparison(literature, stiff, tmp_path / "cmp")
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
    assert design["a"] == pytest.approx(74.81, abs=0.01) and design["b"] == pytest.approx(82.22, abs=0.01)
    assert "cases.literature_low.flutter_speed" not in rows  # the literature cases are the same
    page = (out / "index.html").read_text()
    assert "http" not in page and 'href="A_literature/index.html"' in page
    assert "cases.design.flutter_speed" in page and "+7.409 (+9.9 %)" in page


def test_report_command_needs_one_design_or_a_pair(tmp_path, capsys):
    lit = str(DESIGNS / "literature.toml")
    assert main(["report", "--out", str(tmp_path / "r")]) == 2
    assert main(["report", lit, "--compare", lit, lit, "--out", str(tmp_path / "r")]) == 2
    assert "either DESIGN or --compare A B" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()
