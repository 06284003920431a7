"""A declared configuration key: its unit, bounds and comment on the field of the settings object it
sets, and the one check and message of a value, for a file's tables and command-line options alike.

A settings object (``SheetSettings``, ``SensitivitySettings``, ...) is a frozen dataclass whose
fields are declared with :func:`key`: ``step_mm: float = key(0.5, "mm", "the lengths' step",
low=0, low_open=True)``. :func:`settings_from` reads a table (``[sheet]`` of a file) and the
command line's overrides (``--step-mm``; None: not given, the table's value applies) into the
object, checking every value against its declaration with one message,
``"<label> = <value!r> <reason>"`` where the label is ``"configuration <source>: [section] key"``
or the option (``--step-mm``), the format of every message of ``study.inputs.validation``.

Not pydantic: dataclasses already carry the settings, the declaration is a field's ``metadata``
(no new dependency), and the messages keep the one format the command line's exit code 2 prints.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from study.errors import InputError
from study.model.rules import Rule

__all__ = ["Rule", "key", "declared", "check", "settings_from", "option_label"]


def key(default: Any, unit: str, comment: str, source: str = "", **rule: Any) -> Any:
    """A settings field declared once: its default, unit ("mm", "deg", "-"), comment (what it
    means), source (where the default comes from: practice, a decision, "-" for none;
    docs/configuration.md's tables show both for a key of the file) and :class:`Rule`
    (``low=0, low_open=True``: a positive number)."""
    return dataclasses.field(
        default=default, metadata={"unit": unit, "comment": comment, "source": source, "rule": Rule(**rule)}
    )


def declared(cls: type) -> dict[str, dataclasses.Field]:
    """The declared fields of a settings class, by name (fields without :func:`key` are left out)."""
    return {f.name: f for f in dataclasses.fields(cls) if "rule" in f.metadata}


def check(f: dataclasses.Field, value: Any, label: str) -> Any:
    """``value`` when it holds the declaration of ``f``, else InputError ``"<label> = <value!r>
    <reason>"``."""
    rule = f.metadata["rule"]
    if not rule.holds(value):
        raise InputError(f"{label} = {value!r} {rule.why()}")
    return value


def option_label(name: str) -> str:
    """The command-line option of a field: ``step_mm`` -> ``--step-mm``."""
    return "--" + name.replace("_", "-")


def settings_from(cls: type, section: str, table: Mapping, where: str = "configuration", **overrides: Any):
    """A settings object of class ``cls`` from a ``[section]`` table (a key left out keeps the
    field's default), then the non-None ``overrides`` (the command line's options), every value
    checked against its declaration (:func:`check`), then ``cls.check_together(values, labels)``
    when the class has one (rules between keys). An unknown key of the table is refused, naming
    ``where``; an unknown override is a TypeError (a bug of the caller)."""
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for name in table:
        if name not in fields:
            raise InputError(f"{where}: unknown key [{section}] {name}; known: {', '.join(sorted(fields))}")
    values = {name: table.get(name, f.default) for name, f in fields.items()}
    labels = {name: f"{where}: [{section}] {name}" for name in fields}
    for name, value in overrides.items():
        if name not in fields:
            raise TypeError(f"unknown {section} setting {name!r}")
        if value is not None:
            values[name], labels[name] = value, option_label(name)
    for name, f in declared(cls).items():
        check(f, values[name], labels[name])
    together = getattr(cls, "check_together", None)
    if together is not None:
        together(values, labels)
    return cls(**{name: _as_field(fields[name], v) for name, v in values.items()})


def _as_field(f: dataclasses.Field, v: Any) -> Any:
    """A checked value in its field's type: an integer key's int, a number key's float, a list a
    tuple."""
    rule = f.metadata.get("rule")
    if rule is None:
        return v
    if rule.kind == "integer":
        return int(v)
    if rule.kind == "number":
        return float(v)
    return tuple(v) if isinstance(v, list) else v
