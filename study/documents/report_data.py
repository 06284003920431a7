"""The stored results the report reads, read once and shared by every section
(``study.documents.sections``): each study's global Pareto front, runs and history, the
recommendation and the baseline, checked against the configuration they were made with.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from study.errors import InputError
from study.inputs.config import Config
from study.inputs.designs import design_deg_from_row
from study.model.records import F_COLS
from study.model.units import to_core
from study.results.identity import run_hash
from study.results.layout import Layout, StudyFolder
from study.results.store import read_meta, read_table
from study.search.problem import paper_objectives


@dataclass(frozen=True)
class StudyResults:
    """One study's stored results: its global Pareto front, its runs and their stored designs."""

    name: str
    front: pd.DataFrame  #: the global Pareto front (non-dominated union of the runs' archives)
    summary: dict  #: the front file's metadata: counts, runs, the set it counts
    runs: pd.DataFrame  #: one row per run: the metadata of its front file
    history: pd.DataFrame
    #: every run's archive (``archive/``), f1..f5 and the verdicts only, with algorithm and seed
    archives: pd.DataFrame = field(default_factory=pd.DataFrame)
    #: every run's designs beating paper-x everywhere (``everywhere/``), the same columns
    everywhere: pd.DataFrame = field(default_factory=pd.DataFrame)
    #: the non-dominated union of ``everywhere`` (``everywhere_front/``)
    everywhere_front: pd.DataFrame = field(default_factory=pd.DataFrame)

    @property
    def run_keys(self) -> list[tuple[str, int]]:
        """The study's runs as (algorithm, seed), in that order."""
        keys = {(str(a), int(s)) for a, s in zip(self.runs["algorithm"], self.runs["seed"])}
        return sorted(keys)


@dataclass(frozen=True)
class Results:
    """The stored results the report reads (read once, shared by every section)."""

    cfg: Config
    studies: dict[str, StudyResults]
    rec: pd.DataFrame
    rec_meta: dict
    base: pd.DataFrame

    @property
    def paper(self) -> StudyResults:
        return self.studies["paper"]

    @property
    def samples(self) -> int:
        """Crank samples of the campaign's problem. [-]"""
        return self.cfg.samples

    @cached_property
    def f_paper(self) -> np.ndarray:
        """paper-x's f1..f5 in the campaign's problem, at the configured operating point."""
        return paper_objectives(self.samples, self.cfg.mechanism, self.cfg.goals)


#: the columns of the runs' stored designs the report counts in (besides algorithm and seed)
RUN_COLUMNS = [*F_COLS, "dominates_paper", "meets_all_goals", "accepted", "beats_paper_everywhere"]


def load_study(folder: StudyFolder, name: str) -> StudyResults:
    """A study's global front, run metadata and history, every run's archive and designs beating
    paper-x everywhere (``RUN_COLUMNS``) and their everywhere front; a damaged file is named."""
    runs = pd.DataFrame([read_meta(p) for p in folder.run_files("pareto")])
    return StudyResults(
        name=name,
        front=folder.load_front(),
        summary=read_meta(folder.front),
        runs=runs,
        history=folder.load_runs("history"),
        archives=folder.load_runs("archive", RUN_COLUMNS),
        everywhere=folder.load_runs("everywhere", RUN_COLUMNS),
        everywhere_front=folder.load_everywhere_front(),
    )


def load_results(root: Path, cfg: Config) -> Results:
    """Read every study's results, the recommendation and the baseline."""
    layout = Layout(root)
    studies = {s: load_study(layout.study(s), s) for s in cfg.campaign_studies}
    for st in studies.values():
        made = set(st.runs["config_hash"])
        want = {run_hash(cfg.for_study(st.name), a) for a in st.runs["algorithm"]}
        if not made <= want:
            raise InputError(
                f"the results in {layout.study(st.name).root} were made with another configuration than"
                f" {cfg.source or 'the default one'}: pass the --config they were made with"
            )
    return Results(
        cfg=cfg,
        studies=studies,
        rec=read_table(layout.recommended),
        rec_meta=read_meta(layout.recommended),
        base=read_table(layout.study("paper").baseline),
    )


def design_core(row) -> np.ndarray:
    """The design of a stored row in core units (mm, rad)."""
    return to_core(design_deg_from_row(row))
