"""Family parameters: declarations, ``NAME=VALUE`` parsing and range checks.

Every length a family takes is a multiple of 0.001, the resolution the world
files are written at, so that what the file holds is exactly what was asked.

>>> p = Param("clearance", 0.5, "free diameter", low=0.0, low_inclusive=False, length=True)
>>> p.parse("0.25", "narrow")
0.25
>>> p.check(0.1234, "narrow")
Traceback (most recent call last):
...
spherebench.errors.UsageError: narrow: parameter clearance=0.1234 has more than 3 decimals (worlds are written to 0.001)
"""

from __future__ import annotations

import math
from dataclasses import KW_ONLY, dataclass
from typing import Any

from spherebench.errors import UsageError, did_you_mean

DECIMALS = 3


@dataclass(frozen=True)
class Param:
    """A family parameter: name, default and meaning, then its type and accepted range (by keyword).

    ``length`` marks a length, which must be a multiple of 0.001.
    """

    name: str
    default: float | int
    doc: str
    _: KW_ONLY
    kind: type = float
    low: float | None = None
    low_inclusive: bool = True
    high: float | None = None
    length: bool = False

    def parse(self, text: str, family: str) -> float | int:
        """``text`` as this parameter's type, checked (UsageError otherwise)."""
        try:
            value = self.kind(text.strip())
        except ValueError:
            kind = "a whole number" if self.kind is int else "a number"
            raise UsageError(f"{family}: parameter {self.name} must be {kind}, got {text!r}") from None
        return self.check(value, family)

    def check(self, value: Any, family: str) -> float | int:
        """``value`` if it is in range (UsageError otherwise)."""
        if self.kind is float and not math.isfinite(value):
            raise UsageError(f"{family}: parameter {self.name} must be finite, got {value!r}")
        if self.low is not None and (value < self.low or (value == self.low and not self.low_inclusive)):
            op = ">=" if self.low_inclusive else ">"
            raise UsageError(f"{family}: parameter {self.name} must be {op} {self.low:g}, got {value!r}")
        if self.high is not None and value > self.high:
            raise UsageError(f"{family}: parameter {self.name} must be <= {self.high:g}, got {value!r}")
        if self.length and abs(value - round(value, DECIMALS)) > 1e-9:
            raise UsageError(
                f"{family}: parameter {self.name}={value!r} has more than {DECIMALS} decimals "
                f"(worlds are written to 0.001)"
            )
        return round(value, DECIMALS) if self.length else value

    def describe_range(self) -> str:
        """The accepted range in interval notation, e.g. ``(0, 10]``."""
        low = "(-inf" if self.low is None else f"{'[' if self.low_inclusive else '('}{self.low:g}"
        high = "inf)" if self.high is None else f"{self.high:g}]"
        return f"{low}, {high}"


def above(value: float, limit: float) -> bool:
    """``value > limit``, but not for a limit missed by floating-point rounding (7.9 against 7.8999999999999995)."""
    return value > limit + 1e-9


def rim_param() -> Param:
    """The safety rim every family takes (the paper's worlds use 0.3)."""
    return Param("rim", 0.3, "safety rim of the world (safety_rim)", low=0.0, high=1.0, length=True)


def resolve(family: str, params: tuple[Param, ...], assignments: list[str] | None) -> dict[str, Any]:
    """Every parameter of ``family``, defaults filled in, from ``--param NAME=VALUE`` items.

    Returns the values in declaration order; UsageError for a malformed item, an
    unknown or repeated name, or a value out of range.
    """
    known = {p.name: p for p in params}
    given: dict[str, Any] = {}
    for item in assignments or []:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name or not text.strip():
            raise UsageError(f"--param {item!r}: expected NAME=VALUE, e.g. {params[0].name}={params[0].default}")
        if name not in known:
            hint = did_you_mean(name, known)
            raise UsageError(f"{family}: unknown parameter {name!r}{hint}; its parameters are {', '.join(known)}")
        if name in given:
            raise UsageError(f"{family}: parameter {name} is given twice")
        given[name] = known[name].parse(text, family)
    return {p.name: given.get(p.name, p.default) for p in params}
