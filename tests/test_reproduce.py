"""The reproduction table (issue: make reproduce)."""

import numpy as np

from study.documents.reproduce import RATE_KEYS, TOLERANCE, _explanations, reproduction, write_reproduction
from study.inputs.designs import paper_reported


def test_every_reported_figure_has_a_row_and_every_large_difference_a_note():
    rows, notes = reproduction()
    assert [r["key"] for r in rows] == [f["key"] for f in paper_reported()["figure"]]
    for r in rows:
        off = [
            d for d in ("paper", "paper-x") if np.isfinite(r[f"{d}_rel"]) and abs(r[f"{d}_rel"]) > TOLERANCE
        ]
        if off:
            assert r["key"] in notes, r["key"]
        elif np.isfinite(r["paper-x_rel"]):
            assert r["key"] not in notes, r["key"]  # within 5 % for both designs: nothing to explain
    # the time-dependent figures are explained by the time scale, and only one is left unexplained
    assert all(notes[k].startswith("Time scale") for k in RATE_KEYS if k in notes)
    assert [k for k, v in notes.items() if v.startswith("Not explained")] == ["swing_receiving_min_deg"]


def _row(key, reported, paper, paper_x, fast=float("nan")):
    rel = {
        "paper_rel": (paper - reported) / abs(reported),
        "paper-x_rel": (paper_x - reported) / abs(reported),
    }
    return {"key": key, "reported": reported, "paper": paper, "paper-x": paper_x, "paper-x_fast": fast, **rel}


def test_notes_follow_the_differences():
    """Synthetic rows: 4 % off needs no note, 10 % off gets one, a rate figure gets the time
    scale, a difference of the rounded design only gets the rounding note."""
    rows = [
        _row("height_mm", 300.0, 312.0, 288.0),  # 4 % either way
        _row("top_width_mm", 217.0, 217.0, 238.7),  # paper-x 10 % off
        _row("ax_at_99_m_s2", 10.0, 2.5, 2.5, fast=10.2),  # a quarter: the crank runs at half speed
        _row("lower_width_mm", 12.8, 14.3, 12.8),  # the rounded design only
    ]
    notes = _explanations(rows, {"paper-x": {}})
    assert "height_mm" not in notes
    assert notes["top_width_mm"].startswith("Not explained")
    assert notes["ax_at_99_m_s2"].startswith("Time scale") and "+2.0%" in notes["ax_at_99_m_s2"]
    assert notes["lower_width_mm"].startswith("Rounding")


def test_time_scale_explanation_holds():
    """The paper's accelerations are those of the same path at 120 r/min: within 6 %."""
    rows, _ = reproduction()
    by_key = {r["key"]: r for r in rows}
    for key in ("ax_at_99_m_s2", "ax_at_117_m_s2", "ay_at_lowest_m_s2", "vy_receiving_min_m_s"):
        r = by_key[key]
        assert abs(r["paper-x_fast"] - r["reported"]) / abs(r["reported"]) < 0.06


#: paper section 5: read from the photograph 430 mm (spacing) and 420 mm (height), corrected with
#: S1 = 3070 mm, S2 = 1270 mm to the printed 304.2 mm and 291.1 mm
PHOTO = {"S1_mm": 3070.0, "S2_mm": 1270.0, "spacing_read_mm": 430.0, "height_read_mm": 420.0}
PRINTED_SPACING_MM, PRINTED_HEIGHT_MM = 304.2, 291.1


def test_photo_height_slip():
    """The inputs are the paper's; its own correction reproduces its printed spacing, but not its
    printed height: the height is the slip, 297.1 mm (420 * 3070 / 4340)."""
    assert paper_reported()["photography"] == PHOTO
    r = {r["key"]: r for r in reproduction()[0]}
    assert abs(r["photo_spacing_mm"]["paper-x"] - PRINTED_SPACING_MM) < 0.05
    assert r["photo_height_mm"]["reported"] == PRINTED_HEIGHT_MM
    assert abs(r["photo_height_mm"]["paper-x"] - PRINTED_HEIGHT_MM) > 5.0


def test_write_is_atomic(tmp_path):
    out = write_reproduction(tmp_path / "r" / "reproduction.md")
    text = out.read_text()
    assert "lower_width_mm" in text and "see below" in text
    assert not list(out.parent.glob("*.tmp"))


def test_reported_height_d1_d2_lie_within_the_printing_precision_of_x():
    """Section 3.4 prints X to 0.1 mm and 0.001 rad; the section 4 figures (300, 12.8, 217 mm)
    are reached by vectors within half a digit of the printed X."""
    from study.documents.reproduce import printing_precision

    for r in printing_precision():
        assert r["min"] <= r["reported"] <= r["max"], r
        assert r["min"] <= r["at_x"] <= r["max"]


def test_both_definitions_are_shown_and_the_sampled_one_explains_d2():
    """The table has the sampled and the continuous definition for both designs; the paper's
    d2 = 217 mm of paper-x is the sampled definition's (216.5 mm, within its rounding), while the
    continuous path gives 218.0 mm; the height and d1 agree under both within 0.05 mm."""
    from study.documents.reproduce import render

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
