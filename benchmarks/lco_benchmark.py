"""Describing-function LCO curve against the simulation sweep that would give the same curve.

    python benchmarks/lco_benchmark.py [--speeds 100] [--actuator ema]

Both over the same speeds, in one run: the DF (every LCO at every speed, stable and unstable)
and one nonlinear simulation per speed (30 s from beta0 = 4 delta, the settled cycle) - which
finds only the stable cycles, one attractor at a time, so it is the DF's lower bound of cost.
Target (issue 5): the DF at least 100 times faster.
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
from aselin.sim.freeplay import simulate_freeplay

DESIGN = Path(__file__).resolve().parents[1] / "designs" / "baseline.toml"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speeds", type=int, default=100)
    parser.add_argument("--actuator", choices=["spring", "ema"], default="ema")
    args = parser.parse_args()

    design = load_design(DESIGN, {"freeplay.gap_deg": 0.3})
    design_loops(design)  # the EMA gains, once, outside both timings
    speeds = np.linspace(30.0, 80.0, args.speeds)
    lco_analysis(design, actuator=args.actuator, speeds=speeds[:2])  # warm up

    start = time.perf_counter()
    df = lco_analysis(design, actuator=args.actuator, speeds=speeds)
    t_df = time.perf_counter() - start

    start = time.perf_counter()
    delta = design.freeplay.half_gap
    cycles = [
        simulate_freeplay(design, float(v), actuator=args.actuator, beta0=4 * delta, t_end=30.0).lco for v in speeds
    ]
    t_sim = time.perf_counter() - start

    print(f"LCO curve of the {args.actuator} hinge over {args.speeds} speeds (0.3 deg freeplay)")
    print(f"  describing function   {t_df:8.3f} s   ({len(df.points)} cycles, stable and unstable)")
    print(f"  simulation sweep      {t_sim:8.3f} s   ({sum(c.amplitude_ratio > 1 for c in cycles)} sustained cycles)")
    ratio = t_sim / t_df
    print(f"  simulation / DF = {ratio:.0f}x   (target >= 100)")
    return 0 if ratio >= 100 else 1


if __name__ == "__main__":
    sys.exit(main())
