"""Physical units for guard expressions and monitored variables: parse a unit, convert to SI, check dimensions.

A :class:`Dim` is a vector of exponents over four base dimensions (length, time, angle, mass). Angle is kept as
its own dimension (SI calls it dimensionless) so that ``10 deg`` cannot be compared with a distance by mistake.
``count``, ``index``, ``bool`` and ``1`` are dimensionless. A unit is written as factors joined by ``*`` or ``/`` with optional integer
exponents: ``m``, ``mm``, ``m/s``, ``m/s^2``, ``deg/s``, ``km/h``, ``N*m``. At most one ``/``; every factor after
it is in the denominator (``kg/m*s`` is ``kg / (m*s)``).
"""

from __future__ import annotations

import math
import re
from typing import NamedTuple

from executive.problems import quoted


class UnitError(ValueError):
    """A unit name or unit string that cannot be read."""


class Dim(NamedTuple):
    """Exponents of length (m), time (s), angle (rad) and mass (kg)."""

    length: int = 0
    time: int = 0
    angle: int = 0
    mass: int = 0

    def __mul__(self, other: object) -> Dim:  # type: ignore[override]
        if not isinstance(other, Dim):
            return NotImplemented
        return Dim(*(a + b for a, b in zip(self, other)))

    def __truediv__(self, other: object) -> Dim:
        if not isinstance(other, Dim):
            return NotImplemented
        return Dim(*(a - b for a, b in zip(self, other)))

    def power(self, n: int) -> Dim:
        return Dim(*(a * n for a in self))

    def __str__(self) -> str:
        return si_name(self)


DIMENSIONLESS = Dim()
LENGTH = Dim(length=1)
TIME = Dim(time=1)
ANGLE = Dim(angle=1)
MASS = Dim(mass=1)


class Unit(NamedTuple):
    """``value_in_si = value * scale``; ``dim`` is the dimension."""

    scale: float
    dim: Dim


UNITS: dict[str, Unit] = {
    "m": Unit(1.0, LENGTH),
    "mm": Unit(1e-3, LENGTH),
    "cm": Unit(1e-2, LENGTH),
    "km": Unit(1e3, LENGTH),
    "s": Unit(1.0, TIME),
    "ms": Unit(1e-3, TIME),
    "h": Unit(3600.0, TIME),
    "Hz": Unit(1.0, Dim(time=-1)),
    "rad": Unit(1.0, ANGLE),
    "deg": Unit(math.pi / 180.0, ANGLE),
    "kg": Unit(1.0, MASS),
    "g": Unit(1e-3, MASS),
    "N": Unit(1.0, Dim(length=1, time=-2, mass=1)),
    "count": Unit(1.0, DIMENSIONLESS),
    "index": Unit(1.0, DIMENSIONLESS),
    "bool": Unit(1.0, DIMENSIONLESS),
}
"""Every unit name the language knows. ``min`` (minute) is left out on purpose: it is the ``min()`` function."""

_BASE_NAMES = ("m", "s", "rad", "kg")
_FACTOR = re.compile(r"\s*([A-Za-z]+)\s*(?:\^\s*(-?\d+))?\s*")
MAX_EXPONENT = 99
"""The largest power a unit factor may have (``m^99``); larger ones are refused, not computed."""


def parse_unit(text: str) -> Unit:
    """Read a unit string (``m/s``, ``mm``, ``count``, ``1``, ``m/s^2``); raises :class:`UnitError`."""
    stripped = text.strip()
    if stripped in ("", "1", "-"):
        return Unit(1.0, DIMENSIONLESS)
    scale, dim = 1.0, DIMENSIONLESS
    divide = False
    pos = 0
    while True:
        match = _FACTOR.match(stripped, pos)
        if match is None:
            raise UnitError(f"cannot read unit {_shown(text)} at {_shown(stripped[pos:])}; expected a unit name "
                            "such as m, s, m/s")
        name, power = match.group(1), match.group(2) or "1"
        unit = lookup_unit(name)
        magnitude = power.lstrip("-").lstrip("0")
        if len(magnitude) > len(str(MAX_EXPONENT)) or int(magnitude or 0) > MAX_EXPONENT:
            raise UnitError(f"unit {_shown(text)}: the power of {name} is too large; expected at most {MAX_EXPONENT}")
        exponent = int(power)
        if divide:
            exponent = -exponent
        try:
            scale *= unit.scale**exponent
        except OverflowError:
            scale = math.inf
        if math.isinf(scale) or scale == 0.0:
            raise UnitError(f"unit {_shown(text)} is out of range: its factor to SI does not fit a float; expected "
                            "smaller powers")
        dim = dim * unit.dim.power(exponent)
        pos = match.end()
        if pos == len(stripped):
            return Unit(scale, dim)
        sep = stripped[pos]
        if sep == "/":
            if divide:
                raise UnitError(f"unit {_shown(text)} has two '/'; expected at most one, e.g. m/s^2")
            divide = True
        elif sep != "*":
            raise UnitError(f"cannot read unit {_shown(text)} at {_shown(stripped[pos:])}; expected '*' or '/' between "
                            "units")
        pos += 1


def _shown(text: str) -> str:
    """``text`` quoted for a message, cut short when long."""
    return quoted(text, 60)


def lookup_unit(name: str) -> Unit:
    unit = UNITS.get(name)
    if unit is None:
        raise UnitError(f"unknown unit {name!r}; expected one of {', '.join(UNITS)}")
    return unit


def si_name(dim: Dim) -> str:
    """The SI spelling of a dimension: ``m``, ``m/s``, ``m/s^2``, ``1/s``; empty for dimensionless."""
    up: list[str] = []
    down: list[str] = []
    for name, exponent in zip(_BASE_NAMES, dim):
        if exponent == 0:
            continue
        part = name if abs(exponent) == 1 else f"{name}^{abs(exponent)}"
        (up if exponent > 0 else down).append(part)
    if not down:
        return "*".join(up)
    return f"{'*'.join(up) or '1'}/{'*'.join(down)}"


def describe_dim(dim: Dim) -> str:
    """For messages: ``m``, ``m/s``, or ``a plain number`` for dimensionless."""
    return si_name(dim) or "a plain number"


def format_quantity(value: float, dim: Dim) -> str:
    """``0.8 m``, ``1.12 m/s``, ``2`` (no unit for dimensionless)."""
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        number = str(int(value))
    else:
        number = f"{value:.4g}"
    name = si_name(dim)
    return f"{number} {name}" if name else number
