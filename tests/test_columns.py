"""The one table of the stored columns (study.model.columns): the stored rows, the model's names,
the search's kernel columns, the display lists and docs/results.md all agree with it, and no
module but the table spells a column that code reads by name."""

import ast
import re
from pathlib import Path

import numpy as np
import pytest

from study.inputs.designs import named_design_deg
from study.model import columns as C
from study.model.units import DESIGN_COLUMNS, to_core

ROOT = Path(__file__).resolve().parents[1]


def test_the_table_is_the_order_of_a_stored_row(cfg):
    """design_frame writes the table's columns but the campaign's, in the table's order (and
    every column the table has of these kinds is there)."""
    from study.results.rows import design_frame
    from study.search.problem import paper_objectives

    f_paper = paper_objectives(cfg.samples, cfg.mechanism, cfg.goals)
    x = to_core(np.array([named_design_deg("paper-x"), named_design_deg("paper")]))
    df = design_frame(x, cfg, f_paper)
    assert list(df.columns) == [n for n in C.COLUMNS if C.COLUMNS[n].kind != "campaign"]
    assert list(design_frame(x[:0], cfg, f_paper).columns) == list(df.columns)


def test_the_models_names_are_the_tables():
    from study.model.dynamics import cycle_metrics
    from study.model.kernel_dynamics import DYNAMICS_METRICS
    from study.model.kernel_spacing import SPACING_METRICS
    from study.model.kinematics import crank_grid, solve
    from study.model.metrics import ACCEPTANCE, CONSTRAINTS, OBJECTIVES
    from study.model.records import F_COLS, VERDICTS

    assert C.names("design") == DESIGN_COLUMNS
    assert C.names("objective") == OBJECTIVES and F_COLS == C.F_COLUMNS == list(OBJECTIVES)
    assert C.names("constraint") == CONSTRAINTS
    assert C.names("margin") == ACCEPTANCE
    assert C.names("verdict") == (*VERDICTS, "accepted")
    assert C.DYNAMICS_COLUMNS == DYNAMICS_METRICS
    kin = solve(to_core(named_design_deg("paper-x"))[None, :], crank_grid(90))
    assert tuple(cycle_metrics(kin)) == C.DYNAMICS_COLUMNS
    assert C.SPACING_COLUMNS == SPACING_METRICS


def test_every_column_has_a_unit_label_and_description():
    units = {"mm", "deg", "m/s", "m/s^2", "N", "N m", "W", "J", "-", "bool"}
    for c in C.COLUMNS.values():
        assert c.kind in C.KINDS and c.unit in units and c.label and c.description, c
        assert (c.core is not None) == (c.kind in ("metric", "dynamics")), c
        if c.kind != "objective":  # units in the name (f1..f5 apart): the suffix names the unit
            suffix = {"mm": "_mm", "deg": "_deg", "m/s": "_m_s", "m/s^2": "_m_s2", "N": "_N", "N m": "_N_m"}
            assert c.unit not in suffix or c.name.endswith(suffix[c.unit]), c
    labels = [c.label for c in C.COLUMNS.values() if c.kind != "verdict"]  # a verdict names its criterion
    assert len(set(labels)) == len(labels)  # one label, one column
    assert C.label(C.HOLE_WIDTH, (60.0, 100.0)) == "largest hole width (60..100 mm)"
    assert C.heading(C.HOLE_WIDTH) == "largest hole width [mm]" and C.heading("accepted") == "accepted"
    with pytest.raises(ValueError, match="unknown column kinds"):
        C.names("metrics")


def test_kernel_columns_are_the_kernels_metrics_by_name(cfg):
    """search.pareto.KERNEL_COLUMNS picks each metric of "no worse than paper-x" by its core key in
    KERNEL_METRICS; the kernel's values times the factor are the stored row's."""
    from study.model.kernel import KERNEL_METRICS, evaluate_fg
    from study.results.rows import reference_row
    from study.search.pareto import ABS_VX, EVERYWHERE, KERNEL_COLUMNS

    assert set(KERNEL_COLUMNS) == set(EVERYWHERE)
    for col, (k, factor) in KERNEL_COLUMNS.items():
        c = C.COLUMNS[col.removeprefix("abs_")]
        assert KERNEL_METRICS[k] == c.core and factor == c.factor
    x = to_core(named_design_deg("paper-x"))[None, :]
    A = np.empty((1, len(KERNEL_METRICS)))
    evaluate_fg(x, **cfg.model, samples=cfg.samples, acceptance=cfg.acceptance, metrics_out=A)
    row = reference_row(cfg)
    for col, (k, factor) in KERNEL_COLUMNS.items():
        stored = abs(row["vx_at_lowest_m_s"]) if col == ABS_VX else row[col]
        value = abs(A[0, k] * factor) if col == ABS_VX else A[0, k] * factor
        assert value == pytest.approx(stored, rel=1e-3, abs=1e-6), col


def test_the_display_lists_name_stored_columns():
    """choose, the explorer's panel and front view, the report's tables and the sheet show stored
    columns only (their labels the table's)."""
    from study.app.cli.choose import CHOOSE_COLUMNS
    from study.app.explorer import fronts, panel
    from study.documents import sheet
    from study.documents.sections import designs_compared, kinetostatics
    from study.experiments.questions import DRIVE

    shown = {
        "choose": [c for c in CHOOSE_COLUMNS if c != "score"],
        "panel": [*panel.SHOWN_METRICS, *panel.DRIVE_METRICS, *panel.PIN_KEYS]
        + [c for flag, keys in panel.VERDICT_ROWS for c in (flag, *keys)],
        "front view": [*fronts.EXTRA_AXES, *fronts.EXTRA_TABLE_COLUMNS],
        "report": [*designs_compared.COMPARED, *designs_compared.ACCEPTANCE_ROWS]
        + list(kinetostatics.DRIVE_COLUMNS),
        "sheet": [*(c for c, _, _ in sheet.METRIC_ROWS), *sheet.LOAD_ROWS, *sheet.CRITERIA],
        "questions": list(DRIVE),
    }
    for where, names in shown.items():
        assert set(names) <= set(C.COLUMNS), (where, sorted(set(names) - set(C.COLUMNS)))
    assert sheet.LOAD_ROWS == {k: C.heading(k) for k in sheet.LOAD_ROWS}
    assert sheet.CRITERIA == {k: C.label(k) for k in sheet.CRITERIA}


def _doc_columns(text: str) -> list[str]:
    """The column names of the first column of docs/results.md's table of a stored row, the
    ranges ``a`` .. ``b`` expanded in the table's order."""
    section = text.split("## The columns of a stored row", 1)[1].split("\n## ", 1)[0]
    order = list(C.COLUMNS)
    out = []
    for line in section.splitlines():
        if not line.startswith("| `"):
            continue
        cell = line.split("|")[1]
        for part in cell.split(","):
            ends = re.findall(r"`([^`]+)`", part)
            if ".." in part and len(ends) == 2:
                out += order[order.index(ends[0]) : order.index(ends[1]) + 1]
            else:
                out += ends
    return out


def test_docs_results_lists_every_column_of_the_table_and_no_other():
    listed = _doc_columns((ROOT / "docs" / "results.md").read_text())
    assert len(listed) == len(set(listed)), sorted({c for c in listed if listed.count(c) > 1})
    assert set(listed) == set(C.COLUMNS), (
        sorted(set(C.COLUMNS) - set(listed)),
        sorted(set(listed) - set(C.COLUMNS)),
    )


#: the columns that code reads by name: only the table spells them (study.model.columns)
BY_NAME = (*C.DRIVE_LOADS, C.HOLE_WIDTH)
#: where a string equal to such a column's name may stand besides the table, and why: the
#: configuration's keys ([acceptance] hole_width_max_mm, the limit, is a data key that happens to
#: read like the column) and the paper's reported quantities (data/paper_reported.toml's keys)
DATA_KEYS = ("study/inputs/", "study/documents/reproduce.py")


def test_only_the_table_spells_the_columns_code_reads_by_name():
    found = []
    for path in sorted((ROOT / "study").rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        if rel == "study/model/columns.py" or rel.startswith(DATA_KEYS):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Constant) and node.value in BY_NAME:
                found.append(f"{rel}:{node.lineno}: {node.value}")
    assert not found, "spell the column by its constant in study.model.columns:\n" + "\n".join(found)


def test_the_drive_torque_column_is_spelled_once():
    """The rule above for the peak drive torque, data keys included: nowhere in study/ but the
    table (no configuration key or data file key reads like it)."""
    found = [
        path.relative_to(ROOT).as_posix()
        for path in sorted((ROOT / "study").rglob("*.py"))
        if any(
            isinstance(n, ast.Constant) and n.value == C.DRIVE_TORQUE_PEAK
            for n in ast.walk(ast.parse(path.read_text()))
        )
    ]
    assert found == ["study/model/columns.py"]
