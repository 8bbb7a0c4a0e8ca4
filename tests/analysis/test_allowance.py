"""Issue 31's freeplay allowance: (a) the LCO criterion's gap checked by simulation (the largest
settled cycle within the limit at it, above it at 1.1 times it) and the loads of that cycle, (b) the
free-surface flutter speed against the describing function's own pencil, the baseline's criteria,
a design that is positive (the mass-balanced typical section), the JSON contract, and bad input."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from aselin import DesignError
from aselin.analysis.allowance import (
    DEFAULT_LIMIT_DEG,
    MAX_GAP_DEG,
    Criterion,
    _lco_gap,
    free_surface_flutter,
    freeplay_allowance,
    simulated_cycle,
)
from aselin.analysis.lco import lco_analysis
from aselin.cli import main
from aselin.design import load_design
from aselin.errors import InputError

from ..conftest import DESIGNS

# The module's tests on one xdist worker: they share the baseline EMA's allowance (memoised in a process).
pytestmark = pytest.mark.xdist_group("allowance")

CRITERION_KEYS = {"name", "source", "required", "achieved", "passes"}


@pytest.fixture(scope="module")
def ema(baseline):
    return freeplay_allowance(baseline, actuator="ema")


@pytest.fixture(scope="module")
def balanced():
    design = load_design(DESIGNS / "balanced_section.toml")
    return design, freeplay_allowance(design)


def test_the_lco_gap_is_where_the_simulated_cycles_reach_the_limit(baseline, ema):
    """EMA, 0.5 deg: at the LCO criterion's gap the largest cycle settled from every start at 6
    speeds up to 1.15 V_D is within 1 % of the limit (the EMA's cycles are exact orbits the
    simulation confirms); at 1.1 times the gap it is above the limit."""
    assert ema.binding == "lco" and 0.5 < ema.gap_deg_lco < 1.5 and ema.gap_deg == ema.gap_deg_lco
    assert ema.simulated_peak_deg == pytest.approx(DEFAULT_LIMIT_DEG, rel=0.01) and ema.check_passes
    above = simulated_cycle(baseline, "ema", 1.1 * ema.gap_deg_lco)
    assert above.amplitude_deg > 1.05 * DEFAULT_LIMIT_DEG


def test_the_hinge_moment_of_the_largest_cycle_is_the_drive_trains_spring_past_the_gap(baseline, ema):
    """At the cycle's largest rotation across the gap its rate is zero, so the torque through the
    freeplay is the drive train's spring alone, k_t (A - delta) (the EMA's damper c_t acts on
    the rate): the peak hinge moment is that within 2 %. The motor current the cycle demands is
    positive and, with the moment, below the limits (6000 N m is K_t N current_limit =
    0.5 x 300 x 40)."""
    cycle = ema.cycle
    delta = np.radians(cycle.gap_deg / 2)
    spring = baseline.ema.transmission_stiffness * (np.radians(cycle.amplitude_deg) - delta)
    assert cycle.hinge_moment == pytest.approx(spring, rel=0.02)
    assert ema.hinge_moment_limit == pytest.approx(6000.0) and ema.current_limit == 40.0
    assert 0.0 < cycle.current_demand < ema.current_limit and cycle.hinge_moment < ema.hinge_moment_limit


def test_the_baselines_criteria(baseline, ema):
    """The baseline's EMA: (a) holds at its gap with loads far below the limits, the gust at that gap
    settles within the limit, but (b) fails: its surface flutters at 34.8 m/s once the hinge
    stiffness is 1.6 % of the contact's (the DF's cycles begin there, 35.3 m/s on a 1 m/s grid:
    docs/reference.md), 53 % under 1.15 V_D = 74.75 m/s, so the design is not cleared."""
    verdicts = {c.name.split(" [")[0]: c.passes for c in ema.criteria}
    assert list(verdicts.values()) == [True, True, True, False, True]
    assert ema.lco_free_speed == pytest.approx(34.83, abs=0.02) and not ema.passes
    assert ema.lco_free_margin == pytest.approx(34.83 / 74.75 - 1, abs=3e-4)
    assert ema.free_surface.stiffness_fraction == pytest.approx(0.0156, rel=0.05)
    assert ema.free_surface.unstable_at_rest  # the EMA's loop through a weak link, at rest
    assert 0.45 < ema.gust.amplitude_deg <= DEFAULT_LIMIT_DEG * 1.01 and ema.gust.speed < baseline.dive_speed
    data = json.loads(json.dumps(ema.to_json()))
    assert {"gap_deg_lco", "lco_free_speed", "gap_deg", "method", "criteria", "passes"} <= set(data)
    assert "gap_deg_gust" not in data and data["gap_deg"] == data["gap_deg_lco"]
    assert data["method"] in {"exact", "df", "df and exact"}
    assert all(set(c) == CRITERION_KEYS for c in data["criteria"])


@pytest.mark.parametrize("kind", ["spring", "sha"])
def test_the_free_surface_speed_is_where_the_describing_functions_cycles_begin(baseline, kind):
    """A second method: the DF's cycles at a speed are the gains N* of its bialternate pencil
    (aselin.analysis.lco), found with no sweep in N. Just below the free-surface flutter speed
    it has none, just above it has cycles whose gain is near the stiffness fraction found."""
    free = free_surface_flutter(baseline, kind)
    design = baseline.with_values({"freeplay.gap_deg": 0.3})
    below, above = free.speed - 0.05, free.speed + 0.05
    df = lco_analysis(design, actuator=kind, speeds=[below, above])
    assert not [p for p in df.points if p.speed == below]
    gains = [p.contact for p in df.points if p.speed == above]
    assert gains and min(abs(np.log(g / free.stiffness_fraction)) for g in gains) < 0.3


def test_the_paper_section_flutters_free_the_balanced_one_does_not():
    """Conner et al.'s section (x_beta = +0.02): its flap flutters at 3.8 m/s at a few per cent of
    its stiffness, far below its 23.85 m/s with the spring; mass-balanced (x_beta = -0.02, designs/
    balanced_section.toml) the lowest over every stiffness is the spring's own flutter speed, 24.20
    m/s (stiffness fraction 1)."""
    paper = free_surface_flutter(load_design(DESIGNS / "conner.toml"), "spring", top_speed=40.0)
    assert paper.speed < 5.0 and paper.stiffness_fraction < 0.2
    free = free_surface_flutter(load_design(DESIGNS / "balanced_section.toml"), "spring")
    assert free.speed == pytest.approx(24.20, abs=0.01) and free.stiffness_fraction == 1.0


def test_a_balanced_surface_allows_any_gap(balanced):
    """The mass-balanced section: no stable cycle up to 1.15 V_D = 23 m/s at any gap (criterion (a)
    does not bind: the allowance is the largest gap the design files take, at least), its free
    surface clears 1.15 V_D, the design gust dies out in a 10 deg gap: every criterion passes."""
    _, result = balanced
    assert result.binding == "none" and result.gap_deg == MAX_GAP_DEG > 0
    assert result.lco_free_speed > result.clearance_speed == pytest.approx(23.0) and result.passes
    assert result.gust.amplitude_deg == 0.0 and result.cycle is None
    moment = next(c for c in result.criteria if c.name.startswith("(a) hinge moment"))
    assert moment.required is None and moment.passes is None and moment.achieved == 0.0


def test_the_allowance_json_on_the_command_line(capsys):
    assert main(["allowance", str(DESIGNS / "balanced_section.toml"), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {"gap_deg_lco", "lco_free_speed", "gap_deg", "method", "criteria"} <= set(data)
    assert "gap_deg_gust" not in data and data["gap_deg"] == data["gap_deg_lco"] == MAX_GAP_DEG
    assert [c["passes"] for c in data["criteria"]] == [True, None, True, True]
    assert all(set(c) == CRITERION_KEYS for c in data["criteria"])


def test_a_criterions_verdict():
    assert Criterion("x", "s", 0.5, 0.502, tolerance=0.01).passes
    assert not Criterion("x", "s", 0.5, 0.51, tolerance=0.01).passes
    assert Criterion("x", "s", 74.75, 80.0, at_least=True).passes and not Criterion("x", "s", 74.75, 34.8, True).passes
    assert Criterion("x", "s", 74.75, np.inf, at_least=True).passes  # no flutter found at all
    assert Criterion("x", "s", None, 1.0).passes is None and Criterion("x", "s", 1.0, None).passes is None


def test_the_allowance_table_says_what_binds_and_what_fails(baseline, ema, balanced):
    """The text of ``aselin allowance``: the baseline's gap, its free-surface failure and loads;
    the balanced section's "at least"; a free surface with no flutter in the sweeps."""
    from aselin.cli.tables import allowance_table

    text = allowance_table(ema, baseline)
    assert f"allowance (a): {ema.gap_deg:.4g} deg total gap" in text
    assert f"limit cycles exist from {ema.lco_free_speed:.2f} m/s" in text and "-53.4 % on 1.15 V_D" in text
    assert "[FAIL] (b) free-surface flutter speed" in text and "NOT cleared" in text
    assert f"hinge moment {ema.cycle.hinge_moment:.4g} N m" in text and "motor current demanded" in text
    design, result = balanced
    text = allowance_table(result, design)
    assert "at least 10 deg total gap" in text and "every criterion judged passes" in text
    assert "[not judged] (a) hinge moment" in text
    free = dataclasses.replace(result.free_surface, speed=None, stiffness_fraction=None, frequency_hz=None)
    text = allowance_table(dataclasses.replace(result, free_surface=free), design)
    assert "no flutter up to 46.0 m/s at any hinge stiffness" in text and "none in the sweeps" in text


def test_the_lco_gap_is_proportional_to_the_limit_for_the_spring(baseline, monkeypatch):
    """The spring's piecewise-linear model is homogeneous in the gap: the gap the iteration gives in
    one step (by that homogeneity, so that halving the limit halves it) is one whose largest stable
    cycle, computed again there, is the limit (to 0.5 %), whatever the cycles' method. (On 12 speeds
    instead of 40, which the homogeneity does not depend on: a quarter of the time.)"""
    from aselin.analysis import allowance
    from aselin.analysis.lco import RATIO_GAP_DEG
    from aselin.analysis.validation import flutter_branch_onset

    monkeypatch.setattr(allowance, "LCO_SPEEDS", 12)
    full, method, where, _ = _lco_gap(baseline, "spring", 0.5)
    assert method
    onset = flutter_branch_onset(
        lco_analysis(baseline.with_values({"freeplay.gap_deg": RATIO_GAP_DEG}), actuator="spring")
    )
    speeds = np.linspace(1.0, baseline.clearance_speed, 12)
    peak, _, speed = allowance._lco_peak(baseline, "spring", full, speeds, onset)
    assert peak == pytest.approx(0.5, rel=5e-3) and speed == where


def test_a_dive_speed_below_every_cycle_leaves_the_lco_criterion_unbound(baseline):
    """V_D = 30 m/s: 1.15 V_D is below the DF's branch that grows into flutter (35.3 m/s); the DF's
    near-zero-speed cycle (1-2.4 m/s), where the exact method finds no orbit, is not counted."""
    gap, _, where, peak = _lco_gap(baseline.with_values({"envelope.dive_speed": 30.0}), "ema", DEFAULT_LIMIT_DEG)
    assert gap is None and where is None and peak == 0.0


def test_bad_limits_and_missing_tables_are_refused(baseline, capsys):
    for bad in (0.0, 5.01, True, "0.5", None, np.nan):
        with pytest.raises(InputError, match="amplitude_limit_deg"):
            freeplay_allowance(baseline, amplitude_limit_deg=bad)
    for fine in (np.float64(0.5), np.int64(1), 5):  # a limit of any numeric type passes its check
        with pytest.raises(DesignError, match="envelope: missing"):
            freeplay_allowance(dataclasses.replace(baseline, envelope=None), amplitude_limit_deg=fine)
    with pytest.raises(DesignError, match="gust: missing"):
        freeplay_allowance(dataclasses.replace(baseline, gust=None))
    for flag in ("11", "0", "5.01"):
        assert main(["allowance", str(DESIGNS / "baseline.toml"), "--amplitude-limit-deg", flag]) == 2
        assert capsys.readouterr().err.count("\n") == 1
    assert main(["allowance", str(DESIGNS / "literature.toml")]) == 2
    assert "envelope: missing" in capsys.readouterr().err
    with pytest.raises(DesignError):
        freeplay_allowance(baseline, actuator="ema-failed")


def test_no_limits_is_refused_where_there_are_none(capsys):
    args = ["lco", str(DESIGNS / "baseline.toml"), "--method", "exact", "--no-limits", "--set", "freeplay.gap_deg=0.3"]
    assert main([*args, "--actuator", "spring"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "only the EMA has current and speed limits, not the spring hinge" in err


def test_an_allowance_for_a_hinge_that_flutters_below_the_clearance_is_refused(baseline):
    """V_D = 75 m/s puts 1.15 V_D at 86.25 m/s, above the spring hinge's linear flutter speed (82.22
    m/s by the sweep): no gap can be allowed, and the allowance says so in one line instead of
    computing one (issue 30)."""
    from aselin.analysis.flutter import flutter_sweep

    design = baseline.with_values({"envelope.dive_speed": 75.0})
    flutter = flutter_sweep(design, actuator="spring").flutter_speed
    assert flutter < design.clearance_speed == pytest.approx(86.25)
    with pytest.raises(DesignError, match=rf"actuator: the spring hinge flutters at {flutter:.2f} m/s without "
                       r"freeplay, below 1\.15 V_D = 86\.25 m/s: no gap can be allowed"):  # fmt: skip
        freeplay_allowance(design, actuator="spring")
