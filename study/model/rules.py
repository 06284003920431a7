"""The rules of a declared value, one place for the model and the configuration (issue 29).

A field of a model object (``Mechanism``, ``Goals``, ``Stages``, ``Acceptance``, ``MassModel``) or
of a settings object carries its :class:`Rule` in its metadata (:func:`ruled`); the object checks
its own fields with :func:`check_fields` (a ``ValueError`` naming the field, for a caller of the
model), and the configuration's validator reads the same rule for the file's key that sets the
field, its bounds in the file's units (``study.inputs.schema.RULES``), so that a bound is written
once. Rules between fields (a window within one turn, the planting unit within GP) are the
object's ``validate``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

__all__ = ["Rule", "POSITIVE", "NON_NEGATIVE", "FINITE", "ruled", "check_fields", "is_number"]


def is_number(v: Any) -> bool:
    """A finite number of a file or an option (an integer or a float, not a bool; numpy's too)."""
    try:
        return not isinstance(v, (bool, str)) and math.isfinite(v)
    except TypeError:
        return False


def _integral(v: Any) -> bool:
    return is_number(v) and float(v) == int(v)


@dataclass(frozen=True)
class Rule:
    """What a key's value may be: ``kind`` "number" (finite), "integer" (a whole number), "choice"
    (one of ``choices``) or "names" (a list of distinct names out of ``choices``); a number's bounds
    ``low``, ``high`` (``*_open``: the bound itself is refused); ``ok`` a further test (odd, a power
    of 2); ``reason`` the message's reason, else one said from the bounds."""

    kind: str = "number"
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple = ()
    ok: Callable[[Any], bool] | None = None
    reason: str = ""

    def holds(self, v: Any) -> bool:
        """True when ``v`` is a value of this key."""
        if self.kind == "choice":
            return v in self.choices
        if self.kind == "names":
            names = list(v) if isinstance(v, (list, tuple)) else None
            return bool(names) and len(set(names)) == len(names) and set(names) <= set(self.choices)
        if not (_integral(v) if self.kind == "integer" else is_number(v)):
            return False
        if self.low is not None and (v <= self.low if self.low_open else v < self.low):
            return False
        if self.high is not None and (v >= self.high if self.high_open else v > self.high):
            return False
        return self.ok is None or bool(self.ok(v))

    def why(self) -> str:
        """The reason of the message of a value that does not hold."""
        if self.reason:
            return self.reason
        if self.kind in ("choice", "names"):
            return ("must be " if self.kind == "choice" else "must be distinct names out of ") + ", ".join(
                map(repr, self.choices)
            )
        what = "an integer" if self.kind == "integer" else "a number"
        if self.low is not None and self.high is not None:
            lo, hi = ("(" if self.low_open else "["), (")" if self.high_open else "]")
            return f"must be {what} in {lo}{self.low:g}, {self.high:g}{hi}"
        if self.low is not None:
            return f"must be {what} {'>' if self.low_open else '>='} {self.low:g}"
        if self.high is not None:
            return f"must be {what} {'<' if self.high_open else '<='} {self.high:g}"
        return f"must be {'an integer' if self.kind == 'integer' else 'a finite number'}"


#: a positive finite number
POSITIVE = Rule(low=0, low_open=True, reason="must be a positive number")
#: a finite number, zero or above
NON_NEGATIVE = Rule(low=0, reason="must be a number >= 0")
#: any finite number
FINITE = Rule(reason="must be a finite number")


def ruled(default: Any, rule: Rule) -> Any:
    """A dataclass field with its default and its :class:`Rule` (in the field's own units)."""
    return dataclasses.field(default=default, metadata={"rule": rule})


def check_fields(obj: Any) -> None:
    """Raise ``ValueError`` ``"<Class>.<field> = <value!r> <reason>"`` for the first field of the
    dataclass ``obj`` whose value does not hold its rule (fields without one are not checked)."""
    for f in dataclasses.fields(obj):
        rule = f.metadata.get("rule")
        value = getattr(obj, f.name)
        if rule is not None and not rule.holds(value):
            raise ValueError(f"{type(obj).__name__}.{f.name} = {value!r} {rule.why()}")
