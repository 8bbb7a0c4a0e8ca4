"""The ``aselin`` command: a thin layer over the library.

Every subcommand reads a design file, applies ``--set`` overrides and calls the library.
Bad input of any kind (a design key, an override, a flag, an output path) exits with status 2
and one line naming the file, key or flag, the value and what was expected; Ctrl-C exits with
status 130 and one line. Anything else that escapes is a bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from aselin.analysis.flutter import FlutterResult, flutter_sweep
from aselin.design import (
    ACTUATOR_KINDS,
    ACTUATOR_NAMES,
    CLEARANCE_LABEL,
    FREEPLAY_KINDS,
    SECTIONS,
    STAND_ALONE_KINDS,
    Design,
    DesignError,
    load_design,
    parse_override,
)
from aselin.errors import (
    AIRSPEED,
    FLIGHT_SPEED,
    MAX_SPEEDS,
    MAX_SWEEP_POINTS,
    Bound,
    InputError,
    check_speeds,
)
from aselin.outputs import check_csv_target, check_report_dir, write_csv

if TYPE_CHECKING:
    from aselin.analysis.actuators import StiffnessResult
    from aselin.analysis.damper import DamperResult
    from aselin.analysis.loops import LoopDesign

EXIT_INPUT_ERROR = 2
# Library arguments as the command line names them, for the errors the library raises.
FLAGS = {
    "speed": "--speed",
    "speeds": "--speeds",
    "t_end": "--t-end",
    "beta0": "--beta0-deg",
    "amplitude": "--gust-amplitude",
    "gust_amplitude": "--gust-amplitude",
    "length": "--gust-length",
    "gust_length": "--gust-length",
    "out": "--out",
    "csv": "--csv",
}
T_END = Bound(0.0, 3600.0, low_open=True, unit="s", why="an hour of simulated time")
BETA0_DEG = Bound(-30.0, 30.0, unit="deg", why="the models are linear in the surface rotation: small angles")
NONLINEAR_T_END = 20.0  # [s] default of simulate --nonlinear


def _fmt(value: float | None, unit: str, digits: int = 2) -> str:
    return "none in range" if value is None else f"{value:.{digits}f} {unit}"


def clearance_verdict(result: FlutterResult, clearance: float) -> str:
    """The margin of the lowest instability (flutter or divergence) to the clearance speed, or
    why there is none: free up to the clearance, or a sweep that stops short of it."""
    found = [(v, what) for v, what in ((result.flutter_speed, "flutter"), (result.divergence_speed, "divergence")) if v]
    found += [(0.0, "flutter")] if result.flutter_speed == 0.0 else []
    top = float(result.speed[-1])
    if found:
        speed, what = min(found)
        return f"{clearance:.2f} m/s: margin {100 * (speed / clearance - 1):+.1f} % ({what} at {speed:.2f} m/s)"
    if top < clearance:
        return f"{clearance:.2f} m/s: NOT CLEARED, the sweep stops at {top:g} m/s, below it"
    return f"{clearance:.2f} m/s: flutter and divergence free up to {top:g} m/s"


def flutter_table(result: FlutterResult, design: Design, actuator: str | None = None) -> str:
    """The human-readable answer of ``aselin flutter``."""
    cs = design.control_surface
    if cs is None:
        model = "binary bending-torsion model"
    elif actuator in (None, "spring"):
        model = f"3-DoF model, hinge spring k_beta = {cs.stiffness_per_span:g} N m/rad per m"
    else:
        model = f"3-DoF model, surface driven by the {ACTUATOR_NAMES.get(actuator, actuator)}"
    v_min = float(result.speed[0])
    flutter = _fmt(result.flutter_speed, "m/s")
    if result.flutter is not None:
        flutter += f"  at {result.flutter_frequency_hz:.3f} Hz"
        if result.flutter_speed == v_min and result.unstable_at_v_min:
            flutter += " or lower: unstable already at the lowest swept speed"
    lines = [
        f"{design.source or design.name}: {model}",
        f"sweep {v_min:g} to {result.speed[-1]:g} m/s on {result.speed.size} speeds; "
        "crossings located to 1e-6 relative",
        "",
        f"  flutter speed      {flutter}",
        f"  divergence speed   {_fmt(result.divergence_speed, 'm/s')}",
        "  reversal speed     "
        + ("no control surface" if cs is None else _fmt(result.reversal_speed, "m/s") + " (static, exact)"),
    ]
    if result.unstable_at_start:
        names = ", ".join(f"{p} ({result.mode_labels[p]})" for p in result.unstable_at_start)
        lines.append(f"  WARNING: unstable already at {v_min:g} m/s: mode {names}")
    if design.clearance_speed is not None:
        lines.append(f"  {CLEARANCE_LABEL}           {clearance_verdict(result, design.clearance_speed)}")
    if result.crossings:
        lines += ["", "  crossings", "    speed [m/s]  frequency [Hz]  mode            kind"]
        for c in result.crossings:
            mode = f"{c.mode} ({result.mode_labels[c.mode]})"
            lines.append(f"    {c.speed:11.3f}  {c.frequency_hz:14.3f}  {mode:<14}  {c.kind}")
    return "\n".join(lines)


def _load(args: argparse.Namespace, path: str | None = None) -> Design:
    """The design file ``path`` (default: the DESIGN argument) with the command's overrides."""
    overrides: dict[str, object] = dict(parse_override(text) for text in args.set)
    for flag, key in (("v_min", "sweep.v_min"), ("v_max", "sweep.v_max"), ("n", "sweep.n")):
        value = getattr(args, flag, None)
        if value is not None:
            overrides[key] = value
    return load_design(args.design if path is None else path, overrides or None)


def _cmd_flutter(args: argparse.Namespace) -> int:
    design = _load(args)
    result = flutter_sweep(design, actuator=args.actuator)
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
    else:
        print(flutter_table(result, design, args.actuator or design.actuator))
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from aselin.analysis.gust import gust_response

    design = _load(args)
    if args.csv is not None:
        check_csv_target(args.csv, [args.design], key="--csv")
    if args.nonlinear:
        return _simulate_nonlinear(args, design)
    result = gust_response(
        design,
        args.speed,
        actuator=args.actuator,
        amplitude=args.gust_amplitude,
        length=args.gust_length,
        t_end=args.t_end,
    )
    if args.csv is not None:
        write_csv(args.csv, result.to_csv(), [args.design], key="--csv")
    if args.json:
        print(json.dumps(result.to_json()))
    else:
        p = result.peaks
        print(
            f"{design.source or design.name}: {result.actuator} hinge at V = {result.speed:g} m/s, "
            f"1-cosine gust w_0 = {result.amplitude:g} m/s, L_g = {result.length:g} m, "
            f"{result.t[-1]:g} s simulated (linear)\n"
            f"  peak z_tip      {p.z_tip * 1e3:+.3f} mm (down)\n"
            f"  peak theta_tip  {np.degrees(p.theta_tip):+.4f} deg (nose up)\n"
            f"  peak beta       {np.degrees(p.beta):+.4f} deg (trailing edge down)"
            + (
                f"\n  WARNING: the linear model is unstable at {result.speed:g} m/s: the response grows without "
                "bound and these peaks are only those of the simulated time"
                if result.linearly_unstable
                else ""
            )
            + (f"\n  time histories written to {args.csv}" if args.csv else "")
        )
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

    kinds = STAND_ALONE_KINDS if args.actuator == "both" else (args.actuator,)
    result = dynamic_stiffness(_load(args), kinds)
    print(json.dumps(result.to_json()) if args.json else stiffness_table(result))
    return 0


def damper_table(result: DamperResult) -> str:
    """The damper curve and the minimum damper, for ``aselin damper``."""

    def speed(v: float) -> str:
        return f"none below {result.v_max:g} m/s" if not np.isfinite(v) else f"{v:.2f} m/s"

    lines = [
        f"failed EMA, {result.failure_label}: flutter speed against the hinge damper D",
        f"  required ({CLEARANCE_LABEL})   {result.required_speed:.2f} m/s",
        f"  no damper             {speed(result.undamped_flutter_speed)}",
    ]
    if result.achievable:
        below = "" if result.below_fails is None else f", with 0.9 x it: {'un' * result.below_fails}stable"
        lines.append(
            f"  minimum damper        {result.min_damper:.4g} N m s/rad "
            f"(flutter {speed(result.min_damper_flutter_speed)}); "
            f"eigenvalues stable up to {CLEARANCE_LABEL}: {'yes' if result.confirmed else 'NO'}{below}"
        )
    else:
        lines.append(
            f"  NOT ACHIEVABLE: no damper up to {result.dampers[-1]:g} N m s/rad keeps the model flutter free up to "
            f"{CLEARANCE_LABEL}; the best flutter speed reached is {speed(result.best_speed)}"
        )
    shape = "monotonic" if result.monotonic else "not monotonic"
    low_d, low_v = result.lowest
    if low_v < result.undamped_flutter_speed:
        shape += f": a little damping is worse than none (lowest {speed(low_v)} at D = {low_d:.3g} N m s/rad)"
    lines.append(f"  the curve is {shape}")
    lines += ["", "    damper [N m s/rad]   flutter speed"]
    lines += [f"    {d:18.4g}   {speed(v)}" for d, v in zip(result.dampers, result.flutter_speeds, strict=True)]
    return "\n".join(lines)


def _cmd_damper(args: argparse.Namespace) -> int:
    from aselin.analysis.damper import damper_design

    result = damper_design(_load(args))
    print(json.dumps(result.to_json()) if args.json else damper_table(result))
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    def progress(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    inputs = [args.design] if args.compare is None else list(args.compare)
    check_report_dir(args.out, inputs, key="--out")
    if args.compare is not None:
        from aselin.report.compare import write_comparison

        a, b = (_load(args, path) for path in args.compare)
        out = write_comparison(a, b, Path(args.out), progress=progress)
        print(f"comparison written to {out}", file=sys.stderr)
        return 0
    from aselin.report import write_report

    out = write_report(_load(args), Path(args.out), progress=progress)
    print(f"report written to {out}", file=sys.stderr)
    return 0


def _add_design_arguments(parser: argparse.ArgumentParser, sweep_flags: bool, *, optional: bool = False) -> None:
    parser.add_argument("design", nargs="?" if optional else None, help="design file (TOML)")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a design key by its dotted path, e.g. --set control_surface.stiffness_per_span=1e5",
    )
    if sweep_flags:
        parser.add_argument("--v-min", dest="v_min", type=_number(AIRSPEED), metavar="X", help="lowest airspeed [m/s]")
        parser.add_argument(
            "--v-max", dest="v_max", type=_number(FLIGHT_SPEED), metavar="Y", help="highest airspeed [m/s]"
        )
        parser.add_argument(
            "--n", type=_count(3, MAX_SWEEP_POINTS), metavar="N", help="number of airspeeds on the grid"
        )


def _simulate_nonlinear(args: argparse.Namespace, design: Design) -> int:
    from aselin.sim.freeplay import simulate_freeplay

    amplitude = args.gust_amplitude
    if amplitude is None and args.beta0_deg is None and design.gust is not None:
        amplitude = design.gust.amplitude
    result = simulate_freeplay(
        design,
        args.speed,
        actuator=args.actuator,
        beta0=float(np.radians(args.beta0_deg or 0.0)),
        gust_amplitude=amplitude,
        gust_length=args.gust_length,
        t_end=NONLINEAR_T_END if args.t_end is None else args.t_end,
        saturate=args.limits,
    )
    lco = result.lco
    if args.csv is not None:
        write_csv(args.csv, result.to_csv(), [args.design], key="--csv")
    if args.json:
        print(json.dumps(result.to_json()))
    else:
        freq = "none (died out)" if lco.frequency_hz is None else f"{lco.frequency_hz:.3f} Hz"
        print(
            f"{design.source or design.name}: nonlinear, {result.actuator} hinge with {design.freeplay.gap_deg:g} deg "
            f"freeplay at V = {result.speed:g} m/s, {result.t[-1]:g} s, {result.switches.size} gap switchings\n"
            f"  settled cycle: A/delta = {lco.amplitude_ratio:.4f} ({lco.amplitude_deg:.4f} deg), {freq}"
            + ("" if lco.settled else " (not settled)")
            + (
                ""
                if result.limit_use is None
                else f"\n  EMA peak current demand {100 * result.limit_use[0]:.0f} % of its limit, "
                f"peak speed demand {100 * result.limit_use[1]:.0f} % of its limit"
                + (
                    (" (the limits were applied)" if result.saturated else " -- limits NOT applied (--no-limits)")
                    if result.limits_reached
                    else ""
                )
            )
        )
    return 0


def _cmd_lco(args: argparse.Namespace) -> int:
    from aselin.analysis.lco import lco_analysis

    design = _load(args)
    result = lco_analysis(design, actuator=args.actuator, speeds=args.speeds)
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
        return 0
    lines = [
        f"{design.source or design.name}: {result.actuator} hinge, freeplay {result.gap_deg:g} deg, "
        f"linear flutter {_fmt(result.linear_flutter_speed, 'm/s')}",
        f"  LCO onset {_fmt(result.onset_speed, 'm/s')}; amplitude ratio A/delta of the relative rotation",
        "    speed [m/s]   A/delta   A [deg]   frequency [Hz]   stable",
    ]
    unstable = set(result.unstable_speeds)
    for v in result.speeds:
        here = [p for p in result.points if p.speed == v]
        if float(v) in unstable:
            lines.append(f"    {v:11.2f}  linear model unstable here: any large enough motion grows, no bounded cycle")
        elif not here:
            lines.append(f"    {v:11.2f}  no cycle")
        for p in here:
            amp = "-" if p.amplitude_deg is None else f"{p.amplitude_deg:.4f}"
            lines.append(
                f"    {p.speed:11.2f}  {p.amplitude_ratio:8.4f}  {amp:>8}  {p.frequency_hz:15.3f}   {p.stable}"
            )
    print("\n".join(lines))
    return 0


def _cmd_validate_lco(args: argparse.Namespace) -> int:
    from aselin.sim.validation import validate_lco

    result = validate_lco(_load(args), actuator=args.actuator)
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
        return 0

    def pct(x: float | None) -> str:
        return "-" if x is None else f"{100 * x:+.1f} %"

    def size(x: float | None) -> str:
        return "-" if x is None else f"{100 * x:.1f} %"

    lines = [
        f"DF against nonlinear simulation ({result.t_end:g} s from beta0 = 2, 4, 8, 16 delta; largest settled cycle), "
        f"{result.df.actuator} hinge, "
        f"{result.df.gap_deg:g} deg freeplay",
        "    speed [m/s]  DF A/delta  sim A/delta  DF f [Hz]  sim f [Hz]  amplitude err  frequency err",
    ]
    for p in result.points:

        def num(x: float | None, fmt: str) -> str:
            return "-" if x is None else format(x, fmt)

        lines.append(
            f"    {p.speed:11.2f}  {num(p.df_amplitude_ratio, '10.4f')}  "
            f"{p.sim_amplitude_ratio:10.4f}{' *'[not p.settled]}  "
            f"{num(p.df_frequency_hz, '9.3f')}  {num(p.sim_frequency_hz, '10.3f')}  {pct(p.amplitude_error):>13}  "
            f"{pct(p.frequency_error):>13}"
        )
    lines.append(
        f"  largest errors (magnitude): amplitude {size(result.max_amplitude_error)}, "
        f"frequency {size(result.max_frequency_error)}"
    )
    if not all(p.settled for p in result.points):
        lines.append(f"  * no start settled within {result.t_end:g} s: the last window of a transient, not compared")
    print("\n".join(lines))
    return 0


def _add_actuator_argument(parser: argparse.ArgumentParser, *, failed: bool = True) -> None:
    """--actuator; ``failed``: the failed EMA too (not where freeplay is modelled)."""
    parser.add_argument(
        "--actuator",
        choices=ACTUATOR_KINDS if failed else FREEPLAY_KINDS,
        help="what holds the surface (default: [hinge] actuator)",
    )


class _Parser(argparse.ArgumentParser):
    """argparse with its errors on one line (argparse alone prints the usage first)."""

    def error(self, message: str):
        self.exit(EXIT_INPUT_ERROR, f"{self.prog}: {message} (see {self.prog} --help)\n")


def _float_flag(check: Callable[[float], str | None], suffix: str = "") -> Callable[[str], float]:
    """An argparse type: a finite number that ``check`` accepts (``suffix`` follows its message)."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = None
        expected = "a finite number" if value is None else check(value)
        if expected is not None:
            raise argparse.ArgumentTypeError(f"got {text!r}, expected {expected}{suffix}")
        return value

    return parse


def _number(bound: Bound) -> Callable[[str], float]:
    """An argparse type: a finite number within ``bound``."""
    return _float_flag(bound.check)


def _count(low: int, high: int) -> Callable[[str], int]:
    """An argparse type: an integer from ``low`` to ``high``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or not low <= value <= high:
            raise argparse.ArgumentTypeError(f"got {text!r}, expected an integer from {low} to {high:,}")
        return value

    return parse


def _design_field(section: str, name: str) -> Callable[[str], float]:
    """An argparse type checked like the design key ``section.name`` (same range, same unit)."""
    spec = next(f for f in dataclasses.fields(SECTIONS[section][0]) if f.name == name)
    return _float_flag(spec.metadata["check"], f" [{spec.metadata['unit']}] (as {section}.{name})")


def _speeds(text: str) -> np.ndarray:
    """An argparse type: comma-separated airspeeds [m/s]."""
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"got {text!r}, expected comma-separated airspeeds [m/s]") from None
    try:
        return check_speeds("--speeds", values)
    except InputError as err:
        raise argparse.ArgumentTypeError(err.detail) from None


def _json_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print only JSON on stdout")


def _add_simulate(sub) -> None:
    p = sub.add_parser("simulate", help="linear response to the 1-cosine gust at one airspeed")
    _add_design_arguments(p, sweep_flags=False)
    p.add_argument("--speed", type=_number(AIRSPEED), required=True, metavar="V", help="airspeed [m/s]")
    _add_actuator_argument(p)
    p.add_argument(
        "--gust-amplitude",
        type=_design_field("gust", "amplitude"),
        metavar="W",
        help="gust amplitude w_0 [m/s] (default: [gust])",
    )
    p.add_argument(
        "--gust-length", type=_design_field("gust", "length"), metavar="L", help="gust length L_g [m] (default: [gust])"
    )
    p.add_argument(
        "--t-end",
        type=_number(T_END),
        metavar="T",
        help=f"simulated time [s] (default: max(5, 4 L_g/V); {NONLINEAR_T_END:g} with --nonlinear)",
    )
    _json_flag(p)
    p.add_argument("--csv", metavar="FILE", help="also write the time histories as CSV")
    p.add_argument("--nonlinear", action="store_true", help="with the hinge freeplay of [freeplay] (gap > 0)")
    p.add_argument(
        "--beta0-deg",
        type=_number(BETA0_DEG),
        metavar="X",
        help="initial surface rotation [deg] (with --nonlinear)",
    )
    p.add_argument(
        "--no-limits",
        dest="limits",
        action="store_false",
        help="EMA with --nonlinear: keep its current and speed commands unlimited (linear loops)",
    )
    p.set_defaults(run=_cmd_simulate, subparser=p)


def _add_report(sub) -> None:
    p = sub.add_parser("report", help="write the report (PNG and SVG figures, index.html, summary.json)")
    _add_design_arguments(p, sweep_flags=False, optional=True)
    p.add_argument(
        "--compare",
        nargs=2,
        metavar=("A", "B"),
        help="instead of DESIGN: the reports of two design files and their comparison (--set applies to both)",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="report directory, replaced atomically")
    p.set_defaults(run=_cmd_report, subparser=p)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="aselin", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("flutter", help="flutter, divergence and reversal speeds of a design")
    _add_design_arguments(p, sweep_flags=True)
    _add_actuator_argument(p)
    _json_flag(p)
    p.set_defaults(run=_cmd_flutter, subparser=p)

    _add_simulate(sub)

    p = sub.add_parser("lco", help="limit cycles of the hinge freeplay by describing function")
    _add_design_arguments(p, sweep_flags=False)
    _add_actuator_argument(p, failed=False)
    p.add_argument(
        "--speeds", type=_speeds, metavar="A,B,C", help=f"exactly these airspeeds [m/s] (at most {MAX_SPEEDS:,})"
    )
    _json_flag(p)
    p.set_defaults(run=_cmd_lco, subparser=p)

    p = sub.add_parser("validate-lco", help="describing function against nonlinear simulation at 8 speeds")
    _add_design_arguments(p, sweep_flags=False)
    _add_actuator_argument(p, failed=False)
    _json_flag(p)
    p.set_defaults(run=_cmd_validate_lco, subparser=p)

    p = sub.add_parser("loops", help="design (or check) the EMA speed and position loops")
    _add_design_arguments(p, sweep_flags=False)
    _json_flag(p)
    p.set_defaults(run=_cmd_loops, subparser=p)

    p = sub.add_parser("stiffness", help="dynamic stiffness S(jw) of the EMA and/or SHA")
    _add_design_arguments(p, sweep_flags=False)
    p.add_argument("--actuator", choices=[*STAND_ALONE_KINDS, "both"], default="both")
    _json_flag(p)
    p.set_defaults(run=_cmd_stiffness, subparser=p)

    p = sub.add_parser("damper", help="failed EMA: flutter speed against the hinge damper, and the minimum damper")
    _add_design_arguments(p, sweep_flags=False)
    _json_flag(p)
    p.set_defaults(run=_cmd_damper, subparser=p)

    _add_report(sub)
    return parser


def _usage_errors(args: argparse.Namespace) -> str | None:
    """Flags that the command line combines wrongly: argparse's own error, before any design is read."""
    if args.command == "simulate":
        if not args.nonlinear:
            if args.beta0_deg is not None:
                return "argument --beta0-deg: an initial surface rotation needs --nonlinear"
            if not args.limits:
                return "argument --no-limits: the actuator limits are only simulated with --nonlinear"
            if args.speed == 0:
                return "argument --speed: got 0.0, expected a positive airspeed [m/s]: the gust is carried by the flow"
        elif args.actuator is not None and args.actuator not in FREEPLAY_KINDS:
            return f"argument --actuator: got {args.actuator!r}, expected 'spring', 'ema' or 'sha' with --nonlinear"
    if args.command == "report" and (args.design is None) == (args.compare is None):
        return "expected a DESIGN file or --compare A B, exactly one of them"
    return None


def main(argv: Sequence[str] | None = None) -> int:
    """Run one subcommand; the exit status: 0, or 2 for bad input. Ctrl-C propagates to the console
    script (:mod:`aselin._console`), which prints one line and exits 130."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        misuse = _usage_errors(args)
        if misuse:
            args.subparser.error(misuse)
    except SystemExit as stop:  # argparse: --help (0) or a bad flag (2, one line already printed)
        return int(stop.code or 0)
    try:
        with warnings.catch_warnings():
            # numpy's overflow warnings from a model driven past its range: the check that follows
            # turns the result into the one-line error
            warnings.simplefilter("ignore", RuntimeWarning)
            return args.run(args)
    except InputError as err:
        if isinstance(err, DesignError) and err.source is None:  # an analysis, about the design as a whole
            err = err.within(source=args.design or " / ".join(getattr(args, "compare", None) or []) or None)
        elif err.key in FLAGS:  # a library argument the command line gave
            err = InputError(FLAGS[err.key], err.detail, err.source)
        print(f"aselin: {err}", file=sys.stderr)
        return EXIT_INPUT_ERROR


if __name__ == "__main__":
    sys.exit(main())
