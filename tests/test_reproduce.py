"""The reproduction table (issue: make reproduce)."""

import numpy as np

from study.designs import paper_reported
from study.reproduce import TOLERANCE, reproduction, write_reproduction


def test_every_reported_figure_has_a_row_and_every_large_difference_a_note():
    rows, notes = reproduction()
    assert [r["key"] for r in rows] == [f["key"] for f in paper_reported()["figure"]]
    for r in rows:
        for design in ("paper", "paper-x"):
            rel = r[f"{design}_rel"]
            if np.isfinite(rel) and abs(rel) > TOLERANCE:
                assert r["key"] in notes, r["key"]


def test_time_scale_explanation_holds():
    """The paper's accelerations are those of the same path at 120 r/min: within 6 %."""
    rows, _ = reproduction()
    by_key = {r["key"]: r for r in rows}
    for key in ("ax_at_99_m_s2", "ax_at_117_m_s2", "ay_at_lowest_m_s2", "vy_receiving_min_m_s"):
        r = by_key[key]
        assert abs(r["paper-x_fast"] - r["reported"]) / abs(r["reported"]) < 0.06


def test_photo_height_slip():
    """Section 5: 420 mm * 3070 / 4340 = 297.1 mm, not the printed 291.1 mm."""
    rows, _ = reproduction()
    r = {r["key"]: r for r in rows}["photo_height_mm"]
    assert abs(r["paper-x"] - 297.1) < 0.05


def test_write_is_atomic(tmp_path):
    out = write_reproduction(tmp_path / "r" / "reproduction.md")
    text = out.read_text()
    assert "lower_width_mm" in text and "see below" in text
    assert not list(out.parent.glob("*.tmp"))


def test_reported_height_d1_d2_lie_within_the_printing_precision_of_x():
    """Section 3.4 prints X to 0.1 mm and 0.001 rad; the section 4 figures (300, 12.8, 217 mm)
    are reached by vectors within half a digit of the printed X."""
    from study.reproduce import printing_precision

    for r in printing_precision():
        assert r["min"] <= r["reported"] <= r["max"], r
        assert r["min"] <= r["at_x"] <= r["max"]


def test_both_definitions_are_shown_and_the_sampled_one_explains_d2():
    """The table has the sampled and the continuous definition for both designs; the paper's
    d2 = 217 mm of paper-x is the sampled definition's (216.5 mm, within its rounding), while the
    continuous path gives 218.0 mm; the height and d1 agree under both within 0.05 mm."""
    from study.reproduce import render

    rows, notes = reproduction()
    by_key = {r["key"]: r for r in rows}
    for r in rows:
        for design in ("paper", "paper-x"):
            assert np.isfinite(r[f"{design}_continuous"]) or not np.isfinite(r[design])
    d2 = by_key["top_width_mm"]
    assert abs(d2["paper-x"] - 217.0) <= 0.5 < abs(d2["paper-x_continuous"] - 217.0)
    for key in ("height_mm", "lower_width_mm"):
        assert abs(by_key[key]["paper-x"] - by_key[key]["paper-x_continuous"]) < 0.05
    assert "paper-x continuous" in render(rows, notes)
