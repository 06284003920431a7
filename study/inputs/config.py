"""The study configuration: read once, validated once, passed down as one frozen object.

``data/study.toml`` (or any file given with ``--config``) has these sections; every key has the
paper's value as its default, so a file needs only what it changes:

- ``[mechanism]`` the operating point and the assembly mode (paper section 3.1):
  ``forward_speed_m_s`` (0.3), ``crank_speed_r_min`` (60), ``duckbill_length_mm`` (l10, 300),
  ``sigma_E`` (-1: E on the right of D->F), ``sigma_H`` (+1: H on the left of G->C);
- ``[goals]`` the goal functions f1..f5 (section 3.2): ``height_mm`` (300), ``lower_band_mm``
  (200), ``lower_width_mm`` (20), ``upper_band_mm`` (25), ``upper_width_mm`` (200),
  ``theta10_min_deg`` (285), ``theta10_max_deg`` (315), ``bands`` ("continuous", or "sampled":
  the paper's band ends j1, j2, k1, k2 as sample indices), ``min_transmission_deg`` (absent: no g5);
- ``[stages]`` the stage windows of the swing-angle metrics (section 4), as offsets from an anchor:
  ``anchor`` ("lowest": each design's own lowest point a; or a crank angle in degrees, 111 for
  paper-x's fixed windows), ``planting_deg`` ([-12, 6] around the anchor),
  ``receiving_point_deg`` (-102: the best receiving point c), ``receiving_deg`` ([-9, 9] around c);
- ``[acceptance]`` the practical limits a design must pass to be ``accepted`` (issue 11);
- ``[problem]`` ``samples`` (crank samples per revolution) and ``compress`` (what the algorithms
  see); ``[campaign]``, ``[hybrid]``, ``[nsga2]``, ``[nsga3]``, ``[history]``, ``[baseline]`` the
  search (see ``study.search.hybrid``).

Validation happens here and only here: one :class:`~study.inputs.designs.InputError` naming the file,
the section, the key and the bad value. The model objects (:class:`~study.model.kinematics.Mechanism`,
:class:`~study.model.metrics.Goals`, ...) are built here from the file; no other module keeps a default
the file cannot change. :func:`run_hash` is what makes results comparable: the settings that change
a run's result, the model and search code, the bounds and the design the reference points use;
not the list of seeds or algorithms, so adding a seed runs only the new one.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from study.errors import InputError
from study.inputs.designs import bounds_deg, data_dir, named_design_deg
from study.model.kinematics import Mechanism
from study.model.metrics import BANDS, DEG, Acceptance, Goals, Stages

#: the defaults of every file: the paper's values of the model sections (sections 3.1, 3.2, 4),
#: and the practical limits and robustness check of issue 11
MODEL_DEFAULTS: dict[str, dict[str, Any]] = {
    "mechanism": {
        "forward_speed_m_s": 0.3,
        "crank_speed_r_min": 60.0,
        "duckbill_length_mm": 300.0,
        "sigma_E": -1,
        "sigma_H": 1,
    },
    "goals": {
        "height_mm": 300.0,
        "lower_band_mm": 200.0,
        "lower_width_mm": 20.0,
        "upper_band_mm": 25.0,
        "upper_width_mm": 200.0,
        "theta10_min_deg": 285.0,
        "theta10_max_deg": 315.0,
        "bands": "continuous",
    },
    "acceptance": {
        "swing_abs_max_deg": 3.0,
        "swing_range_max_deg": 6.0,
        "hole_width_max_mm": 1.5,
        "hole_depths_mm": [60.0, 100.0],
        "vx_max_share_of_forward_speed": 1.0 / 6.0,
        "min_transmission_deg": 30.0,
        "height_max_mm": 450.0,
    },
    "robustness": {
        "length_tolerance_mm": 0.1,
        "angle_tolerance_deg": 0.1,
        "samples": 64,
        "seed": 0,
        "max_designs": 2000,
        "min_share": 0.95,
    },
    "stages": {
        "anchor": "lowest",
        "planting_deg": [-12.0, 6.0],
        "receiving_point_deg": -102.0,
        "receiving_deg": [-9.0, 9.0],
    },
}

#: sections a file may have; keys of the model sections are checked against MODEL_DEFAULTS
SECTIONS = ("mechanism", "goals", "stages", "acceptance", "robustness", "problem", "campaign",
            "hybrid", "nsga2", "nsga3", "history", "baseline", "compare")  # fmt: skip
OPTIONAL_GOAL_KEYS = ("min_transmission_deg",)

#: the studies of a campaign: the paper's problem, and the same under the acceptance criteria
STUDIES = ("paper", "engineering")

#: the code that defines a run's results: every module of these packages (and these modules of the
#: results package, which build the stored rows); a change to any of them makes old results stale
RUN_CODE = ("model", "search", "results/rows.py", "results/fronts.py")
#: the study's own search algorithms (``study.search.hybrid``) and their variants
ALGORITHMS = ("nsga2", "nsga3")
VARIANTS = ("plain", "reference-point")

#: the algorithm comparison (``study.experiments.compare``): the study's defaults, pymoo's own
#: algorithms, the DE phase alone and the paper's goal attainment
COMPARE_DEFAULTS = ("default-nsga2", "default-nsga3")
COMPARE_LIBRARY = ("lib-nsga2", "lib-nsga3", "lib-unsga3", "lib-agemoea2", "lib-ctaea", "lib-smsemoa")
COMPARE_ALGORITHMS = (*COMPARE_DEFAULTS, *COMPARE_LIBRARY, "de-phase", "goal-attainment")
COMPARE_KEYS = (
    "seeds", "budget", "algorithms", "budgets", "every", "goal_attainment_maxiter", "studies", "de_share",
    "paper", "engineering",
)  # fmt: skip

#: settings that choose which runs to do, not what a run gives: outside the hash
RUN_LIST_KEYS = ("algorithms", "seeds", "studies")


@dataclass(frozen=True)
class Config(Mapping):
    """A validated study configuration.

    The model objects are attributes; the search settings are read as sections,
    ``cfg["hybrid"]["pop_size"]`` (read-only: a copy of the file's tables with defaults filled).

    Attributes
    ----------
    mechanism : Mechanism
        Operating point and assembly mode. [mm, mm/s, rad/s]
    goals : Goals
        Goal values and band definition of f1..f5. [mm, rad]
    samples : int
        Crank samples per revolution. [-]
    compress : tuple of float or None
        c of the c asinh(f / c) the algorithms see. [mm, mm, mm, deg, deg]
    source : str
        The file it was read from ("" for a configuration built in code).
    """

    settings: Mapping[str, Mapping[str, Any]]
    mechanism: Mechanism
    goals: Goals
    stages: Stages
    acceptance: Acceptance
    samples: int
    compress: tuple[float, ...] | None
    source: str = ""
    study: str = "paper"  #: "paper" (the five goals, dead points only) or "engineering" (issue 11)

    @property
    def constrained(self) -> bool:
        """True for the engineering study: the acceptance criteria are constraints of the search."""
        return self.study == "engineering"

    def for_study(self, study: str) -> Config:
        """The same configuration for one of the studies ``[campaign] studies``."""
        if study not in STUDIES:
            raise InputError(f"unknown study {study!r}; known: {', '.join(STUDIES)}")
        return dataclasses.replace(self, study=study)

    def __getitem__(self, section: str) -> Mapping[str, Any]:
        return self.settings[section]

    def __iter__(self):
        return iter(self.settings)

    def __len__(self) -> int:
        return len(self.settings)

    @property
    def model(self) -> dict[str, Any]:
        """The model objects as keyword arguments of ``study.model.metrics.evaluate`` and
        ``study.model.kernel.evaluate_fg``: ``evaluate(x, **cfg.model, samples=cfg.samples)``."""
        return {"mechanism": self.mechanism, "goals": self.goals, "stages": self.stages}

    def as_dict(self) -> dict[str, dict[str, Any]]:
        """The whole configuration, defaults filled, as plain data (recorded in every result)."""
        return copy.deepcopy({k: dict(v) for k, v in self.settings.items()})

    def replace(self, **sections: dict) -> Config:
        """A new validated configuration with whole sections replaced."""
        raw = self.as_dict()
        raw.update(copy.deepcopy(sections))
        return build_config(raw, self.source)


def load_config(path: str | os.PathLike | None = None) -> Config:
    """Read and validate a study configuration (``study.toml`` in the data folder by default)."""
    path = Path(path) if path else data_dir() / "study.toml"
    try:
        with open(path, "rb") as fh:
            raw = tomllib.load(fh)
    except FileNotFoundError:
        raise InputError(f"configuration file {str(path)!r} does not exist") from None
    except IsADirectoryError:
        raise InputError(f"configuration file {str(path)!r} is a folder") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"configuration file {str(path)!r} is not valid TOML: {exc}") from None
    return build_config(raw, str(path))


def build_config(raw: Mapping, source: str = "") -> Config:
    """Validate a configuration given as tables (as read from TOML) and build its objects."""
    raw = copy.deepcopy(dict(raw))
    validate_config(raw, source)
    settings = {s: dict(raw.get(s, {})) for s in SECTIONS if s in raw or s in MODEL_DEFAULTS}
    for section, defaults in MODEL_DEFAULTS.items():
        settings[section] = {**defaults, **settings.get(section, {})}
    m, g = settings["mechanism"], settings["goals"]
    mechanism = Mechanism(
        l10=float(m["duckbill_length_mm"]),
        v=1000.0 * float(m["forward_speed_m_s"]),
        omega=2.0 * math.pi * (float(m["crank_speed_r_min"]) / 60.0),
        sigma_E=int(m["sigma_E"]),
        sigma_H=int(m["sigma_H"]),
    )
    goals = Goals(
        height=float(g["height_mm"]),
        lower_band=float(g["lower_band_mm"]),
        lower_width=float(g["lower_width_mm"]),
        upper_band=float(g["upper_band_mm"]),
        upper_width=float(g["upper_width_mm"]),
        theta10_min=float(g["theta10_min_deg"]) * DEG,
        theta10_max=float(g["theta10_max_deg"]) * DEG,
        bands=str(g["bands"]),
        min_transmission=(float(g["min_transmission_deg"]) * DEG if "min_transmission_deg" in g else None),
    )
    st = settings["stages"]
    stages = Stages(
        anchor=None if st["anchor"] == "lowest" else float(st["anchor"]) * DEG,
        planting=(float(st["planting_deg"][0]) * DEG, float(st["planting_deg"][1]) * DEG),
        receiving_point=float(st["receiving_point_deg"]) * DEG,
        receiving=(float(st["receiving_deg"][0]) * DEG, float(st["receiving_deg"][1]) * DEG),
    )
    ac = settings["acceptance"]
    acceptance = Acceptance(
        swing_abs_max=float(ac["swing_abs_max_deg"]) * DEG,
        swing_range_max=float(ac["swing_range_max_deg"]) * DEG,
        hole_width_max=float(ac["hole_width_max_mm"]),
        hole_depths=(float(ac["hole_depths_mm"][0]), float(ac["hole_depths_mm"][1])),
        vx_max_share=float(ac["vx_max_share_of_forward_speed"]),
        min_transmission=float(ac["min_transmission_deg"]) * DEG,
        height_max=float(ac["height_max_mm"]),
    )
    compress = settings["problem"].get("compress")
    return Config(
        settings=settings,
        mechanism=mechanism,
        goals=goals,
        stages=stages,
        acceptance=acceptance,
        samples=int(settings["problem"]["samples"]),
        compress=None if compress is None else tuple(float(c) for c in compress),
        source=source,
    )


# ---------------------------------------------------------------- validation


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def validate_config(cfg: Mapping, source: str = "") -> None:
    """Raise InputError naming the first bad setting (file, section, key, value), before any run."""
    from pymoo.util.ref_dirs import get_reference_directions

    where = f"configuration {source}" if source else "configuration"

    def bad(section: str, key: str, why: str) -> InputError:
        value = cfg.get(section, {}).get(key, "(missing)")
        return InputError(f"{where}: [{section}] {key} = {value!r} {why}")

    def need(section, key):
        try:
            return cfg[section][key]
        except (KeyError, TypeError):
            raise InputError(f"{where}: missing [{section}] {key}") from None

    def positive(section, key):
        v = cfg.get(section, {}).get(key, MODEL_DEFAULTS.get(section, {}).get(key))
        if not _number(v) or v <= 0:
            raise bad(section, key, "must be a positive number")
        return v

    def vector(section, key, n=5, positive_values=False):
        v = need(section, key)
        if not isinstance(v, list) or len(v) != n or not all(_number(e) for e in v):
            raise bad(section, key, f"needs {n} numbers")
        if positive_values and min(v) <= 0:
            raise bad(section, key, f"needs {n} positive numbers")
        return np.asarray(v, dtype=float)

    for section in cfg:
        if section not in SECTIONS:
            raise InputError(f"{where}: unknown section [{section}]; known: {', '.join(SECTIONS)}")
        if not isinstance(cfg[section], Mapping):
            raise InputError(f"{where}: [{section}] must be a table")
    for section, defaults in MODEL_DEFAULTS.items():
        allowed = set(defaults) | (set(OPTIONAL_GOAL_KEYS) if section == "goals" else set())
        for key in cfg.get(section, {}):
            if key not in allowed:
                raise InputError(
                    f"{where}: unknown key [{section}] {key}; known: {', '.join(sorted(allowed))}"
                )

    # [mechanism] (paper 3.1)
    for key in ("forward_speed_m_s", "crank_speed_r_min", "duckbill_length_mm"):
        positive("mechanism", key)
    for key in ("sigma_E", "sigma_H"):
        if cfg.get("mechanism", {}).get(key, -1) not in (-1, 1):
            raise bad("mechanism", key, "must be -1 or +1")
    # [goals] (paper 3.2)
    for key in ("height_mm", "lower_band_mm", "upper_band_mm", "upper_width_mm"):
        positive("goals", key)
    goals = {**MODEL_DEFAULTS["goals"], **cfg.get("goals", {})}
    if not _number(goals["lower_width_mm"]) or goals["lower_width_mm"] < 0:
        raise bad("goals", "lower_width_mm", "must be a non-negative number")
    for key in ("theta10_min_deg", "theta10_max_deg"):
        if not _number(goals[key]):
            raise bad("goals", key, "must be a number (deg)")
    if not goals["theta10_min_deg"] < goals["theta10_max_deg"] <= goals["theta10_min_deg"] + 360.0:
        raise bad("goals", "theta10_max_deg", f"must lie above theta10_min_deg = {goals['theta10_min_deg']}"
                  " and within one turn of it")  # fmt: skip
    if goals["lower_band_mm"] >= goals["height_mm"]:
        raise bad("goals", "lower_band_mm", f"must be smaller than height_mm = {goals['height_mm']}")
    if goals["bands"] not in BANDS:
        raise bad("goals", "bands", f"is unknown; known: {', '.join(BANDS)}")
    if "min_transmission_deg" in goals and not (
        _number(goals["min_transmission_deg"]) and 0 < goals["min_transmission_deg"] < 90
    ):
        raise bad("goals", "min_transmission_deg", "must lie between 0 and 90 deg")

    # [stages] (paper 4)
    stages = {**MODEL_DEFAULTS["stages"], **cfg.get("stages", {})}
    if stages["anchor"] != "lowest" and not _number(stages["anchor"]):
        raise bad("stages", "anchor", 'must be "lowest" or a crank angle in deg')
    for key in ("planting_deg", "receiving_deg"):
        v = stages[key]
        if not (
            isinstance(v, list) and len(v) == 2 and all(_number(e) for e in v) and v[0] < v[1] <= v[0] + 360
        ):
            raise bad("stages", key, "needs two offsets [from, to] in deg, from < to, within one turn")
    if not _number(stages["receiving_point_deg"]):
        raise bad("stages", "receiving_point_deg", "must be a number (deg)")

    # [acceptance] (issue 11: practical limits)
    acc = {**MODEL_DEFAULTS["acceptance"], **cfg.get("acceptance", {})}
    for key in ("swing_abs_max_deg", "swing_range_max_deg", "hole_width_max_mm",
                "vx_max_share_of_forward_speed", "min_transmission_deg", "height_max_mm"):  # fmt: skip
        if not _number(acc[key]) or acc[key] <= 0:
            raise bad("acceptance", key, "must be a positive number")
    if acc["min_transmission_deg"] >= 90:
        raise bad("acceptance", "min_transmission_deg", "must lie below 90 deg")
    d = acc["hole_depths_mm"]
    if not (isinstance(d, list) and len(d) == 2 and all(_number(e) for e in d) and 0 < d[0] < d[1]):
        raise bad("acceptance", "hole_depths_mm", "needs two depths [from, to] in mm, 0 < from < to")

    # [robustness] (issue 11: the tolerance Monte Carlo of the recommendation)
    rob = {**MODEL_DEFAULTS["robustness"], **cfg.get("robustness", {})}
    for key in ("length_tolerance_mm", "angle_tolerance_deg"):
        if not _number(rob[key]) or rob[key] < 0:
            raise bad("robustness", key, "must be a number >= 0")
    for key, least in (("samples", 1), ("seed", 0), ("max_designs", 1)):
        if not isinstance(rob[key], int) or isinstance(rob[key], bool) or rob[key] < least:
            raise bad("robustness", key, f"must be an integer >= {least}")
    if not _number(rob["min_share"]) or not 0 < rob["min_share"] <= 1:
        raise bad("robustness", "min_share", "must lie in (0, 1]")

    # [problem]
    samples = need("problem", "samples")
    if not isinstance(samples, int) or isinstance(samples, bool) or samples < 8:
        raise bad("problem", "samples", "must be an integer >= 8")
    if cfg["problem"].get("compress") is not None:
        vector("problem", "compress", positive_values=True)
    for key in cfg["problem"]:
        if key not in ("samples", "compress"):
            raise InputError(f"{where}: unknown key [problem] {key}; known: compress, samples")

    # the search
    algorithms = need("campaign", "algorithms")
    if not isinstance(algorithms, list) or not algorithms:
        raise bad("campaign", "algorithms", f"must be a list of algorithms out of {', '.join(ALGORITHMS)}")
    for a in algorithms:
        if a not in ALGORITHMS:
            raise InputError(f"{where}: unknown algorithm {a!r}; known: {', '.join(ALGORITHMS)}")
    studies = cfg["campaign"].get("studies", ["paper"])
    if not isinstance(studies, list) or not studies or any(s not in STUDIES for s in studies):
        raise bad("campaign", "studies", f"must be a list of studies out of {', '.join(STUDIES)}")
    seeds = need("campaign", "seeds")
    if (
        not isinstance(seeds, list)
        or not seeds
        or any(not isinstance(s, int) or isinstance(s, bool) or s < 0 for s in seeds)
        or len(set(seeds)) != len(seeds)
    ):
        raise bad("campaign", "seeds", "must be distinct non-negative integers")
    for section in [*algorithms, "hybrid"]:
        for key in ("pop_size", "n_gen"):
            v = need(section, key)
            if not isinstance(v, int) or isinstance(v, bool) or v < (1 if key == "pop_size" else 0):
                raise bad(
                    section, key, "must be a non-negative integer" + (" >= 1" if key == "pop_size" else "")
                )
    for a in algorithms:
        variant = cfg[a].get("variant", "plain")
        if variant not in VARIANTS:
            raise bad(a, "variant", f"is unknown; known: {', '.join(VARIANTS)}")
    for key in ("aspiration", "beyond_paper"):
        if key in cfg["campaign"]:
            vector("campaign", key)
    n_points = 1 + ("beyond_paper" in cfg["campaign"])
    if "nsga3" in algorithms:
        c = cfg["nsga3"]
        n_part = need("nsga3", "n_partitions")
        if not isinstance(n_part, int) or n_part < 1:
            raise bad("nsga3", "n_partitions", "must be an integer >= 1")
        n_dirs = len(get_reference_directions("das-dennis", 5, n_partitions=n_part))
        if c.get("variant", "plain") == "reference-point":
            expected = n_points * n_dirs + 5
            if c["pop_size"] != expected:
                raise bad("nsga3", "pop_size", f"but R-NSGA-III with {n_points} reference points x"
                          f" {n_dirs} directions + 5 has {expected}")  # fmt: skip
        elif c["pop_size"] < n_dirs:
            raise bad("nsga3", "pop_size", f"is smaller than its {n_dirs} reference directions")
    every = need("history", "every")
    if not isinstance(every, int) or every < 1:
        raise bad("history", "every", "must be an integer >= 1")
    ideal, nadir = vector("history", "ideal"), vector("history", "nadir")
    if np.any(nadir <= ideal):
        raise bad("history", "nadir", f"must lie above ideal = {ideal.tolist()} in every objective")
    vector("hybrid", "scales", positive_values=True)
    extra = (("everywhere_n_gen", 0), ("everywhere_partitions", 1), ("attainment_n_gen", 0),
             ("attainment_populations", 0))  # fmt: skip
    for key, least in extra:
        v = cfg["hybrid"].get(key, least)
        if not isinstance(v, int) or isinstance(v, bool) or v < least:
            raise bad("hybrid", key, f"must be an integer >= {least}")
    if not isinstance(cfg["hybrid"].get("start_from_archive", False), bool):
        raise bad("hybrid", "start_from_archive", "must be true or false")
    if cfg["hybrid"].get("attainment_n_gen", 0) > 0 and cfg["hybrid"].get("attainment_populations", 0) > 0:
        vector("hybrid", "attainment_scales", positive_values=True)
    if "baseline" in cfg:
        vector("baseline", "weights", positive_values=True)
    if "compare" in cfg:  # the algorithm comparison (study.experiments.compare)
        validate_compare(cfg["compare"], where)
    lb, ub = bounds_deg()
    if np.any(lb > ub):
        k = int(np.argmax(lb > ub))
        raise InputError(f"bounds: lb > ub for variable {k + 1} ({lb[k]} > {ub[k]})")


def validate_compare(c: dict, where: str = "configuration") -> None:
    """Raise InputError naming the first bad key of a ``[compare]`` table."""
    for key in c:
        if key not in COMPARE_KEYS:
            raise InputError(f"{where}: unknown key [compare] {key}; known: {', '.join(COMPARE_KEYS)}")
    seeds = c.get("seeds", [1])
    if (
        not isinstance(seeds, list)
        or not seeds
        or any(not isinstance(s, int) or isinstance(s, bool) or s < 0 for s in seeds)
        or len(set(seeds)) != len(seeds)
    ):
        raise InputError(f"{where}: [compare] seeds = {seeds!r} must be distinct non-negative integers")
    for key in ("budget", "every", "goal_attainment_maxiter"):
        v = c.get(key, 1)
        if not isinstance(v, int) or isinstance(v, bool) or v < 1:
            raise InputError(f"{where}: [compare] {key} = {v!r} must be a positive integer")
    algorithms = c.get("algorithms", list(COMPARE_ALGORITHMS))
    if not isinstance(algorithms, list) or not algorithms:
        raise InputError(
            f"{where}: [compare] algorithms = {algorithms!r} must be a list out of"
            f" {', '.join(COMPARE_ALGORITHMS)}"
        )
    for a in algorithms:
        if a not in COMPARE_ALGORITHMS:
            raise InputError(
                f"{where}: [compare] unknown algorithm {a!r}; known: {', '.join(COMPARE_ALGORITHMS)}"
            )
    for a, v in dict(c.get("budgets", {})).items():
        if a not in COMPARE_ALGORITHMS:
            raise InputError(f"{where}: [compare.budgets] unknown algorithm {a!r}")
        if not isinstance(v, int) or isinstance(v, bool) or v < 1:
            raise InputError(f"{where}: [compare.budgets] {a} = {v!r} must be a positive integer")
    for table, t in [("compare", c)] + [(f"compare.{s}", c[s]) for s in ("paper", "engineering") if s in c]:
        if not isinstance(t, dict):
            raise InputError(f"{where}: [{table}] must be a table")
        if table != "compare":
            for key in t:
                if key not in ("budget", "de_share"):
                    raise InputError(f"{where}: unknown key [{table}] {key}; known: budget, de_share")
            v = t.get("budget", 1)
            if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                raise InputError(f"{where}: [{table}] budget = {v!r} must be a positive integer")
        share = t.get("de_share", 0.5)
        if not isinstance(share, (int, float)) or isinstance(share, bool) or not 0 < share < 1:
            raise InputError(f"{where}: [{table}] de_share = {share!r} must lie between 0 and 1")
    studies = c.get("studies", ["paper"])
    if (
        not isinstance(studies, list)
        or not studies
        or any(s not in ("paper", "engineering") for s in studies)
    ):
        raise InputError(f"{where}: [compare] studies = {studies!r} must be a list out of paper, engineering")


# ---------------------------------------------------------------- what makes results comparable


def _code_digest() -> str:
    """SHA-256 of the code of ``RUN_CODE``: every file's path in the package and its bytes."""
    package = Path(__file__).resolve().parents[1]
    files = []
    for part in RUN_CODE:
        path = package / part
        files += sorted(path.rglob("*.py")) if path.is_dir() else [path]
    digest = hashlib.sha256()
    for f in files:
        digest.update(f.relative_to(package).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    return digest.hexdigest()


def _digest(obj: Any) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=float).encode()).hexdigest()[:16]


def model_identity(cfg: Config) -> dict:
    """What defines the problem and its evaluation: model sections, bounds, the reference design
    (paper-x, whose objectives the reference points and dominance use), and the code."""
    lb, ub = bounds_deg()
    model = {k: cfg.settings[k] for k in ("mechanism", "goals", "stages", "acceptance", "problem")
             if k in cfg.settings}  # fmt: skip
    return {
        "model": model,
        "lb": lb.tolist(),
        "ub": ub.tolist(),
        "paper_x": named_design_deg("paper-x").tolist(),
        "objects": [repr(cfg.mechanism), repr(cfg.goals), cfg.samples, cfg.compress],
        "code": _code_digest(),
    }


def run_hash(cfg: Config, algorithm: str) -> str:
    """Hash of what changes one run's result: the model identity, the search settings that run
    uses (campaign reference points, hybrid phase, its algorithm's section, history), not the
    list of seeds or algorithms."""
    campaign = {k: v for k, v in cfg.settings["campaign"].items() if k not in RUN_LIST_KEYS}
    return _digest(
        {
            **model_identity(cfg),
            "study": cfg.study,
            "campaign": campaign,
            "hybrid": cfg.settings["hybrid"],
            "algorithm": algorithm,
            "algorithm_settings": cfg.settings[algorithm],
            "history": cfg.settings["history"],
        }
    )


def config_hash(cfg: Config) -> str:
    """Hash of the whole study: every run's hash and the baseline's settings (derived products)."""
    return _digest(
        {
            "runs": {a: run_hash(cfg, a) for a in sorted(cfg["campaign"]["algorithms"])},
            "seeds": sorted(cfg["campaign"]["seeds"]),
            "baseline": cfg.settings.get("baseline"),
        }
    )


def baseline_hash(cfg: Config) -> str:
    """Hash of what changes the goal-attainment baseline: the model identity and its settings."""
    return _digest({**model_identity(cfg), "baseline": cfg.settings.get("baseline")})
