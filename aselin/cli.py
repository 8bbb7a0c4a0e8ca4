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

from aselin.analysis.flutter import FlutterResult, flutter_sweep
from aselin.design import Design, DesignError, load_design, parse_override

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
