"""Issue 16's trade-off: each point the largest flutter speed its bandwidth allows, checked
against the plain design at the same bandwidth and by python-control; its JSON, table and figure."""

from __future__ import annotations

import dataclasses
import json

import matplotlib
import numpy as np
import pytest

from aselin.analysis import tradeoff
from aselin.analysis.loops import design_loops
from aselin.analysis.tradeoff import flutter_tradeoff, tradeoff_bandwidths
from aselin.cli import main

from ..conftest import DESIGNS

matplotlib.use("Agg")

# The module's tests on one xdist worker: they share the front's NLPs (memoised in a process).
pytestmark = pytest.mark.xdist_group("tradeoff")


@pytest.fixture(scope="module")
def front(baseline):
    return flutter_tradeoff(baseline, bandwidths=[1.0, 3.0])  # the report's SHORTER trade-off


def test_each_point_beats_the_plain_design_at_its_bandwidth(baseline, front):
    """A point of the front is a maximum: no lower than the plain design (largest integral gain)
    at the same bandwidth, its bandwidth within 2 % of the target in python-control; the front
    falls as the bandwidth grows, and the design's own gains sit on or below it."""
    for p in front.points:
        plain = design_loops(baseline.with_values({"ema.targets.position_bandwidth_hz": p.position_bandwidth_hz}))
        assert p.flutter_speed > plain.achieved.flutter_speed
        assert p.achieved_position_bandwidth_hz == pytest.approx(p.position_bandwidth_hz, rel=0.02)
    speeds = [p.flutter_speed for p in front.points]
    assert speeds == sorted(speeds, reverse=True)
    at_own = next(p for p in front.points if p.position_bandwidth_hz == 3.0)
    assert front.design.flutter_speed <= at_own.flutter_speed
    assert front.spring_flutter_speed == pytest.approx(82.22, abs=0.01)  # the literature spring, README
    assert front.clearance_speed == pytest.approx(74.75)


def test_the_tradeoff_json_and_figure_hold_what_it_found(front):
    data = json.loads(json.dumps(front.to_json()))
    assert {"points", "design"} <= set(data)
    assert [set(p) for p in data["points"]] == [
        {"position_bandwidth_hz", "flutter_speed", "gains", "achieved_position_bandwidth_hz"}
    ] * 2
    assert data["points"][0]["gains"] == dataclasses.asdict(front.points[0].gains)
    ax = front.plot().axes[0]  # the front (its integral gains below)
    line = ax.get_lines()[0]
    np.testing.assert_array_equal(line.get_xdata(), [p.position_bandwidth_hz for p in front.points])
    np.testing.assert_array_equal(line.get_ydata(), [p.flutter_speed for p in front.points])
    assert ax.get_ylabel() == "flutter speed, EMA on the wing [m/s]"


def test_default_bandwidths_bracket_the_designs(baseline):
    grid = tradeoff_bandwidths(baseline)
    assert grid.size == tradeoff.POINTS >= 8 and 3.0 in grid
    assert grid[0] == pytest.approx(1.0) and grid[-1] == pytest.approx(6.0)


def test_loops_tradeoff_cli(capsys, monkeypatch):
    monkeypatch.setattr(tradeoff, "POINTS", 2)  # the design's bandwidth and a third of it
    base = ["loops", str(DESIGNS / "baseline.toml"), "--tradeoff"]
    assert main([*base, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [p["position_bandwidth_hz"] for p in out["points"]] == pytest.approx([1.0, 3.0])
    assert main(base) == 0
    assert "<- the design's gains" in capsys.readouterr().out


def test_bad_bandwidths_are_refused(baseline):
    from aselin.errors import InputError

    for bad in ([20.0], [0.001], [], ["abc"], [True], [np.nan], [[1.0, 2.0], [3.0]]):
        with pytest.raises(InputError, match=r"expected 1 to 40 position-loop bandwidths in \[0\.01, 15\) Hz"):
            flutter_tradeoff(baseline, bandwidths=bad)
