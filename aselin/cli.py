"""The ``aselin`` command: a thin layer over the library.

Every subcommand reads a design file, applies ``--set`` overrides and calls the library;
a bad design exits with status 2 and one line naming the file, key, value and what was
expected.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from aselin.analysis.flutter import FlutterResult, flutter_sweep
from aselin.design import Design, DesignError, load_design, parse_override

if TYPE_CHECKING:
    from aselin.analysis.actuators import StiffnessResult
    from aselin.analysis.loops import LoopDesign

EXIT_DESIGN_ERROR = 2


def _fmt(value: float | None, unit: str, digits: int = 2) -> str:
    return "none in range" if value is None else f"{value:.{digits}f} {unit}"


def flutter_table(result: FlutterResult, design: Design) -> str:
    """The human-readable answer of ``aselin flutter``."""
    sw = design.sweep
    cs = design.control_surface
    model = (
        "binary bending-torsion model"
        if cs is None
        else f"3-DoF model, hinge spring k_beta = {cs.stiffness_per_span:g} N m/rad per m"
    )
    lines = [
        f"{design.source or design.name}: {model}",
        f"sweep {sw.v_min:g} to {sw.v_max:g} m/s on {sw.n} speeds; crossings located to 1e-6 relative",
        "",
        f"  flutter speed      {_fmt(result.flutter_speed, 'm/s')}"
        + (f"  at {result.flutter_frequency_hz:.3f} Hz" if result.flutter is not None else ""),
        f"  divergence speed   {_fmt(result.divergence_speed, 'm/s')}",
        "  reversal speed     "
        + ("no control surface" if cs is None else _fmt(result.reversal_speed, "m/s") + " (static, exact)"),
    ]
    if result.crossings:
        lines += ["", "  crossings", "    speed [m/s]  frequency [Hz]  mode            kind"]
        for c in result.crossings:
            mode = f"{c.mode} ({result.mode_labels[c.mode]})"
            lines.append(f"    {c.speed:11.3f}  {c.frequency_hz:14.3f}  {mode:<14}  {c.kind}")
    return "\n".join(lines)


def _load(args: argparse.Namespace) -> Design:
    overrides: dict[str, object] = dict(parse_override(text) for text in args.set)
    for flag, key in (("v_min", "sweep.v_min"), ("v_max", "sweep.v_max"), ("n", "sweep.n")):
        value = getattr(args, flag, None)
        if value is not None:
            overrides[key] = value
    return load_design(args.design, overrides or None)


def _cmd_flutter(args: argparse.Namespace) -> int:
    design = _load(args)
    result = flutter_sweep(design)
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
    else:
        print(flutter_table(result, design))
    return 0


def loops_table(result: LoopDesign) -> str:
    """The human-readable answer of ``aselin loops``."""
    g, a = result.gains, result.achieved
    t = result.targets
    lines = [
        "EMA loop gains" + (" (designed with CasADi/IPOPT: " + result.solver_status + ")" if t else " (given)"),
        f"  speed_kp     {g.speed_kp:.6g} A s/rad",
        f"  speed_ki     {g.speed_ki:.6g} A/rad",
        f"  position_kp  {g.position_kp:.6g} 1/s",
        "",
        "  figure                          target      achieved (python-control)",
    ]

    def row(label: str, target: str, value: float, unit: str) -> str:
        return f"  {label:<30}  {target:<10}  {value:.4g} {unit}"

    lines += [
        row("speed-loop bandwidth", f"{t.speed_bandwidth_hz:g} Hz" if t else "-", a.speed_bandwidth_hz, "Hz"),
        row("position-loop bandwidth", f"{t.position_bandwidth_hz:g} Hz" if t else "-", a.position_bandwidth_hz, "Hz"),
        row("speed-loop phase margin", f">= {t.phase_margin_deg:g}" if t else "-", a.speed_phase_margin_deg, "deg"),
        row(
            "position-loop phase margin", f">= {t.phase_margin_deg:g}" if t else "-", a.position_phase_margin_deg, "deg"
        ),
        row("speed-loop sensitivity peak", f"<= {t.max_sensitivity:g}" if t else "-", a.speed_max_sensitivity, ""),
        row("least closed-loop damping", "-", a.closed_loop_min_damping, ""),
    ]
    return "\n".join(lines)


def _cmd_loops(args: argparse.Namespace) -> int:
    from aselin.analysis.loops import design_loops

    result = design_loops(_load(args))
    print(json.dumps(result.to_json(), indent=2) if args.json else loops_table(result))
    return 0


def stiffness_table(result: StiffnessResult) -> str:
    """S(jw) at a few frequencies, for ``aselin stiffness``."""
    picks = [0.1, 1.0, 3.0, 10.0, 30.0, 100.0]
    lines = ["dynamic stiffness S = T_ext/beta_act (beta_cmd = 0): magnitude [N m/rad], phase [deg]", ""]
    lines.append("  frequency [Hz]" + "".join(f"  {label:>24}" for label in result.labels))
    for f in picks:
        k = int(np.argmin(np.abs(np.log(result.frequency_hz / f))))
        cells = "".join(
            f"  {result.magnitude(label)[k]:>14.4g} {result.phase_deg(label)[k]:>+8.1f}" for label in result.labels
        )
        lines.append(f"  {result.frequency_hz[k]:>14.3g}{cells}")
    return "\n".join(lines)


def _cmd_stiffness(args: argparse.Namespace) -> int:
    from aselin.analysis.actuators import dynamic_stiffness

    kinds = ("ema", "sha") if args.actuator == "both" else (args.actuator,)
    result = dynamic_stiffness(_load(args), kinds)
    print(json.dumps(result.to_json()) if args.json else stiffness_table(result))
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from aselin.report import write_report

    design = _load(args)
    out = write_report(design, Path(args.out), progress=lambda msg: print(msg, file=sys.stderr))
    print(f"report written to {out}", file=sys.stderr)
    return 0


def _add_design_arguments(parser: argparse.ArgumentParser, sweep_flags: bool) -> None:
    parser.add_argument("design", help="design file (TOML)")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a design key by its dotted path, e.g. --set control_surface.stiffness_per_span=1e5",
    )
    if sweep_flags:
        parser.add_argument("--v-min", dest="v_min", type=float, metavar="X", help="lowest airspeed [m/s]")
        parser.add_argument("--v-max", dest="v_max", type=float, metavar="Y", help="highest airspeed [m/s]")
        parser.add_argument("--n", type=int, metavar="N", help="number of airspeeds on the grid")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="aselin", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("flutter", help="flutter, divergence and reversal speeds of a design")
    _add_design_arguments(p, sweep_flags=True)
    p.add_argument("--json", action="store_true", help="print only JSON on stdout")
    p.set_defaults(run=_cmd_flutter)

    p = sub.add_parser("loops", help="design (or check) the EMA speed and position loops")
    _add_design_arguments(p, sweep_flags=False)
    p.add_argument("--json", action="store_true", help="print only JSON on stdout")
    p.set_defaults(run=_cmd_loops)

    p = sub.add_parser("stiffness", help="dynamic stiffness S(jw) of the EMA and/or SHA")
    _add_design_arguments(p, sweep_flags=False)
    p.add_argument("--actuator", choices=["ema", "sha", "both"], default="both")
    p.add_argument("--json", action="store_true", help="print only JSON on stdout")
    p.set_defaults(run=_cmd_stiffness)

    p = sub.add_parser("report", help="write the report (PNG figures, index.html, summary.json)")
    _add_design_arguments(p, sweep_flags=False)
    p.add_argument("--out", required=True, metavar="DIR", help="report directory, replaced atomically")
    p.set_defaults(run=_cmd_report)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except DesignError as err:
        print(f"aselin: {err}", file=sys.stderr)
        return EXIT_DESIGN_ERROR


if __name__ == "__main__":
    sys.exit(main())
