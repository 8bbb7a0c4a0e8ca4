"""Bad input, extreme input and interruptions: exit 0 or 2, one line, nothing lost (issue 11).

The Hypothesis strategies generate design overrides (every numeric key of every section, with
values inside, at the edges of and outside their ranges, and values of the wrong type) and flag
values, and run the command line on them in-process (``aselin.cli.main``, so that an escaping
exception fails the test with its traceback) and, for a few, as the installed console script.
The outcome must be exit 0 with an answer the model supports, or exit 2 with one line on
stderr; nothing may be written but the named outputs. ``ASELIN_FUZZ_EXAMPLES=2000`` runs many
more examples than the 60 per strategy of ``make test``.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import signal
import subprocess
import sys
import time
import typing
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aselin.cli import main
from aselin.design import SECTIONS, section_type
from aselin.errors import Bound

from ..conftest import DESIGNS

SCRIPT = Path(sys.executable).with_name("aselin")
EXAMPLES = int(os.environ.get("ASELIN_FUZZ_EXAMPLES", "60"))  # per strategy and run
LITERATURE = str(DESIGNS / "literature.toml")
BASELINE = str(DESIGNS / "baseline.toml")
BINARY = str(DESIGNS / "binary.toml")
# The baseline with its EMA's gains given: the EMA's physical keys and its gains vary on it
# without a CasADi loop design per example (its targets' keys still vary on the baseline).
GIVEN_GAINS = str(DESIGNS / "baseline_gains.toml")


def _numeric_fields() -> list[tuple[str, str, Bound | None]]:
    """(section, dotted key, its Bound when the check is one) of every number a design holds."""
    out = []

    def walk(cls: type, prefix: str, section: str) -> None:
        hints = typing.get_type_hints(cls)
        for f in dataclasses.fields(cls):
            sub = section_type(hints[f.name])
            if sub is not None:
                walk(sub, f"{prefix}.{f.name}", section)
                continue
            kinds = typing.get_args(hints[f.name]) or (hints[f.name],)
            if float in kinds or int in kinds:
                check = f.metadata.get("check")
                bound = getattr(check, "__self__", None)
                out.append((section, f"{prefix}.{f.name}", bound if isinstance(bound, Bound) else None))

    for section, (cls, _) in SECTIONS.items():
        walk(cls, section, section)
    return out


FIELDS = _numeric_fields()
# What each section's keys are exercised by: (design file, extra arguments of `aselin flutter`).
COMMAND = {
    "ema": (BASELINE, ["--actuator", "ema"]),
    "sha": (BASELINE, ["--actuator", "sha"]),
    "failure": (BASELINE, ["--actuator", "ema-failed"]),
    "hinge": (BASELINE, []),
}
ODD = [0, -1, 1e-300, 1e-30, 1e-9, 1e9, 1e30, 1e300, math.inf, -math.inf, math.nan, 3, 2**63]


def _toml(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    return repr(value)


@st.composite
def overrides(draw) -> tuple[str, str, object]:
    """(section, key, value): inside its range (log-uniform over it), at or past its edges, or
    of the wrong type."""
    section, key, bound = draw(st.sampled_from(FIELDS))
    choices = [st.sampled_from(ODD), st.floats(allow_nan=True, allow_infinity=True), st.booleans(), st.text(max_size=4)]
    if bound is not None and bound.low is not None and bound.high is not None:
        low = max(bound.low, 1e-12 * bound.high) if bound.low >= 0 else bound.low
        edges = [bound.low, bound.high, bound.high * (1 + 1e-9), low]
        choices.append(st.sampled_from(edges))
        if low > 0:
            choices.append(st.floats(math.log10(low), math.log10(bound.high)).map(lambda e: 10.0**e))
        else:
            choices.append(st.floats(low, bound.high))
    return section, key, draw(st.one_of(choices))


def _run(argv: list[str], capsys) -> tuple[int, str, str]:
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def _assert_clean_outcome(code: int, err: str) -> None:
    assert code in (0, 2), err
    if code == 2:
        assert err.count("\n") == 1 and err.startswith("aselin"), err
        assert "Traceback" not in err


# Besides the flutter sweep, the analyses a design key reaches (the EMA's keys only through the
# flutter sweep: each new EMA costs a loop design).
ANALYSES = {
    "flutter": [],
    "lco": ["--set", "freeplay.gap_deg=0.3", "--speeds", "20,40,60"],
    "simulate": ["--speed", "50", "--t-end", "1", "--gust-amplitude", "5", "--gust-length", "10"],
    "nonlinear": [
        "--speed",
        "50",
        "--t-end",
        "1",
        "--nonlinear",
        "--beta0-deg",
        "0.5",
        "--set",
        "freeplay.gap_deg=0.3",
    ],
}


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(overrides(), st.sampled_from(sorted(ANALYSES)))
def test_any_design_override_gives_an_answer_or_one_line(capsys, override, analysis):
    section, key, value = override
    design, extra = COMMAND.get(section, (LITERATURE, []))
    if section == "ema" and not key.startswith("ema.targets."):
        design = GIVEN_GAINS
    if key.startswith("ema") or section == "failure":
        analysis = "flutter"
    command = "simulate" if analysis == "nonlinear" else analysis
    argv = [command, design, "--json", *ANALYSES[analysis], "--set", f"{key}={_toml(value)}"]
    if command == "flutter":
        argv += extra
    elif section in {"sha", "hinge"}:
        argv += ["--actuator", "sha"] if section == "sha" else []
    before = sorted(DESIGNS.iterdir())
    code, out, err = _run(argv, capsys)
    _assert_clean_outcome(code, err)
    assert sorted(DESIGNS.iterdir()) == before
    if code != 0:
        return
    result = json.loads(out)
    if command == "flutter":
        for name in ("flutter_speed", "divergence_speed", "reversal_speed"):
            assert result[name] is None or (math.isfinite(result[name]) and result[name] >= 0)
        assert isinstance(result["unstable_at_v_min"], bool)
        onsets = [c["speed"] for c in result["crossings"] if c["kind"] == "onset"]
        if result["flutter_speed"] is not None and not result["unstable_at_v_min"]:
            assert result["flutter_speed"] == min(onsets)
    elif command == "lco":
        for p in result["points"]:
            assert p["linearly_unstable"] or (math.isfinite(p["amplitude_ratio"]) and p["amplitude_ratio"] > 1)
    else:
        assert all(math.isfinite(x) for x in result["z_tip"] + result["beta"])


FLAG_VALUES = st.one_of(
    st.sampled_from(["nan", "inf", "-inf", "0", "-0", "-10", "1e6", "1e-300", "", " ", "abc", "1,2", "3e2", "340"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**7), 10**7).map(str),
)


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    st.sampled_from(
        [
            ("simulate", LITERATURE, ["--speed"], ["--gust-amplitude", "5", "--gust-length", "10"]),
            ("simulate", LITERATURE, ["--t-end"], ["--speed", "60", "--gust-amplitude", "5", "--gust-length", "10"]),
            ("simulate", BASELINE, ["--gust-length"], ["--speed", "60"]),
            ("simulate", BASELINE, ["--gust-amplitude"], ["--speed", "60", "--t-end", "2"]),
            (
                "simulate",
                LITERATURE,
                ["--beta0-deg"],
                ["--speed", "60", "--nonlinear", "--t-end", "1", *("--set", "freeplay.gap_deg=0.3")],
            ),
            (
                "simulate",
                LITERATURE,
                ["--speed"],
                ["--nonlinear", "--t-end", "1", "--set", "freeplay.gap_deg=0.3", "--beta0-deg", "0.5"],
            ),
            ("lco", LITERATURE, ["--speeds"], ["--set", "freeplay.gap_deg=0.3"]),
            ("flutter", BINARY, ["--v-min"], []),
            ("flutter", BINARY, ["--v-max"], []),
            ("flutter", BINARY, ["--n"], []),
        ]
    ),
    FLAG_VALUES,
)
def test_any_flag_value_gives_an_answer_or_one_line(capsys, tmp_path, monkeypatch, case, value):
    command, design, flag, rest = case
    monkeypatch.chdir(tmp_path)
    code, _, err = _run([command, design, *rest, f"{flag[0]}={value}"], capsys)
    _assert_clean_outcome(code, err)
    assert list(tmp_path.iterdir()) == []  # no output was named: nothing written


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["simulate", BASELINE, "--speed", "1e6"], "--speed: got '1e6', expected a number in [0, 340]"),
        (["simulate", BASELINE, "--speed=-10"], "--speed: got '-10'"),
        (["simulate", BASELINE, "--speed", "70", "--t-end", "0"], "--t-end: got '0', expected a positive number"),
        (["simulate", BASELINE, "--speed", "70", "--t-end=-5"], "--t-end: got '-5'"),
        (["simulate", BASELINE, "--speed", "70", "--t-end", "1e6"], "<= 3600"),
        (["simulate", BASELINE, "--speed", "70", "--gust-length", "0"], "--gust-length: got '0'"),
        (["simulate", BASELINE, "--speed", "0"], "--speed: got 0.0, expected a positive airspeed"),
        (["simulate", BASELINE, "--speed", "60", "--nonlinear", "--beta0-deg", "nan"], "--beta0-deg: got 'nan'"),
        (["lco", BASELINE, "--speeds", ""], "--speeds: got '', expected comma-separated airspeeds"),
        (["lco", BASELINE, "--speeds=-10,20"], "--speeds: got -10, expected each a positive number"),
        (["lco", BASELINE, "--speeds", ",".join(["50"] * 2001)], "expected 1 to 2,000 airspeeds"),
        (["flutter", BINARY, "--n", "10000000"], "--n: got '10000000', expected an integer from 3 to 20,000"),
        (["flutter", BINARY, "--set", "sweep.n=10000000"], "sweep.n: got 10000000, expected an integer from 3"),
        (["flutter", BINARY, "--set", "sweep.v_max=1e6"], "sweep.v_max: got 1000000.0, expected a positive number"),
        (["flutter", BASELINE, "--set", "freeplay.gap_deg=1e6"], "freeplay.gap_deg: got 1000000.0"),
        (["flutter", BASELINE, "--set", "failure.damper=1e12"], "failure.damper: got 1000000000000.0"),
        (["flutter", "/dev/zero"], "cannot read the design file (not a regular file)"),
        (["flutter", str(DESIGNS)], "cannot read the design file (a directory)"),
        (["flutter", BINARY, "--set", "wing.EI=nan"], "wing.EI: got nan (float), expected a finite number"),
    ],
)
def test_the_issue_cases_exit_2_with_one_line(capsys, argv, needle):
    code, _, err = _run(argv, capsys)
    assert code == 2 and err.count("\n") == 1 and needle in err, err


def test_a_huge_design_file_is_not_read_whole(tmp_path, capsys):
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * (2 << 20) + "\n", encoding="utf-8")
    code, _, err = _run(["flutter", str(big)], capsys)
    assert code == 2 and "larger than 1024 KiB" in err


def test_unstable_at_v_min_is_the_flutter_speed(capsys):
    """The issue's SHA without leakage: unstable on the ground, so its flutter speed is 0 m/s
    (the lowest swept speed), never the 82.5 m/s of a later onset."""
    args = ["flutter", BASELINE, "--actuator", "sha", "--set", "sha.leakage=0"]
    code, out, _ = _run([*args, "--json"], capsys)
    result = json.loads(out)
    assert code == 0 and result["unstable_at_v_min"] is True and result["flutter_speed"] == 0.0
    code, out, _ = _run(args, capsys)
    assert "flutter speed      0.00 m/s" in out and "or lower: unstable already at the lowest swept speed" in out
    assert "margin -100.0 %" in out
    code, out, _ = _run(["flutter", BASELINE, "--json"], capsys)
    assert json.loads(out)["unstable_at_v_min"] is False


def test_a_huge_damper_is_no_flutter_at_zero_speed(capsys):
    """failure.damper = 1e8 (the largest accepted) nearly locks the surface: the flutter speed
    tends to the locked-surface (binary) model's, 82.85 m/s, never 0 m/s from round-off."""
    code, out, _ = _run(
        ["flutter", BASELINE, "--json", "--actuator", "ema-failed", "--set", "failure.damper=1e8"], capsys
    )
    binary = json.loads(_run(["flutter", BINARY, "--json"], capsys)[1])
    result = json.loads(out)
    assert code == 0 and not result["unstable_at_v_min"]
    assert result["flutter_speed"] == pytest.approx(binary["flutter_speed"], rel=1e-3)


def test_lco_at_and_above_the_linear_flutter_speed_is_linearly_unstable(capsys):
    base = ["lco", BASELINE, "--set", "freeplay.gap_deg=0.3", "--json"]
    linear = json.loads(_run([*base, "--speeds", "50"], capsys)[1])["linear_flutter_speed"]
    out = json.loads(_run([*base, "--speeds", f"50,{linear!r},{linear + 5}"], capsys)[1])
    at = [p for p in out["points"] if p["speed"] >= linear]
    assert [p["speed"] for p in at] == [linear, linear + 5]
    assert all(p["linearly_unstable"] and p["amplitude_ratio"] is None and p["amplitude_deg"] is None for p in at)
    below = [p for p in out["points"] if p["speed"] == 50]
    assert below and not any(p["linearly_unstable"] for p in below)
    assert all(math.isfinite(p["amplitude_deg"]) and p["amplitude_deg"] < 10 for p in below)
    assert all(i < len(out["points"]) and out["points"][i]["speed"] == 50 for b in out["branches"] for i in b)
    text = _run([*base[:-1], "--speeds", f"50,{linear + 5}"], capsys)[1]
    assert "linear model unstable here" in text


# --- output paths ------------------------------------------------------------------------


def test_report_refuses_a_folder_it_did_not_write(tmp_path, capsys):
    keep = tmp_path / "notes.txt"
    keep.write_text("mine", encoding="utf-8")
    code, _, err = _run(["report", BINARY, "--out", str(tmp_path)], capsys)
    assert code == 2 and "holds no aselin report" in err and err.count("\n") == 1
    assert keep.read_text(encoding="utf-8") == "mine" and sorted(tmp_path.iterdir()) == [keep]


def test_report_refuses_a_file_and_a_folder_holding_the_design(tmp_path, capsys):
    design = tmp_path / "d.toml"
    design.write_text(Path(BINARY).read_text(encoding="utf-8"), encoding="utf-8")
    code, _, err = _run(["report", str(design), "--out", str(design)], capsys)
    assert code == 2 and "holds the input" in err
    code, _, err = _run(["report", str(design), "--out", str(tmp_path)], capsys)
    assert code == 2 and "holds the input" in err
    assert design.read_text(encoding="utf-8") == Path(BINARY).read_text(encoding="utf-8")


def test_report_under_an_impossible_place_is_one_line(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x", encoding="utf-8")
    code, _, err = _run(["report", BINARY, "--out", str(blocker / "sub" / "r")], capsys)
    assert code == 2 and err.startswith("aselin: --out: cannot create") and err.count("\n") == 1


def test_csv_never_overwrites_an_input_or_a_foreign_file(tmp_path, capsys):
    design = tmp_path / "d.toml"
    text = Path(BASELINE).read_text(encoding="utf-8")
    design.write_text(text, encoding="utf-8")
    foreign = tmp_path / "mine.csv"
    foreign.write_text("a,b\n1,2\n", encoding="utf-8")
    for target, needle in ((design, "which is the input"), (foreign, "not an aselin CSV"), (tmp_path, "directory")):
        code, _, err = _run(["simulate", str(design), "--speed", "60", "--csv", str(target)], capsys)
        assert code == 2 and needle in err and err.count("\n") == 1
    assert design.read_text(encoding="utf-8") == text and foreign.read_text(encoding="utf-8") == "a,b\n1,2\n"
    code, _, err = _run(["simulate", str(design), "--speed", "60", "--csv", str(tmp_path / "no" / "x.csv")], capsys)
    assert code == 2 and "no directory" in err
    # an aselin CSV is rewritten in place, whole
    fresh = tmp_path / "gust.csv"
    assert _run(["simulate", str(design), "--speed", "60", "--csv", str(fresh)], capsys)[0] == 0
    assert _run(["simulate", str(design), "--speed", "50", "--csv", str(fresh)], capsys)[0] == 0
    assert fresh.read_text(encoding="utf-8").startswith("t_s,w_gust_m_per_s,z_tip_m")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.toml", "gust.csv", "mine.csv"]


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.slow
def test_an_interrupted_report_leaves_the_previous_one_and_no_debris(tmp_path):
    """Ctrl-C during a report: exit 130, one line, the previous report byte for byte, no
    temporary folder; a run killed outright leaves one, which the next run removes before it
    starts its own (seen by interrupting that run too)."""
    from aselin.outputs import write_report_dir

    out = tmp_path / "report"
    command = [str(SCRIPT), "report", BINARY, "--out", str(out)]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    # The previous report, as aselin.outputs leaves one (its marker, its files): what is checked is
    # the command line's interruption, not how the report came to be.
    write_report_dir(out, lambda work: (work / "index.html").write_text("<p>the previous report</p>\n"))
    before = _tree(out)
    assert ".aselin-report" in before

    def started(debris: set[Path] = frozenset()) -> subprocess.Popen:
        process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True)
        deadline = time.monotonic() + 120
        while not set(tmp_path.glob(".report.*.tmp")) - debris:  # the work has begun
            assert process.poll() is None and time.monotonic() < deadline
            time.sleep(0.05)
        return process

    def interrupted(process: subprocess.Popen) -> None:
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=120)
        assert process.returncode == 130, err
        assert err.splitlines()[-1] == "aselin: interrupted; no output was left half-written"
        assert _tree(out) == before and sorted(p.name for p in tmp_path.iterdir()) == ["report"]

    interrupted(started())
    process = started()
    process.kill()
    process.communicate(timeout=60)
    debris = set(tmp_path.glob(".report.*.tmp"))
    assert debris  # of the killed run
    interrupted(started(debris))  # the next run removed it before it began its own


def test_console_script_bad_flag_is_one_line_without_traceback():
    result = subprocess.run(
        [str(SCRIPT), "simulate", BASELINE, "--speed", "nan"], check=False, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 2 and result.stderr.count("\n") == 1 and "Traceback" not in result.stderr


@settings(max_examples=max(4, EXAMPLES // 10), deadline=None)
@given(
    st.sampled_from(
        [
            ["flutter", BINARY, "--v-max"],
            ["simulate", LITERATURE, "--gust-amplitude", "5", "--gust-length", "10", "--speed"],
            ["lco", LITERATURE, "--set", "freeplay.gap_deg=0.3", "--speeds"],
        ]
    ),
    FLAG_VALUES,
)
def test_console_script_exits_0_or_2_never_a_traceback(tmp_path_factory, argv, value):
    folder = tmp_path_factory.mktemp("cwd")
    result = subprocess.run(
        [str(SCRIPT), *argv[:-1], f"{argv[-1]}={value}"],
        check=False,
        capture_output=True,
        text=True,
        timeout=120,
        cwd=folder,
    )
    assert result.returncode in (0, 2) and "Traceback" not in result.stderr, result.stderr
    if result.returncode == 2:
        assert result.stderr.count("\n") == 1
    assert list(folder.iterdir()) == []


# --- what the adversarial review found beyond the issue's list ---------------------------------


def _design_copy(tmp_path: Path, extra: str = "", name: str = "d.toml", source: str = BASELINE) -> Path:
    path = tmp_path / name
    path.write_text(Path(source).read_text(encoding="utf-8") + extra, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["flutter", BINARY, "--set", "wing.chord=1" + "0" * 400], "wing.chord: got 1000"),
        (["flutter", BINARY, "--set", "sweep.n=1" + "0" * 5000], "cannot read"),
        (["flutter", BINARY, "--set", "wing.chord=" + "[" * 3000 + "]" * 3000], "cannot read"),
        (["flutter", BINARY, "--set", "sweep.n=500", "--v-max", "5e-300"], "sweep.v_max"),
        (["simulate", BASELINE, "--speed", "60", "--csv", "/tmp/" + "y" * 300 + ".csv"], "--csv: cannot"),
        (["report", BINARY, "--out", "/tmp/" + "y" * 300], "--out: cannot"),
        (
            [
                "simulate",
                BASELINE,
                "--speed",
                "60",
                "--nonlinear",
                "--beta0-deg",
                "1",
                "--set",
                "freeplay.gap_deg=5e-324",
            ],
            "gap_deg",
        ),
    ],
)
def test_review_cases_exit_2_with_one_line(capsys, argv, needle):
    code, _, err = _run(argv, capsys)
    assert code == 2 and err.count("\n") == 1 and needle in err, err


def test_given_gains_without_a_bandwidth_are_refused(tmp_path, capsys):
    text = Path(BASELINE).read_text(encoding="utf-8")
    start = text.index("[ema.targets]")
    end = text.index("[sha]")
    gains = "[ema.gains]\nspeed_kp = 1e-9\nspeed_ki = 1e-9\nposition_kp = 1e-9\n\n"
    path = tmp_path / "gains.toml"
    path.write_text(text[:start] + gains + text[end:], encoding="utf-8")
    code, _, err = _run(["loops", str(path)], capsys)
    assert code == 2 and "ema.gains: the loops these gains make have no finite" in err


def test_a_section_given_as_a_value_then_set_into_is_one_line(tmp_path, capsys):
    path = tmp_path / "v.toml"
    path.write_text("wing = 5\n", encoding="utf-8")
    code, _, err = _run(["flutter", str(path), "--set", "wing.chord=1"], capsys)
    assert code == 2 and "[wing] is a value (5), not a table" in err


def test_a_design_with_a_byte_order_mark_reads(tmp_path, capsys):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + Path(BINARY).read_bytes())
    assert _run(["flutter", str(path), "--json"], capsys)[0] == 0


def test_csv_to_a_pipe_is_refused_without_opening_it(tmp_path, capsys):
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    code, _, err = _run(["simulate", BASELINE, "--speed", "60", "--csv", str(fifo)], capsys)
    assert code == 2 and "not a regular file" in err


def test_a_refused_report_creates_no_folder(tmp_path, capsys):
    out = tmp_path / "new" / "deep" / "r"
    code, _, _ = _run(["report", BINARY, "--out", str(out), "--set", "wing.chord=-1"], capsys)
    assert code == 2 and list(tmp_path.iterdir()) == []


def test_lco_speeds_are_analysed_in_order_and_once(capsys):
    out = json.loads(
        _run(["lco", LITERATURE, "--set", "freeplay.gap_deg=0.3", "--speeds", "60,40,60", "--json"], capsys)[1]
    )
    speeds = [p["speed"] for p in out["points"]]
    assert speeds == sorted(speeds) and set(speeds) == {40.0, 60.0}
    assert all(b == sorted(b) for b in out["branches"])


def test_the_clearance_line_never_calls_a_short_sweep_clear(capsys):
    argv = ["flutter", BASELINE, "--actuator", "spring", "--set", "control_surface.stiffness_per_span=1e3"]
    assert "NOT CLEARED, the sweep stops at 30 m/s" in _run([*argv, "--v-max", "30"], capsys)[1]
    argv = ["flutter", BASELINE, "--actuator", "spring", "--set", "aero.rho=10", "--set", "wing.GJ=1"]
    assert "(divergence at" in _run(argv, capsys)[1]


def test_a_linear_response_above_flutter_says_it_grows(capsys):
    code, out, _ = _run(["simulate", BASELINE, "--speed", "100"], capsys)
    assert code == 0 and "WARNING: the linear model is unstable at 100 m/s" in out
    assert json.loads(_run(["simulate", BASELINE, "--speed", "100", "--json"], capsys)[1])["linearly_unstable"]
