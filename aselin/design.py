"""Design files: TOML mapped strictly onto frozen, validated dataclasses.

A design file has one table per section (``[wing]``, ``[aero]``, ...). Every key of a
section is a field of the section's dataclass; an unknown, missing or mistyped key, or a
value outside its physical range, raises :class:`DesignError` naming the file, the key
path, the value and what was expected. Values are SI (radians, metres, newtons, seconds).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import tomllib
import types
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = [
    "Aero",
    "ControlSurface",
    "Design",
    "DesignError",
    "Sweep",
    "Wing",
    "load_design",
    "parse_override",
]


class DesignError(ValueError):
    """A design file, or an override of one, that cannot describe a physical wing.

    Parameters
    ----------
    key
        Dotted key path (``"wing.chord"``), or ``None`` for a whole-file problem.
    detail
        What is wrong, with the offending value and what was expected.
    source
        The file (and override) the value came from, filled in by the loader.
    """

    def __init__(self, key: str | None, detail: str, source: str | None = None):
        self.key = key
        self.detail = detail
        self.source = source
        super().__init__(str(self))

    def __str__(self) -> str:
        parts = [p for p in (self.source, self.key, self.detail) if p]
        return ": ".join(parts)

    def within(self, section: str | None = None, source: str | None = None) -> DesignError:
        """The same error with its key prefixed by ``section`` and its source set."""
        key = self.key
        if section is not None:
            key = f"{section}.{key}" if key else section
        return DesignError(key, self.detail, source if source is not None else self.source)


# --- field checks ---------------------------------------------------------------------


def _number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def positive(value: float) -> str | None:
    return None if value > 0 else "a positive number"


def nonnegative(value: float) -> str | None:
    return None if value >= 0 else "a number >= 0"


def nonpositive(value: float) -> str | None:
    return None if value <= 0 else "a number <= 0 (a damping derivative; positive would feed energy in)"


def chord_fraction(value: float) -> str | None:
    return None if 0 < value < 1 else "a fraction of the chord strictly between 0 and 1"


def at_least(minimum: int) -> Callable[[int], str | None]:
    def check(value: int) -> str | None:
        return None if value >= minimum else f"an integer >= {minimum}"

    return check


def _spec(unit: str, doc: str, check: Callable[[Any], str | None] | None = None, **kwargs: Any):
    """A dataclass field carrying its unit, its one-line meaning and its range check."""
    return field(metadata={"unit": unit, "doc": doc, "check": check}, **kwargs)


def _describe(value: object) -> str:
    """A value as it is written in TOML."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, str) else str(value)


def _validate_fields(obj: object) -> None:
    """Run the range check of every field of a section; raise on the first failure."""
    for f in dataclasses.fields(obj):
        check = f.metadata.get("check")
        value = getattr(obj, f.name)
        if check is None or value is None:
            continue
        expected = check(value)
        if expected is not None:
            unit = f.metadata.get("unit")
            unit_text = f" [{unit}]" if unit and unit != "-" else ""
            raise DesignError(f.name, f"got {_describe(value)}, expected {expected}{unit_text}")


class _Section:
    """Validation shared by every section dataclass."""

    def __post_init__(self) -> None:
        _validate_fields(self)


# --- sections -------------------------------------------------------------------------


@dataclass(frozen=True)
class Wing(_Section):
    """Uniform rectangular cantilever wing (shared/DESIGN.md §1)."""

    semi_span: float = _spec("m", "semi-span s, root to tip", positive)
    chord: float = _spec("m", "chord c", positive)
    elastic_axis: float = _spec("-", "elastic (flexural) axis x_f / c from the leading edge", chord_fraction)
    mass_axis: float = _spec("-", "mass axis x_m / c from the leading edge", chord_fraction)
    mass_per_area: float = _spec("kg/m^2", "mass per unit area m (uniform)", positive)
    EI: float = _spec("N m^2", "bending rigidity", positive)
    GJ: float = _spec("N m^2", "torsional rigidity", positive)

    def __post_init__(self) -> None:
        super().__post_init__()
        if abs(self.mass_axis - 0.5) > 1e-12:
            raise DesignError(
                "mass_axis",
                f"got {self.mass_axis}, expected 0.5: only a uniform mass per unit area "
                "(mass axis at mid-chord) is implemented",
            )


@dataclass(frozen=True)
class Aero(_Section):
    """Strip-theory aerodynamics with the simplified unsteady damping derivatives."""

    rho: float = _spec("kg/m^3", "air density", positive)
    lift_slope: float = _spec("1/rad", "section lift-curve slope a_w (2π for thin aerofoil theory)", positive)
    Mthetadot: float = _spec("-", "pitch damping derivative (0 gives quasi-steady aerodynamics)", nonpositive)
    Mbetadot: float | None = _spec(
        "-", "control damping derivative; required with [control_surface]", nonpositive, default=None
    )
    aerodynamic_damping: bool = _spec(
        "-", "false drops the whole ρV B q̇ aerodynamic damping term (seed fig. B.0.4)", default=True
    )


@dataclass(frozen=True)
class ControlSurface(_Section):
    """Full-span trailing-edge control surface held by a distributed torsional spring."""

    hinge: float = _spec("-", "hinge line x_h / c from the leading edge", chord_fraction)
    stiffness_per_span: float = _spec("N m/rad/m", "hinge spring k_β per metre of span", positive)


@dataclass(frozen=True)
class Sweep(_Section):
    """Airspeed grid of the flutter sweep; crossings are then refined between grid points."""

    v_min: float = _spec("m/s", "lowest airspeed", nonnegative)
    v_max: float = _spec("m/s", "highest airspeed", positive)
    n: int = _spec("-", "number of airspeeds on the grid", at_least(3))

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.v_min >= self.v_max:
            raise DesignError("v_min", f"got {self.v_min}, expected less than v_max = {self.v_max} [m/s]")


# Section name -> (dataclass, required). The order is the order of the file and the README.
SECTIONS: dict[str, tuple[type, bool]] = {
    "wing": (Wing, True),
    "aero": (Aero, True),
    "control_surface": (ControlSurface, False),
    "sweep": (Sweep, True),
}


@dataclass(frozen=True)
class Design:
    """A validated design: the wing, its aerodynamics, its control surface and the sweep.

    ``control_surface`` is ``None`` for the binary bending–torsion model.
    """

    wing: Wing
    aero: Aero
    sweep: Sweep
    control_surface: ControlSurface | None = None
    name: str = "design"
    source: str | None = None

    def __post_init__(self) -> None:
        cs = self.control_surface
        if cs is None:
            return
        if self.aero.Mbetadot is None:
            raise DesignError("aero.Mbetadot", "missing, expected a number <= 0 (required with [control_surface])")
        if cs.hinge <= self.wing.elastic_axis:
            raise DesignError(
                "control_surface.hinge",
                f"got {cs.hinge}, expected a hinge aft of the elastic axis "
                f"(wing.elastic_axis = {self.wing.elastic_axis})",
            )

    @property
    def has_control_surface(self) -> bool:
        return self.control_surface is not None

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """The design as the nested tables of a design file (absent sections left out)."""
        out: dict[str, dict[str, Any]] = {}
        for section in SECTIONS:
            value = getattr(self, section)
            if value is not None:
                out[section] = {k: v for k, v in dataclasses.asdict(value).items() if v is not None}
        return out

    def with_values(self, overrides: Mapping[str, object]) -> Design:
        """A new design with dotted-key overrides applied and validated like a file."""
        return _build(self.to_dict(), overrides, name=self.name, source=self.source)

    def without_control_surface(self) -> Design:
        """The binary bending–torsion model of the same wing."""
        return dataclasses.replace(self, control_surface=None)


# --- loading --------------------------------------------------------------------------


def _coerce(annotation: Any, value: object) -> tuple[bool, object, str]:
    """Fit ``value`` to a field annotation: (fits, value as stored, the annotation's plain name).

    An integer given for a float field is stored as a float; ``true`` is never a number.
    """
    options = typing.get_args(annotation) if isinstance(annotation, types.UnionType) else (annotation,)
    options = tuple(o for o in options if o is not type(None))
    names = {float: "a number", int: "an integer", bool: "true or false", str: "a string"}
    name = " or ".join(names.get(o, str(o)) for o in options)
    for option in options:
        if option is float and _number(value):
            return True, float(value), name
        if option is int and isinstance(value, int) and not isinstance(value, bool):
            return True, value, name
        if option in (bool, str) and isinstance(value, option):
            return True, value, name
    return False, value, name


def _build_section(cls: type, table: object) -> Any:
    if not isinstance(table, dict):
        raise DesignError(None, f"got {_describe(table)}, expected a table")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    types_ = typing.get_type_hints(cls)
    for key in table:
        if key not in fields:
            close = difflib.get_close_matches(key, fields, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise DesignError(key, f"unknown key{hint}, expected one of {', '.join(fields)}")
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        if name not in table:
            if f.default is dataclasses.MISSING:
                expected = _coerce(types_[name], None)[2]
                unit = f.metadata.get("unit")
                raise DesignError(name, f"missing, expected {expected} [{unit}] ({f.metadata.get('doc')})")
            continue
        ok, value, expected = _coerce(types_[name], table[name])
        if not ok:
            raise DesignError(name, f"got {_describe(value)} ({type(value).__name__}), expected {expected}")
        kwargs[name] = value
    return cls(**kwargs)


def _set_dotted(tables: dict[str, Any], key: str, value: object) -> None:
    section, _, name = key.partition(".")
    if section not in SECTIONS:
        close = difflib.get_close_matches(section, SECTIONS, n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise DesignError(key, f"unknown section '{section}'{hint}, expected one of {', '.join(SECTIONS)}")
    if not name or "." in name:
        raise DesignError(key, "expected a key path of the form section.key")
    tables.setdefault(section, {})[name] = value


def _build(
    tables: Mapping[str, Any],
    overrides: Mapping[str, object] | None,
    *,
    name: str,
    source: str | None,
) -> Design:
    tables = {k: dict(v) if isinstance(v, dict) else v for k, v in tables.items()}
    origin = source
    if overrides:
        for key, value in overrides.items():
            try:
                _set_dotted(tables, key, value)
            except DesignError as err:
                raise err.within(source=f"{source} (--set)" if source else "--set") from None
        origin = f"{source} (with --set {', '.join(f'{k}={_describe(v)}' for k, v in overrides.items())})"
    for section in tables:
        if section not in SECTIONS:
            close = difflib.get_close_matches(section, SECTIONS, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise DesignError(section, f"unknown section{hint}, expected one of {', '.join(SECTIONS)}", origin)
    kwargs: dict[str, Any] = {}
    for section, (cls, required) in SECTIONS.items():
        if section not in tables:
            if required:
                raise DesignError(section, "missing section, expected a table", origin)
            continue
        try:
            kwargs[section] = _build_section(cls, tables[section])
        except DesignError as err:
            raise err.within(section, origin) from None
    try:
        return Design(name=name, source=source, **kwargs)
    except DesignError as err:
        raise err.within(source=origin) from None


def load_design(path: str | Path, overrides: Mapping[str, object] | None = None) -> Design:
    """Read and validate a design file.

    Parameters
    ----------
    path
        The TOML design file.
    overrides
        Dotted key paths and values applied on top of the file (``{"sweep.n": 200}``),
        validated like the file.

    Raises
    ------
    DesignError
        For an unreadable file, invalid TOML, or any key or value the design cannot have.
    """
    path = Path(path)
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        reason = err.strerror if isinstance(err, OSError) and err.strerror else str(err)
        raise DesignError(None, f"cannot read the design file ({reason})", source) from None
    try:
        tables = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise DesignError(None, f"invalid TOML ({err})", source) from None
    return _build(tables, overrides, name=path.stem, source=source)


def parse_override(text: str) -> tuple[str, object]:
    """Split ``KEY=VALUE`` from the command line; VALUE is read as a TOML value.

    A VALUE that is not valid TOML (``ema`` rather than ``"ema"``) is taken as a string.
    """
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise DesignError(text, "expected KEY=VALUE with a dotted key path (section.key=value)", "--set")
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    return key, value
