"""Sensitivity of a design: one-at-a-time sweeps, rounding, tolerances, Sobol indices.

``python -m study sensitivity --design NAME`` (``make sensitivity`` for the paper's design and
the recommended one) writes under ``data/sensitivity/``::

    sweeps/baseline=NAME/sweeps.parquet        every evaluated sweep point
    montecarlo/baseline=NAME/montecarlo.parquet every tolerance sample
    sobol/baseline=NAME/sobol.parquet          first- and total-order indices with CIs
    rounding.parquet                           the paper's rounded design against its X

All randomness is seeded (the seed is stored in each file's metadata).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from study.errors import InputError
from study.inputs.designs import bounds_deg, named_design_deg
from study.inputs.keys import key, settings_from
from study.model.metrics import OBJECTIVES, evaluate
from study.model.records import columns
from study.model.units import DESIGN_COLUMNS, to_core

METRICS = ["height_mm", "lower_width_mm", "top_width_mm", "theta10_range_deg", *OBJECTIVES]


def _odd(v) -> bool:
    return int(v) % 2 == 1


def _power_of_two(v) -> bool:
    return int(v) & (int(v) - 1) == 0


@dataclass(frozen=True)
class SensitivitySettings:
    """Options of a sensitivity study, each declared once on its field (default, unit, comment,
    bounds: :func:`study.inputs.keys.key`); :meth:`from_options` takes the command line's options
    (None: not given, the default applies) and :meth:`validate` checks every value before any work,
    one message ``"--span = -0.1 must be ..."``.

    span : fraction of each parameter's bound range swept either side of the baseline [-]
    points : points per sweep (odd, so the baseline is the centre point) [-]
    tol_mm, tol_deg : half-widths of the manufacturing tolerances [mm], [deg]
    distribution : "uniform" (within +-tol) or "normal" (tol = 3 sigma)
    mc_samples : Monte Carlo samples [-]; sobol_n : SALib base sample size (power of 2) [-]
    seed : seed of every random draw [-]; samples : crank samples per revolution [-] (the
    command line's default is the configuration's ``[problem] samples``)
    """

    span: float = key(
        0.10,
        "-",
        "sweep half-width, share of the bound range",
        low=0,
        high=1,
        low_open=True,
        reason="must be in (0, 1] (a fraction of the bound range)",
    )
    points: int = key(
        41, "-", "points per sweep (odd)", kind="integer", low=3, ok=_odd, reason="must be an odd number >= 3"
    )
    tol_mm: float = key(0.1, "mm", "length tolerance", low=0, reason="must be a non-negative number")
    tol_deg: float = key(0.1, "deg", "angle tolerance", low=0, reason="must be a non-negative number")
    distribution: str = key(
        "uniform",
        "-",
        "uniform or normal (tol = 3 sigma)",
        kind="choice",
        choices=("uniform", "normal"),
        reason="expected uniform or normal",
    )
    mc_samples: int = key(
        2000, "-", "Monte Carlo samples", kind="integer", low=10, reason="must be at least 10"
    )
    sobol_n: int = key(
        256,
        "-",
        "Sobol base sample size (power of 2)",
        kind="integer",
        low=8,
        ok=_power_of_two,
        reason="must be a power of 2, at least 8",
    )
    seed: int = key(0, "-", "seed of every random draw", kind="integer", low=0)
    samples: int = key(360, "-", "crank samples per revolution", kind="integer", low=8)
    parameters: tuple[str, ...] = DESIGN_COLUMNS

    @classmethod
    def from_options(cls, **options) -> SensitivitySettings:
        """The settings of the command line's ``options`` (a None option keeps its default),
        every value checked against its declaration."""
        return settings_from(cls, "sensitivity", {}, **options)

    def validate(self) -> None:
        """Raise InputError naming the first bad option (``--span``, ...) and its value."""
        settings_from(type(self), "sensitivity", {}, **asdict(self))

    @staticmethod
    def check_together(values, labels) -> None:
        """Every parameter a design variable."""
        for p in values["parameters"]:
            if p not in DESIGN_COLUMNS:
                raise InputError(f"unknown parameter {p!r}; known: {', '.join(DESIGN_COLUMNS)}")


def _frame(x_deg: np.ndarray, samples: int, model: dict | None = None) -> pd.DataFrame:
    ev = evaluate(to_core(x_deg), **(model or {}), samples=samples)
    df = pd.DataFrame(columns(ev))
    df[list(DESIGN_COLUMNS)] = x_deg  # as given, not through the deg -> rad -> deg round trip
    for k, name in enumerate(OBJECTIVES):
        df[f"meets_{name}"] = df["assemblable"] & (ev.f[:, k] <= 0)
    return df


def search_box(bounds=None) -> tuple[np.ndarray, np.ndarray]:
    """The bound range the sweeps and the Sobol box are scaled by: ``bounds`` (lb, ub, a
    configuration's search bounds ``Config.bounds``), else the paper's. [mm, deg]"""
    lb, ub = bounds_deg() if bounds is None else bounds
    return np.asarray(lb, dtype=float), np.asarray(ub, dtype=float)


def sweeps(
    x0_deg: np.ndarray,
    name: str,
    s: SensitivitySettings,
    progress: bool = False,
    model: dict | None = None,
    bounds=None,
) -> pd.DataFrame:
    """One-at-a-time sweeps: each parameter alone over +-span of its bound range and over its
    whole bound range (:func:`search_box`), the other 13 fixed. Point (points // 2) of the local
    sweep is the baseline."""
    from tqdm import tqdm

    lb, ub = search_box(bounds)
    rng = ub - lb
    out = []
    for p in tqdm(s.parameters, desc=f"sweeps {name}", disable=not progress):
        j = DESIGN_COLUMNS.index(p)
        for span_name, values in (
            ("local", x0_deg[j] + np.linspace(-s.span, s.span, s.points) * rng[j]),
            ("bounds", np.linspace(lb[j], ub[j], s.points)),
        ):
            X = np.repeat(x0_deg[None, :], s.points, axis=0)
            X[:, j] = values
            if span_name == "local":
                X[s.points // 2, j] = x0_deg[j]  # the centre point is the baseline, exactly
            if DESIGN_COLUMNS[j].endswith("_mm"):
                X[:, j] = np.maximum(X[:, j], 1e-6)  # lengths stay positive
            df = _frame(X, s.samples, model)
            df.insert(0, "value", X[:, j])
            df.insert(0, "span", span_name)
            df.insert(0, "parameter", p)
            out.append(df)
    df = pd.concat(out, ignore_index=True)
    df.insert(0, "baseline", name)
    return df


def local_table(sw: pd.DataFrame, points: int, bounds=None) -> pd.DataFrame:
    """Per parameter: derivative of each metric at the baseline (central difference over the
    two sweep points beside it) [metric unit per mm or deg], and the same times the parameter's
    bound range (:func:`search_box`), the linearised change across the range, to rank
    parameters."""
    lb, ub = search_box(bounds)
    rows = []
    c = points // 2
    for p, g in sw[sw["span"] == "local"].groupby("parameter", sort=False):
        g = g.reset_index(drop=True)
        h = g.loc[c + 1, "value"] - g.loc[c - 1, "value"]
        j = DESIGN_COLUMNS.index(p)
        row = {"parameter": p}
        for m in METRICS:
            d = (g.loc[c + 1, m] - g.loc[c - 1, m]) / h
            row[f"d_{m}"] = d
            row[f"range_{m}"] = d * (ub[j] - lb[j])
        rows.append(row)
    return pd.DataFrame(rows)


def intervals(sw: pd.DataFrame, base: pd.Series) -> pd.DataFrame:
    """Per parameter, over its whole bound range: the interval around the baseline value in
    which the design stays assemblable and keeps each goal it met at the baseline."""
    rows = []
    for p, g in sw[sw["span"] == "bounds"].groupby("parameter", sort=False):
        g = g.sort_values("value").reset_index(drop=True)
        v0 = base[p]
        i0 = int(np.argmin(np.abs(g["value"].to_numpy() - v0)))
        row = {"parameter": p, "baseline_value": v0}
        conds = {"assemblable": g["assemblable"].to_numpy()}
        for f in OBJECTIVES:
            if bool(base[f"meets_{f}"]):
                conds[f"keeps_{f}"] = g[f"meets_{f}"].to_numpy()
        for name, ok in conds.items():
            if not ok[i0]:
                row[f"{name}_from"] = row[f"{name}_to"] = np.nan
                continue
            a = i0
            while a > 0 and ok[a - 1]:
                a -= 1
            b = i0
            while b < len(ok) - 1 and ok[b + 1]:
                b += 1
            row[f"{name}_from"], row[f"{name}_to"] = g.loc[a, "value"], g.loc[b, "value"]
        rows.append(row)
    return pd.DataFrame(rows)


def perturb(x0_deg: np.ndarray, s: SensitivitySettings, n: int) -> np.ndarray:
    """n designs around x0 within the tolerances (seeded). [mm, deg] (n, 14)"""
    rng = np.random.default_rng(s.seed)
    tol = np.array([s.tol_mm if c.endswith("_mm") else s.tol_deg for c in DESIGN_COLUMNS])
    if s.distribution == "uniform":
        e = rng.uniform(-1.0, 1.0, (n, tol.size))
    else:
        e = rng.normal(0.0, 1.0 / 3.0, (n, tol.size))
    return x0_deg[None, :] + e * tol


def monte_carlo(
    x0_deg: np.ndarray, name: str, s: SensitivitySettings, model: dict | None = None
) -> pd.DataFrame:
    """Tolerance samples around the design and their metrics."""
    df = _frame(perturb(x0_deg, s, s.mc_samples), s.samples, model)
    df.insert(0, "baseline", name)
    return df


#: how the Sobol box shrinks until every Saltelli sample can be assembled, and how often at most
SOBOL_SHRINK, SOBOL_TRIES = 0.7, 12


def sobol(
    x0_deg: np.ndarray, name: str, s: SensitivitySettings, model: dict | None = None, bounds=None
) -> pd.DataFrame:
    """Sobol first- and total-order indices (SALib: Saltelli sampling, Jansen/Saltelli estimator)
    of f1..f5, with their 95 % confidence intervals, over a box around the design in which every
    sample can be assembled.

    Why that box. Saltelli's estimator needs the model's value at every point of its sample
    matrices; an unassemblable design has no f1..f5 (the model's continued values are not a
    mechanism's), and dropping those rows breaks the estimator's pairing of the matrices. So the
    box starts at +-span of each bound range and shrinks by ``SOBOL_SHRINK`` until the whole
    sample (the same seed and size) is assemblable; the half-width used is stored
    (``box_span``) and the report states it. A design that is not assemblable itself has no box:
    an empty frame is returned.
    """
    from SALib.analyze import sobol as sobol_analyze
    from SALib.sample import sobol as sobol_sample

    from study.model.kernel import evaluate_fg

    lb, ub = search_box(bounds)
    span = s.span
    for _ in range(SOBOL_TRIES):
        half = span * (ub - lb)
        problem = {
            "num_vars": 14,
            "names": list(DESIGN_COLUMNS),
            "bounds": [[x0_deg[j] - half[j], x0_deg[j] + half[j]] for j in range(14)],
        }
        X = sobol_sample.sample(problem, s.sobol_n, calc_second_order=False, seed=s.seed)
        X[:, :9] = np.maximum(X[:, :9], 1e-6)
        F, G = evaluate_fg(to_core(X), **(model or {}), samples=s.samples)
        if np.all(G[:, :4] < 0):
            break
        span *= SOBOL_SHRINK
    else:
        return pd.DataFrame(columns=["baseline", "output", "parameter", "S1", "S1_conf", "ST", "ST_conf",
                                     "n_samples", "box_span"])  # fmt: skip
    # SALib draws the confidence intervals' bootstrap from numpy's global generator when its seed
    # is falsy (``if seed:``): seed 0 would leave them unseeded. A nonzero seed derived from ours.
    bootstrap_seed = int(np.random.default_rng(s.seed).integers(1, 2**31))
    rows = []
    for k, out_name in enumerate(OBJECTIVES):
        y = F[:, k]
        if np.ptp(y) == 0:
            res = {key: np.zeros(14) for key in ("S1", "S1_conf", "ST", "ST_conf")}
        else:
            res = sobol_analyze.analyze(problem, y, calc_second_order=False, seed=bootstrap_seed)
        for j, p in enumerate(DESIGN_COLUMNS):
            rows.append(
                {
                    "baseline": name, "output": out_name, "parameter": p,
                    "S1": res["S1"][j], "S1_conf": res["S1_conf"][j],
                    "ST": res["ST"][j], "ST_conf": res["ST_conf"][j],
                    "n_samples": len(X), "box_span": span,
                }
            )  # fmt: skip
    return pd.DataFrame(rows)


def rounding(samples: int = 360, model: dict | None = None) -> pd.DataFrame:
    """The paper's rounded design against its unrounded vector X, metric by metric."""
    df = _frame(np.vstack([named_design_deg("paper"), named_design_deg("paper-x")]), samples, model)
    cols = [c for c in df.columns if c.endswith(("_mm", "_deg")) or c in OBJECTIVES]
    t = df[cols].T
    t.columns = ["paper", "paper-x"]
    t["difference"] = t["paper"] - t["paper-x"]
    t["relative"] = t["difference"] / t["paper-x"].abs().where(t["paper-x"] != 0)
    return t.reset_index().rename(columns={"index": "quantity"})


def run_sensitivity(
    x0_deg: np.ndarray, name: str, s: SensitivitySettings, root: Path, progress: bool = True, cfg=None
) -> dict:
    """All analyses for one baseline design, written under root/sensitivity, with the model of
    the study configuration ``cfg`` (``study.inputs.config.Config``; None: the paper's defaults):
    its model, and its search bounds as the sweeps' and the Sobol box's scale (recorded as
    ``bounds_deg``)."""
    from study.results.store import write_parquet

    s.validate()
    model = cfg.model if cfg is not None else {}
    bounds = search_box(cfg.bounds_deg() if cfg is not None else None)
    meta = {"baseline": name, "design_deg": x0_deg.tolist(), "settings": asdict(s),
            "bounds_deg": [b.tolist() for b in bounds],
            "config": cfg.as_dict() if cfg is not None else None}  # fmt: skip
    base = root / "sensitivity"
    out = {}
    sw = sweeps(x0_deg, name, s, progress, model, bounds)
    out["sweeps"] = write_parquet(sw, base / "sweeps" / f"baseline={name}" / "sweeps.parquet", meta)
    mc = monte_carlo(x0_deg, name, s, model)
    out["montecarlo"] = write_parquet(
        mc, base / "montecarlo" / f"baseline={name}" / "montecarlo.parquet", meta
    )
    sb = sobol(x0_deg, name, s, model, bounds)
    out["sobol"] = write_parquet(sb, base / "sobol" / f"baseline={name}" / "sobol.parquet", meta)
    out["rounding"] = write_parquet(
        rounding(s.samples, model), base / "rounding.parquet", {"samples": s.samples, **meta}
    )
    return out


def copy_errors(seed: int, n: int) -> np.ndarray:
    """The unit errors of ``n`` manufactured copies, uniform in [-1, 1] per design variable
    (seeded); a copy of design x with tolerances t is x + e * t. [-] (n, 14)

    The one draw of the tolerance Monte Carlo: :func:`tolerance_share` and the workshop sheet's
    tolerances (``study.experiments.manufacture``) take their copies from it, so the same seed
    gives the same copies in both.
    """
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (n, len(DESIGN_COLUMNS)))


def accepted_kernel(x_deg: np.ndarray, cfg) -> np.ndarray:
    """Whether each design is assemblable and meets every acceptance criterion of ``cfg``,
    evaluated by the compiled kernel (dead-point constraints strictly below 0, the acceptance
    margins at or below 0). (N,) bool

    Parameters
    ----------
    x_deg : array (N, 14)
        Designs. [mm, deg]
    """
    from study.model.kernel import evaluate_fg

    _, G = evaluate_fg(
        to_core(x_deg), cfg.mechanism, cfg.goals, cfg.samples, cfg.stages, cfg.acceptance, mass=cfg.mass
    )
    return accepted_of(G)


def accepted_of(G: np.ndarray) -> np.ndarray:
    """The verdict of the kernel's constraints G (N, K): dead-point constraints (the first four)
    strictly below 0, every other margin at or below 0. (N,) bool"""
    return np.all(G <= 0, axis=1) & np.all(G[:, :4] < 0, axis=1)


def margin(G: np.ndarray) -> np.ndarray:
    """The smallest margin of designs to the limits: minus the largest graded constraint (each a
    share of its limit: dead points, acceptance criteria, the drive, the path's place on the
    frame where G holds it). > 0: inside every limit. (N,) [-]"""
    return -np.max(np.nan_to_num(G, nan=np.inf), axis=1)


def tolerance_share(x_deg: np.ndarray, cfg, n: int | None = None) -> np.ndarray:
    """Share of manufactured copies of each design that stay accepted: ``n`` copies per design
    (``[robustness] samples`` by default), every length within +-``length_tolerance_mm`` and every
    angle within +-``angle_tolerance_deg`` (uniform, seeded with ``[robustness] seed``; the same
    copies' errors for every design, :func:`copy_errors`), evaluated by the kernel with the
    dead-point and acceptance constraints of ``cfg`` (:func:`accepted_kernel`). [-] (N,)

    Parameters
    ----------
    x_deg : array (N, 14)
        Designs. [mm, deg]
    """
    x_deg = np.atleast_2d(x_deg)
    if len(x_deg) == 0:
        return np.zeros(0)
    e = tolerance_errors(cfg, n)  # the same copies' errors for every design
    n = len(e)
    X = (x_deg[:, None, :] + e[None, :, :]).reshape(-1, e.shape[1])
    return accepted_kernel(X, cfg).reshape(len(x_deg), n).mean(axis=1)


def tolerance_errors(cfg, n: int | None = None, seed: int | None = None) -> np.ndarray:
    """The errors of the manufactured copies :func:`tolerance_share` judges: ``n`` copies
    (``[robustness] samples`` by default), every length within +-``length_tolerance_mm`` and every
    angle within +-``angle_tolerance_deg`` (:func:`copy_errors` seeded with ``seed``, by default
    ``[robustness] seed``). A copy of design x is x + e. (n, 14) [mm, deg]"""
    r = cfg["robustness"]
    n = int(r["samples"]) if n is None else n
    tol_mm, tol_deg = float(r["length_tolerance_mm"]), float(r["angle_tolerance_deg"])
    tol = np.array([tol_mm if c.endswith("_mm") else tol_deg for c in DESIGN_COLUMNS])
    return copy_errors(r["seed"] if seed is None else seed, n) * tol
