"""Describing-function LCO curve against the simulation sweep that would give the same curve.

    python benchmarks/lco_benchmark.py [--speeds 100] [--actuator ema]

Both over the same speeds, in one run: the DF (every LCO at every speed, stable and unstable)
and nonlinear simulations (30 s each, the settled cycle), which find only stable cycles, one
attractor per start. Two simulation costs are printed: one start per speed (beta0 = 4 delta),
the lower bound, and the four starts (2, 4, 8, 16 delta) that ``aselin validate-lco`` needs
because one start misses attractors. Target (issue 5): the DF at least 100 times faster than
the lower bound. Then the exact periodic orbits over the same speeds (shooting from the DF's
seeds, the last speed's orbits and, since issue 30, from where simulations from the same four
starts settle, each orbit with its Floquet multipliers; no continuation), the EMA with its limits.
Issue 15's target, 20 times faster than the one-start simulation sweep, held while the method did
not simulate; it now contains the four-start sweep (short where a start comes to rest or onto an
orbit in 3 s), and the target is that it costs no more than that sweep alone.

Since 2026-12-23 the simulation's event loop is compiled (aselin/sim/kernel.py), about 4 times
faster on this sweep, and the DF's lead over it fell below issue 5's 100 times (26 times with one
start, 114 with four): the DF is as fast as it was (0.28 s); the alternative it is measured
against is faster. The target is kept as it was set, and missed. Later that day the exact
orbits' trips were compiled too, and the pieces' modes checked with two exponentials fewer:
the DF 0.38 s against 5.3 s (14 times) and 19.0 s with four starts; the exact orbits 9.9 s,
1.92 times less than the four-start sweep.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from aselin import load_design
from aselin.analysis.lco import lco_analysis
from aselin.analysis.loops import design_loops
from aselin.analysis.orbits import exact_lco_analysis
from aselin.analysis.validation import START_RATIOS
from aselin.sim.freeplay import simulate_freeplay

DESIGN = Path(__file__).resolve().parents[1] / "designs" / "baseline.toml"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speeds", type=int, default=100)
    parser.add_argument("--actuator", choices=["spring", "ema", "sha"], default="ema")
    args = parser.parse_args()

    design = load_design(DESIGN, {"freeplay.gap_deg": 0.3})
    design_loops(design)  # the EMA gains, once, outside both timings
    speeds = np.linspace(30.0, 80.0, args.speeds)
    lco_analysis(design, actuator=args.actuator, speeds=speeds[:2])  # warm up

    start = time.perf_counter()
    df = lco_analysis(design, actuator=args.actuator, speeds=speeds)
    t_df = time.perf_counter() - start

    delta = design.freeplay.half_gap
    t_start: dict[float, float] = {}
    cycles = {}
    for r in START_RATIOS:
        start = time.perf_counter()
        cycles[r] = [
            simulate_freeplay(design, float(v), actuator=args.actuator, beta0=r * delta, t_end=30.0).lco for v in speeds
        ]
        t_start[r] = time.perf_counter() - start
    t_one, t_all = t_start[4.0], sum(t_start.values())
    sustained = sum(
        any(cycles[r][i].settled and cycles[r][i].amplitude_ratio > 1 for r in cycles) for i in range(speeds.size)
    )

    print(f"LCO curve of the {args.actuator} hinge over {args.speeds} speeds (0.3 deg freeplay)")
    print(f"  describing function           {t_df:8.3f} s   ({len(df.points)} cycles, stable and unstable)")
    one = sum(c.settled and c.amplitude_ratio > 1 for c in cycles[4.0])
    print(f"  simulation, one start (4 δ)   {t_one:8.3f} s   ({one} settled cycles)")
    print(f"  simulation, four starts       {t_all:8.3f} s   (a settled cycle at {sustained} speeds)")
    ratio = t_one / t_df
    print(f"  simulation / DF = {ratio:.0f}x with one start (target >= 100), {t_all / t_df:.0f}x with four")
    start = time.perf_counter()
    exact = exact_lco_analysis(design, actuator=args.actuator, speeds=speeds, continuation=False)
    t_exact = time.perf_counter() - start
    stable = sum(o.stable for o in exact.orbits)
    print(f"  exact orbits                  {t_exact:8.3f} s   ({len(exact.orbits)} orbits, {stable} stable)")
    exact_ratio = t_all / t_exact
    print(f"  simulation / exact = {exact_ratio:.2f}x with four starts (target >= 1), {t_one / t_exact:.2f}x with one")
    return 0 if ratio >= 100 and exact_ratio >= 1 else 1


if __name__ == "__main__":
    sys.exit(main())
