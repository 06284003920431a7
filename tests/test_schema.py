"""The configuration's schema (issue 29 item 1, "One schema") against the shipped data/study.toml,
the tables of docs/configuration.md and the validator: every key declared once, shipped and
documented with the same unit and default, and every numeric key's bad value refused with one
message naming the section, the key and the value."""

import dataclasses
import math
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from checkout_tools import tool

from study.errors import InputError
from study.experiments.compare import CompareSettings
from study.experiments.sensitivity import SensitivitySettings
from study.inputs import schema
from study.inputs.config import load_config
from study.inputs.keys import declared, option_label
from study.inputs.schema import (
    COMPARE_ALGORITHMS,
    COMPARE_STUDY_KEYS,
    KEY_UNITS,
    KEYS,
    MODEL_KEYS,
    NOT_SHIPPED,
    RULES,
    SECTIONS,
    UNITS,
    declaration,
)
from study.inputs.sheet_settings import SheetSettings
from study.model.units import DESIGN_COLUMNS

ROOT = Path(__file__).parents[1]
SHIPPED_PATH = ROOT / "data" / "study.toml"
SHIPPED = tomllib.loads(SHIPPED_PATH.read_text())
DOC = (ROOT / "docs" / "configuration.md").read_text()
configuration = tool("configuration_tables")


# ---------------------------------------------------------------- the shipped file


def test_every_shipped_key_is_declared_and_every_declared_key_shipped():
    assert set(SHIPPED) == set(SECTIONS)
    for section in SECTIONS:
        shipped = set(SHIPPED[section])
        assert shipped <= set(KEYS[section]), f"[{section}] keys the schema does not declare"
        left_out = {k for s, k in NOT_SHIPPED if s == section}
        assert set(KEYS[section]) - shipped == left_out, f"[{section}] declared keys the file leaves out"
        assert set(KEY_UNITS[section]) == set(KEYS[section]), f"[{section}] keys without a unit"
    for study in set(SHIPPED["compare"]) & {"paper", "engineering"}:
        assert set(SHIPPED["compare"][study]) <= set(COMPARE_STUDY_KEYS)
    assert set(SHIPPED["compare"]["budgets"]) <= set(COMPARE_ALGORITHMS)


def test_the_settings_defaults_are_the_shipped_values():
    """A dataclass default equals the shipped file's value, or the difference is intended (and
    commented at the field): CompareSettings' de_share (None, the study's own split)."""
    assert dataclasses.asdict(SheetSettings()) == SHIPPED["sheet"]
    for f in dataclasses.fields(SheetSettings):
        assert KEY_UNITS["sheet"][f.name] == f.metadata["unit"]
    default = CompareSettings()
    for key in ("budget", "every", "goal_attainment_maxiter"):
        assert getattr(default, key) == SHIPPED["compare"][key], key
    assert list(default.seeds) == SHIPPED["compare"]["seeds"]
    assert default.de_share is None and SHIPPED["compare"]["de_share"] == 0.6  # intended, commented


def test_every_declared_settings_field_has_unit_comment_and_rule():
    for cls in (SheetSettings, SensitivitySettings):
        fields = declared(cls)
        assert fields, cls
        for name, f in fields.items():
            assert f.metadata["unit"] and f.metadata["comment"], (cls.__name__, name)
            assert f.metadata["rule"].holds(f.default), (cls.__name__, name, f.default)


# ---------------------------------------------------------------- the documentation


def doc_rows() -> dict[str, dict[str, tuple[str, str]]]:
    """docs/configuration.md's table rows: {section: {key: (unit, default)}}; a row of several
    keys gives each the row's cells (``l1_mm`` .. ``gamma_deg``: every design variable)."""
    out: dict[str, dict[str, tuple[str, str]]] = {}
    sections: list[str] = []
    for line in DOC.splitlines():
        if line.startswith("## "):
            sections = re.findall(r"`\[([a-z0-9_]+)\]`", line.split(":")[0])
        elif line.startswith("| `") and sections:
            cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
            if cells[0].startswith("`[") or cells[0].startswith("`l1_mm` .."):
                keys = DESIGN_COLUMNS if ".." in cells[0] else []  # sub-tables: named below
            else:
                keys = re.findall(r"`([^`]+)`", cells[0])
            defaults = cells[3].split(" / ") if len(sections) > 1 else [cells[3]]
            for k, section in enumerate(sections):
                for key in keys:
                    if len(sections) > 1 and key not in KEYS[section]:
                        continue  # a row of one of the sections a heading names
                    out.setdefault(section, {})[key] = (cells[2], defaults[min(k, len(defaults) - 1)])
    return out


def section_text(section: str) -> str:
    """The part of docs/configuration.md under the heading that names ``[section]``."""
    parts = re.split(r"^## ", DOC, flags=re.M)
    return "\n".join(p for p in parts if f"`[{section}]`" in p.split("\n", 1)[0])


def parse_default(cell: str):
    """A default cell as a value (None where it is words: "both", "absent", "1/6 (...)")."""
    cell = re.sub(r"\s*\(.*\)\s*$", "", cell).strip().strip("`")
    if m := re.fullmatch(r"(\d+)\.\.(\d+)", cell):
        return list(range(int(m[1]), int(m[2]) + 1))
    try:
        return tomllib.loads(f"v = {cell}")["v"]
    except tomllib.TOMLDecodeError:
        return None


def same(a, b) -> bool:
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return math.isclose(a, b, rel_tol=1e-12)
    return a == b


def test_every_declared_key_is_documented_with_its_unit_and_default():
    rows = doc_rows()
    compared = 0
    for section in SECTIONS:
        text = section_text(section)
        assert text, f"docs/configuration.md has no section [{section}]"
        table = rows.get(section, {})
        for key in KEYS[section]:
            if key not in table:  # an alternative key, a sub-table: named in its section's text
                assert f"`{key}`" in text or f"[{section}.{key}]" in text, f"[{section}] {key} undocumented"
                continue
            unit, default = table[key]
            if section == "bounds":
                assert unit == "mm, deg"
            else:
                assert unit == KEY_UNITS[section][key], f"[{section}] {key}: docs {unit!r}"
            value = parse_default(default)
            if key in SHIPPED[section] and value is not None:
                assert same(value, SHIPPED[section][key]), f"[{section}] {key}: docs {default!r}"
                compared += 1
        assert set(table) <= set(KEYS[section]), f"docs' [{section}] rows of undeclared keys"
    assert compared >= 90  # the check is not vacuous


# ---------------------------------------------------------------- the validator


def numeric_keys() -> list[tuple[str, str]]:
    """Every key of the shipped file with a number as its value (sub-tables as ``compare.x``)."""
    out = []

    def walk(prefix: str, table: dict):
        for key, v in table.items():
            if isinstance(v, dict):
                walk(f"{prefix}.{key}", v)
            elif isinstance(v, (int, float)) and not isinstance(v, bool):
                out.append((prefix, key))

    for section, table in SHIPPED.items():
        walk(section, table)
    return out


def with_value(tmp_path: Path, section: str, key: str, text: str) -> Path:
    path = tmp_path / "bad.toml"
    path.write_text(f"[{section}]\n{key} = {text}\n")
    return path


@pytest.mark.parametrize("section, key", numeric_keys())
@pytest.mark.parametrize("bad", ["nan", "inf", '"5"'])
def test_a_bad_number_of_every_key_is_named(tmp_path, section, key, bad):
    path = with_value(tmp_path, section, key, bad)
    value = repr(tomllib.loads(f"v = {bad}")["v"])
    with pytest.raises(
        InputError, match=r"^" + re.escape(f"configuration {path}: [{section}] {key} = {value} ")
    ):
        load_config(path)


def out_of_bounds(rule) -> list:
    """Values just outside a declared rule's bounds."""
    out = []
    if rule.low is not None:
        out.append(rule.low if rule.low_open else rule.low - 1)
    if rule.high is not None:
        out.append(rule.high if rule.high_open else rule.high + 1)
    return out


DECLARED_OUT = [
    (s, k, v) for s, rules in RULES.items() for k, rule in rules.items() for v in out_of_bounds(rule)
]


def test_every_declared_rule_is_a_shipped_or_documented_key_and_holds_its_default():
    for section, rules in RULES.items():
        assert set(rules) <= set(KEYS[section]), section
        for key, rule in rules.items():
            if key in SHIPPED[section]:
                assert rule.holds(SHIPPED[section][key]), (section, key)


@pytest.mark.parametrize("section, key, value", DECLARED_OUT)
def test_an_out_of_bounds_value_of_every_declared_key_is_named(tmp_path, section, key, value):
    """Just outside the declared bounds (``schema.RULES``): one message naming the file, the
    section, the key and the value, before anything is built."""
    path = with_value(tmp_path, section, key, repr(value))
    with pytest.raises(
        InputError, match=r"^" + re.escape(f"configuration {path}: [{section}] {key} = {value!r} ")
    ):
        load_config(path)


MODEL_OUT = [
    (s, k, v) for s, rules in RULES.items() if s in MODEL_KEYS for k, rule in rules.items()
    if k in MODEL_KEYS[s][1] and rule.kind == "number" for v in [*out_of_bounds(rule), math.nan]
]  # fmt: skip


@pytest.mark.parametrize("section, key, value", MODEL_OUT)
def test_a_model_key_and_the_field_it_sets_refuse_the_same_values(tmp_path, section, key, value):
    """One rule for a model key (issue 29 item 1): the file's rule is the model field's
    (``study.model.rules.ruled``), so a value the file refuses, the model object refuses too,
    named by its class and field, and the shipped value passes both."""
    cls, keys = MODEL_KEYS[section]
    name, unit = keys[key].field, keys[key].unit
    check = (lambda o: o.validate(300.0)) if section == "dynamics" else (lambda o: o.validate())
    check(cls(**{name: UNITS[unit][0](SHIPPED[section].get(key, getattr(cls(), name)))}))
    with pytest.raises(ValueError, match=rf"^{cls.__name__}\.{name} = "):
        check(cls(**{name: UNITS[unit][0](value)}))
    with pytest.raises(InputError, match=re.escape(f"[{section}] {key} = ")):
        load_config(with_value(tmp_path, section, key, repr(value)))


SHEET_OUT = [
    (name, v) for name, f in declared(SheetSettings).items() for v in out_of_bounds(f.metadata["rule"])
]


@pytest.mark.parametrize("key, value", SHEET_OUT)
def test_an_out_of_bounds_sheet_value_is_named_in_the_file_and_on_the_command_line(tmp_path, key, value):
    path = with_value(tmp_path, "sheet", key, repr(value))
    with pytest.raises(
        InputError, match=r"^" + re.escape(f"configuration {path}: [sheet] {key} = {value!r} ")
    ):
        load_config(path)
    with pytest.raises(InputError, match=r"^" + re.escape(f"{option_label(key)} = {value!r} ")):
        SheetSettings.from_table({}, **{key: value})


SENSITIVITY_OUT = [
    (name, v) for name, f in declared(SensitivitySettings).items() for v in out_of_bounds(f.metadata["rule"])
]


@pytest.mark.parametrize("key, value", SENSITIVITY_OUT)
def test_an_out_of_bounds_sensitivity_option_is_named(key, value):
    with pytest.raises(InputError, match=r"^" + re.escape(f"{option_label(key)} = {value!r} ")):
        SensitivitySettings.from_options(**{key: value})


def test_a_bad_value_exits_2_with_its_one_message(tmp_path):
    path = with_value(tmp_path, "sheet", "step_mm", "-0.5")
    p = subprocess.run(
        [sys.executable, "-m", "study", "evaluate", "--design", "paper-x", "--config", str(path)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert p.returncode == 2, p.stderr
    assert f"configuration {path}: [sheet] step_mm = -0.5 must be a number > 0" in p.stderr


# ---------------------------------------------------------------- the generated tables


def test_the_pages_key_tables_are_the_ones_the_schema_writes():
    """docs/configuration.md's tables are made from the declarations (issue 29 item 1): the page
    as committed is the page ``python tools/configuration_tables.py`` writes."""
    assert configuration.render(DOC, SHIPPED) == DOC, "stale: python tools/configuration_tables.py"


@pytest.mark.parametrize("section", configuration.GENERATED)
def test_every_key_says_what_it_means_and_where_it_comes_from(section):
    for key in KEYS[section]:
        k = declaration(section, key)
        assert k.comment and k.source, f"[{section}] {key} has no comment or source"
        assert "|" not in k.comment + k.source + k.note, f"[{section}] {key}: a '|' breaks its row"


def test_no_key_is_declared_twice():
    """A key of a model section is in ``MODEL_KEYS`` or in ``DECLARED``, never both, so that
    ``declaration`` and the units (``KEY_UNITS``) read the same one."""
    for section, (_, keys) in MODEL_KEYS.items():
        assert not set(keys) & set(schema.DECLARED.get(section, {})), section


def test_a_new_declaration_changes_its_row_and_a_stale_page_is_refused(tmp_path, monkeypatch, capsys):
    page = tmp_path / "configuration.md"
    page.write_text(DOC)
    assert configuration.main(["--check", "--page", str(page)]) == 0
    hybrid = dict(schema.DECLARED["hybrid"])
    hybrid["pop_size"] = dataclasses.replace(hybrid["pop_size"], comment="DE individuals per direction")
    monkeypatch.setitem(schema.DECLARED, "hybrid", hybrid)
    assert configuration.main(["--check", "--page", str(page)]) == 1
    assert page.read_text() == DOC  # --check writes nothing
    assert configuration.main(["--page", str(page)]) == 0
    new = page.read_text()
    assert "| `pop_size` | DE individuals per direction | - | `40` |" in new
    assert "| `pop_size` | DE population per direction |" not in new
    assert sorted(p.name for p in tmp_path.iterdir()) == ["configuration.md"]  # no temporary left
    page.write_text(DOC.replace("<!-- keys: sheet -->", ""))
    capsys.readouterr()
    assert configuration.main(["--page", str(page)]) == 2
    assert "are not the sections" in capsys.readouterr().err


@pytest.mark.parametrize("value, text", [
    (60.0, "60"), (0.3, "0.3"), (-1, "-1"), (True, "true"), ("lowest", '"lowest"'),
    ([1, 2, 3, 4], "1..4"), ([1, 2, 3], "[1, 2, 3]"), ([1, 3, 4, 5], "[1, 3, 4, 5]"),
    ([1.0, 2.0, 3.0, 4.0], "[1, 2, 3, 4]"), ([["a"], ["b", "c"]], '[["a"], ["b", "c"]]'),
    ({"budget": 10, "seeds": [1, 2]}, "budget = 10, seeds = [1, 2]"),
])  # fmt: skip
def test_a_default_is_shown_as_the_file_writes_it(value, text):
    assert configuration.value_text(value) == text
    if not isinstance(value, dict) and ".." not in text:
        assert tomllib.loads(f"v = {text}")["v"] == value


def test_every_key_of_the_shipped_file_states_its_declared_unit():
    """data/study.toml's comment above each key says its unit as ``[unit]``, the unit the schema
    declares (``KEY_UNITS``; a sub-table's keys, ``[compare.engineering] budget``, are counts)."""
    lines = SHIPPED_PATH.read_text().splitlines()
    section, checked = "", 0
    for k, line in enumerate(lines):
        if m := re.match(r"^\[([\w.]+)\]", line):
            section = m[1]
        elif m := re.match(r"^([\w-]+) = ", line):
            above = []
            for j in range(k - 1, -1, -1):
                if not lines[j].startswith("#"):
                    break
                above.insert(0, lines[j].lstrip("# "))
            unit = "-" if "." in section else KEY_UNITS[section][m[1]]
            assert f"[{unit}]" in " ".join(above), (
                f"data/study.toml [{section}] {m[1]}: no [{unit}] in its comment"
            )
            checked += 1
    assert checked >= 90  # every key line of the file, not a few
