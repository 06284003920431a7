"""Validation of the study configuration: one check per key, one message format for every bad
value, ``"configuration <source>: [section] key = <value> <reason>"`` (an
:class:`~study.errors.InputError`, exit code 2 at the command line), before anything is built.

:func:`validate_config` checks a whole configuration (every section and key known, each value
against :mod:`study.inputs.schema`), :func:`validate_compare` a ``[compare]`` table and
:func:`check_seeds` any list of seeds (the command line's too).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from study.errors import InputError
from study.inputs.designs import bounds_deg
from study.inputs.schema import (
    ALGORITHMS,
    BOUNDS_SECTION,
    CAMPAIGN_STUDIES,
    COMPARE_ALGORITHMS,
    COMPARE_STUDY_KEYS,
    DEFAULT_STUDIES,
    DRIVE_LIMIT_DEFAULT,
    DRIVE_LIMIT_KEY,
    KEYS,
    MODEL_DEFAULTS,
    MODEL_KEYS,
    RULES,
    SECTIONS,
    SPACING_KEY,
    SPEED_KEY,
    STUDIES,
    UNITS,
    VARIANTS,
)
from study.inputs.sheet_settings import SheetSettings
from study.model.metrics import BANDS
from study.model.rules import is_number
from study.model.units import DESIGN_COLUMNS

__all__ = [
    "is_integer",
    "is_number",
    "SEEDS_RULE",
    "check_seeds",
    "validate_config",
    "BOUNDS_RULE",
    "validate_compare",
]

_MISSING = object()


def is_integer(v: Any) -> bool:
    """An integer of the file (not a bool, which Python counts as one)."""
    return isinstance(v, int) and not isinstance(v, bool)


SEEDS_RULE = "must be distinct non-negative integers"


def check_seeds(seeds: Any, label: str) -> tuple[int, ...]:
    """The one rule for a list of seeds (``[campaign] seeds``, ``[compare] seeds``, the command
    line's ``--seeds`` and ``--seed``): at least one, each an integer >= 0, none twice. Raise
    InputError ``"{label} {seeds!r} must be distinct non-negative integers"``."""
    if (
        not isinstance(seeds, (list, tuple))
        or not seeds
        or not all(is_integer(s) and s >= 0 for s in seeds)
        or len(set(seeds)) != len(seeds)
    ):
        raise InputError(f"{label} {seeds!r} {SEEDS_RULE}")
    return tuple(seeds)


def _where(source: str) -> str:
    return f"configuration {source}" if source else "configuration"


class _Checks:
    """The checks of one configuration: each refuses a bad value with one message naming the
    file, the section, the key and the value. ``section`` may name a table inside a table
    (``"compare.engineering"``); a key left out takes ``default``, else is missing."""

    def __init__(self, cfg: Mapping, where: str):
        self.cfg, self.where = cfg, where

    def table(self, section: str) -> Mapping:
        t = self.cfg
        for part in section.split("."):
            t = t.get(part, {}) if isinstance(t, Mapping) else {}
        return t

    def fail(self, section: str, key: str, value: Any, why: str) -> InputError:
        return InputError(f"{self.where}: [{section}] {key} = {value!r} {why}")

    def value(self, section: str, key: str, default: Any = _MISSING) -> Any:
        table = self.table(section)
        if key in table:
            return table[key]
        if default is _MISSING:
            default = MODEL_DEFAULTS.get(section, {}).get(key, _MISSING)
        if default is _MISSING:
            raise InputError(f"{self.where}: missing [{section}] {key}")
        return default

    def declared(self, section: str, key: str, default: Any = _MISSING) -> Any:
        """A key's value checked against its declared rule (``study.inputs.schema.RULES``; a
        table inside a table, ``compare.engineering``, has its section's rules); an integer key
        takes an integer of the file, not 2.0."""
        v = self.value(section, key, default)
        rule = RULES[section.split(".")[0]][key]
        if not rule.holds(v) or (rule.kind == "integer" and not is_integer(v)):
            raise self.fail(section, key, v, rule.why())
        return v

    def declared_all(self, section: str, but: tuple[str, ...] = (), required: tuple[str, ...] = ()) -> None:
        """Every key of ``section`` the file holds that has a declared rule (``RULES``: a model
        section's, the rule of the field it sets; any other key's, its ``schema.DECLARED``
        entry), checked by :meth:`declared` in the schema's order, but ``but`` (which the section
        checks with its own message); a key of ``required`` is checked where the file leaves it
        out too (its default, else "missing"). A new key with a rule of its own needs no line
        here."""
        table = self.table(section)
        for key in RULES.get(section.split(".")[0], {}):
            if (key in table or key in required) and key not in but:
                self.declared(section, key)

    def integer(self, section: str, key: str, least: int, default: Any = _MISSING) -> int:
        v = self.value(section, key, default)
        if not is_integer(v) or v < least:
            raise self.fail(section, key, v, f"must be an integer >= {least}")
        return v

    def number(self, section: str, key: str, why: str = "must be a number", ok=None, default: Any = _MISSING):
        """A finite number, and ``ok(value)`` when given."""
        v = self.value(section, key, default)
        if not is_number(v) or (ok is not None and not ok(v)):
            raise self.fail(section, key, v, why)
        return v

    def positive(self, section: str, key: str, default: Any = _MISSING) -> float:
        """The one "positive finite number" check."""
        v = self.value(section, key, default)
        if not is_number(v) or v <= 0:
            raise self.fail(section, key, v, "must be a positive number")
        return v

    def numbers(self, section: str, key: str, n: int = 5, positive: bool = False) -> np.ndarray:
        v = self.value(section, key)
        if not isinstance(v, list) or len(v) != n or not all(is_number(e) for e in v):
            raise self.fail(section, key, v, f"needs {n} numbers")
        if positive and min(v) <= 0:
            raise self.fail(section, key, v, f"needs {n} positive numbers")
        return np.asarray(v, dtype=float)

    def by_model(self, section: str, key: str, why: str, **others: Any) -> Any:
        """A key of a model section whose rule joins other fields (a window within one turn, the
        planting unit within GP): checked by the model object it sets (its ``validate``, called
        with ``others``), so the rule is written once, in ``study.model``, in its units; ``why`` is
        the message's reason in the file's. A pair must be two numbers, anything else one."""
        v = self.value(section, key)
        cls, keys = MODEL_KEYS[section]
        name, unit = keys[key].field, keys[key].unit
        pair = unit.endswith("pair")
        if (isinstance(v, list) and len(v) == 2 and all(map(is_number, v))) if pair else is_number(v):
            try:
                cls(**{name: UNITS[unit][0](v)}).validate(**others)
                return v
            except ValueError:
                pass
        raise self.fail(section, key, v, why)

    def choice(self, section: str, key: str, options, default: Any = _MISSING, why: str | None = None):
        v = self.value(section, key, default)
        if v not in options:
            raise self.fail(section, key, v, why or f"is unknown; known: {', '.join(map(str, options))}")
        return v

    def flag(self, section: str, key: str, default: Any = _MISSING) -> bool:
        v = self.value(section, key, default)
        if not isinstance(v, bool):
            raise self.fail(section, key, v, "must be true or false")
        return v

    def names(self, section: str, key: str, options, what: str, default: Any = _MISSING) -> list:
        """A list of at least one name (the caller names a name not among ``options``)."""
        v = self.value(section, key, default)
        if not isinstance(v, list) or not v:
            raise self.fail(section, key, v, f"must be a list of {what} out of {', '.join(options)}")
        return v

    def seeds(self, section: str, key: str, default: Any = _MISSING) -> tuple[int, ...]:
        return check_seeds(self.value(section, key, default), f"{self.where}: [{section}] {key} =")


def _check_names(cfg: Mapping, where: str) -> None:
    """Every section and every key known (the tables of a comparison's studies too)."""
    for section, table in cfg.items():
        if section not in SECTIONS:
            raise InputError(f"{where}: unknown section [{section}]; known: {', '.join(SECTIONS)}")
        if not isinstance(table, Mapping):
            raise InputError(f"{where}: [{section}] must be a table")
        tables = [(section, table, KEYS[section])]
        if section == "compare":
            tables += [(f"compare.{s}", table[s], COMPARE_STUDY_KEYS) for s in STUDIES if s in table]
        for name, t, known in tables:
            if not isinstance(t, Mapping):
                raise InputError(f"{where}: [{name}] must be a table")
            for key in t:
                if key not in known:
                    raise InputError(
                        f"{where}: unknown key [{name}] {key}; known: {', '.join(sorted(known))}"
                    )


def validate_config(cfg: Mapping, source: str = "") -> None:
    """Raise InputError naming the first bad setting (file, section, key, value), before any run."""
    where = _where(source)
    _check_names(cfg, where)
    c = _Checks(cfg, where)
    _check_mechanism(c)
    _check_goals(c)
    _check_stages(c)
    _check_acceptance(c)
    _check_dynamics(c)
    _check_spacing(c)
    _check_robustness(c)
    _check_problem(c)
    algorithms = _check_campaign(c)
    _check_search(c, algorithms)
    if "baseline" in cfg:
        c.numbers("baseline", "weights", positive=True)
        c.declared_all("baseline")
    if "compare" in cfg:  # the algorithm comparison (study.experiments.compare)
        validate_compare(cfg["compare"], where)
    if "sheet" in cfg:  # the workshop sheet (study.documents.sheet)
        SheetSettings.from_table(cfg["sheet"], where)
    _check_bounds(c)


#: the rule of one ``[bounds]`` key, by the variable's unit
BOUNDS_RULE = {
    "mm": "must be [lower, upper] in mm with 0 < lower < upper (a length)",
    "deg": "must be [lower, upper] in deg with lower < upper <= lower + 360 (an angle, within one turn)",
}


def _check_bounds(c: _Checks) -> None:
    """[bounds]: each given variable two finite numbers [lower, upper], lower < upper, a length's
    lower bound above 0, an angle's interval within one turn; the defaults (designs.toml) too."""
    table = c.table(BOUNDS_SECTION)
    lb, ub = bounds_deg()
    for k, col in enumerate(DESIGN_COLUMNS):
        unit = col.rsplit("_", 1)[1]
        given = col in table
        v = table[col] if given else [float(lb[k]), float(ub[k])]
        ok = isinstance(v, list) and len(v) == 2 and all(is_number(e) for e in v) and v[0] < v[1]
        ok = ok and (v[0] > 0 if unit == "mm" else v[1] <= v[0] + 360.0)
        if not ok and given:
            raise c.fail(BOUNDS_SECTION, col, v, BOUNDS_RULE[unit])
        if not ok:
            raise InputError(f"bounds of designs.toml (lb, ub): {col} = {v!r} {BOUNDS_RULE[unit]}")


def _check_mechanism(c: _Checks) -> None:
    """[mechanism] (paper 3.1; the spacing instead of the speed, issue 20)."""
    table = c.table("mechanism")
    if SPACING_KEY in table and SPEED_KEY in table:
        raise InputError(f"{c.where}: [mechanism] states both {SPEED_KEY} = {table[SPEED_KEY]!r} and"
                         f" {SPACING_KEY} = {table[SPACING_KEY]!r}: give one of the two")  # fmt: skip
    c.declared_all("mechanism")


def _check_goals(c: _Checks) -> None:
    """[goals] (paper 3.2)."""
    c.declared_all("goals")
    lo, hi = (c.number("goals", k, "must be a number (deg)") for k in ("theta10_min_deg", "theta10_max_deg"))
    if not lo < hi <= lo + 360.0:
        raise c.fail(
            "goals", "theta10_max_deg", hi, f"must lie above theta10_min_deg = {lo} and within one turn of it"
        )
    height = c.value("goals", "height_mm")
    if c.value("goals", "lower_band_mm") >= height:
        raise c.fail("goals", "lower_band_mm", c.value("goals", "lower_band_mm"),
                     f"must be smaller than height_mm = {height}")  # fmt: skip
    c.choice("goals", "bands", BANDS)
    if "min_transmission_deg" in c.table("goals"):
        v = c.value("goals", "min_transmission_deg")
        if not (is_number(v) and 0 < v < 90):
            raise c.fail("goals", "min_transmission_deg", v, "must lie between 0 and 90 deg")


def _check_stages(c: _Checks) -> None:
    """[stages] (paper 4)."""
    anchor = c.value("stages", "anchor")
    if anchor != "lowest" and not is_number(anchor):
        raise c.fail("stages", "anchor", anchor, 'must be "lowest" or a crank angle in deg')
    for key in ("planting_deg", "receiving_deg"):
        c.by_model("stages", key, "needs two offsets [from, to] in deg, from < to, less than a turn apart")
    c.declared_all("stages")


def _check_acceptance(c: _Checks) -> None:
    """[acceptance] (issue 11: practical limits)."""
    c.declared_all("acceptance")  # the height limit in mm, or the factor of the height goal
    c.by_model("acceptance", "hole_depths_mm", "needs two depths [from, to] in mm, 0 < from < to")
    limit = c.value("acceptance", DRIVE_LIMIT_KEY)
    if limit != DRIVE_LIMIT_DEFAULT and not (is_number(limit) and limit > 0):
        raise c.fail("acceptance", DRIVE_LIMIT_KEY, limit, 'must be a positive number (N m) or "paper-x"')


def _check_dynamics(c: _Checks) -> None:
    """[dynamics] (issue 19: the mass model, ``study.model.dynamics.MassModel``)."""
    c.declared_all("dynamics", but=("planting_unit_offset_mm",))
    l10 = c.value("mechanism", "duckbill_length_mm")
    c.by_model("dynamics", "planting_unit_offset_mm", f"must lie within 0..l10 = {l10} mm", l10=float(l10))


def _check_spacing(c: _Checks) -> None:
    """[spacing] (issue 20): adjustable design variables, the coupling's step, the spacings."""
    names = c.names("spacing", "adjustable", DESIGN_COLUMNS, "design variables")
    if any(n not in DESIGN_COLUMNS for n in names) or len(set(names)) != len(names):
        raise c.fail("spacing", "adjustable", names,
                     f"must be distinct design variables out of {', '.join(DESIGN_COLUMNS)}")  # fmt: skip
    c.declared_all("spacing")
    v = c.value("spacing", "spacings_mm")
    if (not isinstance(v, list) or not v or not all(is_number(e) and e > 0 for e in v)
            or len(set(v)) != len(v)):  # fmt: skip
        raise c.fail("spacing", "spacings_mm", v, "must be a list of distinct positive numbers (mm)")
    from study.model.kernel_spacing import SPACING_SEARCH_MM  # the spacings the model judges

    r = c.value("spacing", "range_mm")
    lo, hi = SPACING_SEARCH_MM
    pair = isinstance(r, list) and len(r) == 2 and all(is_number(v) for v in r)
    if not (pair and lo <= r[0] <= r[1] <= hi):
        raise c.fail("spacing", "range_mm", r, f"must be [from, to] with {lo:g} <= from <= to <= {hi:g} (mm)")
    s0 = _configured_spacing(c.table("mechanism"))
    if s0 is not None and not r[0] - 1e-9 <= s0 <= r[1] + 1e-9:
        raise c.fail("spacing", "range_mm", r, f"must hold the configured spacing {s0:g} mm")
    sets = c.value("spacing", "adjustment_sets")

    def one_set(a) -> bool:
        return isinstance(a, list) and bool(a) and len(set(a)) == len(a) and set(a) <= set(DESIGN_COLUMNS)

    if not isinstance(sets, list) or not sets or not all(one_set(a) for a in sets):
        raise c.fail("spacing", "adjustment_sets", sets, "must be a list of lists of distinct design"
                     f" variables out of {', '.join(DESIGN_COLUMNS)}")  # fmt: skip


def _configured_spacing(mechanism: Mapping) -> float | None:
    """The plant spacing [mm] of a ``[mechanism]`` table, or None where it states neither the
    spacing nor the speed, or states them not as positive numbers (its own check says so)."""
    rate = mechanism.get("crank_speed_r_min", MODEL_DEFAULTS["mechanism"]["crank_speed_r_min"])
    v = mechanism.get(SPACING_KEY, mechanism.get(SPEED_KEY, MODEL_DEFAULTS["mechanism"].get(SPEED_KEY)))
    if not (is_number(v) and is_number(rate) and v > 0 and rate > 0):
        return None
    return (
        float(v) if SPACING_KEY in mechanism else float(v) * 60000.0 / float(rate)
    )  # speed_of_spacing inverted


def _check_robustness(c: _Checks) -> None:
    """[robustness] (issue 11: the tolerance Monte Carlo of the recommendation)."""
    c.declared_all("robustness")


def _check_problem(c: _Checks) -> None:
    """[problem]: the crank samples and the compression the algorithms see."""
    c.declared_all("problem", required=("samples",))
    if c.table("problem").get("compress") is not None:
        c.numbers("problem", "compress", positive=True)


def _check_campaign(c: _Checks) -> list[str]:
    """[campaign]: which runs (algorithms, studies, seeds) and the reference points; returns the
    algorithms."""
    algorithms = c.names("campaign", "algorithms", ALGORITHMS, "algorithms")
    for a in algorithms:
        if a not in ALGORITHMS:
            raise InputError(f"{c.where}: unknown algorithm {a!r}; known: {', '.join(ALGORITHMS)}")
    studies = c.names("campaign", "studies", CAMPAIGN_STUDIES, "studies", default=list(DEFAULT_STUDIES))
    if any(s not in CAMPAIGN_STUDIES for s in studies) or len(set(studies)) < len(studies):
        known = ", ".join(CAMPAIGN_STUDIES)
        raise c.fail("campaign", "studies", studies, f"must be a list of studies out of {known}, each once")
    if not any(s in STUDIES for s in studies):
        raise c.fail("campaign", "studies", studies, f"must name {' or '.join(STUDIES)} too (a campaign"
                     " recommends a design from their global fronts)")  # fmt: skip
    c.seeds("campaign", "seeds")
    for key in ("aspiration", "beyond_paper"):
        if key in c.table("campaign"):
            c.numbers("campaign", key)
    return algorithms


def _check_search(c: _Checks, algorithms: list[str]) -> None:
    """[hybrid], the algorithms' sections and [history]: sizes, scales, reference directions."""
    for section in ("hybrid", *ALGORITHMS):  # an algorithm's sizes are required where it runs
        c.declared_all(section, required=("pop_size", "n_gen") if section in ("hybrid", *algorithms) else ())
    for a in algorithms:
        c.choice(a, "variant", VARIANTS, default="plain")
    if "nsga3" in algorithms:
        _check_nsga3(c, n_points=1 + ("beyond_paper" in c.table("campaign")))
    c.declared_all("history", required=("every",))
    ideal, nadir = c.numbers("history", "ideal"), c.numbers("history", "nadir")
    if np.any(nadir <= ideal):
        raise c.fail("history", "nadir", c.value("history", "nadir"),
                     f"must lie above ideal = {ideal.tolist()} in every objective")  # fmt: skip
    c.numbers("hybrid", "scales", positive=True)
    c.flag("hybrid", "start_from_archive", default=False)
    h = c.table("hybrid")
    if h.get("attainment_n_gen", 0) > 0 and h.get("attainment_populations", 0) > 0:
        c.numbers("hybrid", "attainment_scales", positive=True)


def _check_nsga3(c: _Checks, n_points: int) -> None:
    """[nsga3]: its population against its Das-Dennis reference directions (R-NSGA-III: one set
    per reference point, and 5 more)."""
    from pymoo.util.ref_dirs import get_reference_directions

    n_dirs = len(get_reference_directions("das-dennis", 5, n_partitions=c.declared("nsga3", "n_partitions")))
    pop_size = c.value("nsga3", "pop_size")
    if c.value("nsga3", "variant", "plain") == "reference-point":
        expected = n_points * n_dirs + 5
        if pop_size != expected:
            raise c.fail("nsga3", "pop_size", pop_size, f"but R-NSGA-III with {n_points} reference points x"
                         f" {n_dirs} directions + 5 has {expected}")  # fmt: skip
    elif pop_size < n_dirs:
        raise c.fail("nsga3", "pop_size", pop_size, f"is smaller than its {n_dirs} reference directions")


def validate_compare(c: Mapping, where: str = "configuration") -> None:
    """Raise InputError naming the first bad key of a ``[compare]`` table."""
    _check_names({"compare": c}, where)
    k = _Checks({"compare": c}, where)
    k.seeds("compare", "seeds", default=[1])
    k.declared_all("compare")
    algorithms = k.names("compare", "algorithms", COMPARE_ALGORITHMS, "algorithms",
                         default=list(COMPARE_ALGORITHMS))  # fmt: skip
    for a in algorithms:
        if a not in COMPARE_ALGORITHMS:
            raise InputError(
                f"{where}: [compare] unknown algorithm {a!r}; known: {', '.join(COMPARE_ALGORITHMS)}"
            )
    budgets = k.value("compare", "budgets", {})
    if not isinstance(budgets, Mapping):
        raise InputError(f"{where}: [compare.budgets] must be a table")
    for a in budgets:
        if a not in COMPARE_ALGORITHMS:
            raise InputError(f"{where}: [compare.budgets] unknown algorithm {a!r}")
        k.integer("compare.budgets", a, 1)
    for table in [f"compare.{s}" for s in STUDIES if s in c]:
        k.declared_all(table)
        k.seeds(table, "seeds", default=[1])
    studies = k.names("compare", "studies", STUDIES, "studies", default=["paper"])
    if any(s not in STUDIES for s in studies):
        raise k.fail("compare", "studies", studies, f"must be a list out of {', '.join(STUDIES)}")
