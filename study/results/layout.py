"""The results folder: the one owner of where every result file lives.

::

    ROOT/                                   the paper study's folder (``Layout.study("paper")``)
        pareto/algorithm=A/seed=S/front.parquet         pymoo's final population front of a run
        archive/algorithm=A/seed=S/archive.parquet      every non-dominated feasible design it saw
        history/algorithm=A/seed=S/history.parquet      convergence per recorded generation
        snapshots/algorithm=A/seed=S/snapshots.parquet  the front at each record (for IGD+)
        everywhere/algorithm=A/seed=S/everywhere.parquet  its designs beating paper-x everywhere
        front/front.parquet                             the study's global Pareto front
        everywhere_front/everywhere_front.parquet       the non-dominated union of ``everywhere/``
        baseline/goal_attainment.parquet                the paper's method solved again
    ROOT/engineering/                       the engineering study's folder: the same layout
    ROOT/spacing/                           the multi-spacing study (``make spacing``): pareto/
                                            (each run's archive), front/, closest/closest.parquet,
                                            reach/reach.parquet (per adjustment set)
    ROOT/retune/NAME.parquet                a design re-tuned for other spacings
    ROOT/recommended.parquet                the recommended design and its reason
    ROOT/compare/  ROOT/questions/  ROOT/sensitivity/  ROOT/bench/   the experiments' products

``pandas.read_parquet(ROOT / "pareto")`` gives one DataFrame of every run's front. Every other
module asks this one for a path; none spells a path of its own.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from study.errors import InputError
from study.results.store import read_table

#: the per-run datasets of a study folder: folder name -> file name of a run
RUN_FILES = {
    "pareto": "front.parquet",
    "archive": "archive.parquet",
    "history": "history.parquet",
    "snapshots": "snapshots.parquet",
    "everywhere": "everywhere.parquet",
}


@dataclass(frozen=True)
class StudyFolder:
    """One study's results folder (``root``): its runs and its derived products."""

    root: Path

    def run_file(self, kind: str, algorithm: str, seed: int) -> Path:
        """The file of one run's dataset ``kind`` (a key of ``RUN_FILES``)."""
        return self.root / kind / f"algorithm={algorithm}" / f"seed={int(seed)}" / RUN_FILES[kind]

    def run_files(self, kind: str) -> list[Path]:
        """Every stored run's file of dataset ``kind``, in (algorithm, seed) folder order."""
        return sorted((self.root / kind).glob(f"algorithm=*/seed=*/{RUN_FILES[kind]}"))

    def dataset(self, kind: str) -> Path:
        """The folder of a per-run dataset: ``pandas.read_parquet`` reads it as one frame."""
        return self.root / kind

    @property
    def front(self) -> Path:
        """The study's global Pareto front."""
        return self.root / "front" / "front.parquet"

    @property
    def everywhere_front(self) -> Path:
        """The non-dominated union of the runs' designs beating paper-x everywhere."""
        return self.root / "everywhere_front" / "everywhere_front.parquet"

    @property
    def closest(self) -> Path:
        """Each run's least violating design (the multi-spacing study: how close it came)."""
        return self.root / "closest" / "closest.parquet"

    @property
    def reach(self) -> Path:
        """The widest interval of spacings each adjustment set serves (the multi-spacing study)."""
        return self.root / "reach" / "reach.parquet"

    @property
    def baseline(self) -> Path:
        """The paper's goal attainment, solved again (the paper study only)."""
        return self.root / "baseline" / "goal_attainment.parquet"

    def load_front(self) -> pd.DataFrame:
        """The global Pareto front as a frame; a missing or damaged file is named."""
        return read_table(self.root / "front")

    def load_everywhere_front(self) -> pd.DataFrame:
        """The non-dominated union of the runs' designs beating paper-x everywhere, as a frame; a
        missing or damaged file is named."""
        return read_table(self.everywhere_front)

    def load_runs(self, kind: str, columns: list[str] | None = None) -> pd.DataFrame:
        """Every run's file of dataset ``kind`` as one frame, with ``algorithm`` (str) and
        ``seed`` (int) from the partition folders (``columns``: only those besides); a damaged
        file is named."""
        wanted = None if columns is None else [*dict.fromkeys([*columns, "algorithm", "seed"])]
        df = read_table(self.dataset(kind), wanted)
        df["algorithm"] = df["algorithm"].astype(str)
        df["seed"] = df["seed"].astype(int)
        return df


@dataclass(frozen=True)
class Layout:
    """The results folder ``root`` of every study and experiment."""

    root: Path

    def __post_init__(self):
        object.__setattr__(self, "root", Path(self.root))

    def study(self, name: str) -> StudyFolder:
        """A study's folder: the paper's problem in ``root`` itself (so
        ``pandas.read_parquet("data/pareto")`` stays the paper's), the others in ``root/NAME``."""
        return StudyFolder(self.root if name == "paper" else self.root / name)

    def study_fronts(self, studies) -> dict[str, pd.DataFrame]:
        """The global Pareto front of each of ``studies`` (names), in their order."""
        return {name: self.study(name).load_front() for name in studies}

    @property
    def recommended(self) -> Path:
        """The recommended design, chosen over every study's global front."""
        return self.root / "recommended.parquet"

    @property
    def compare(self) -> Path:
        """The algorithm comparison's folder (``runs.parquet`` written last)."""
        return self.root / "compare"

    def compare_archive(self, study: str, algorithm: str, seed: int) -> Path:
        """One comparison run's archive (its objective vectors)."""
        run = f"study={study}/algorithm={algorithm}/seed={int(seed)}"
        return self.compare / "archive" / run / "archive.parquet"

    @property
    def compare_history(self) -> Path:
        """The comparison's convergence table: the archive's indicators over every run."""
        return self.compare / RUN_FILES["history"]

    def compare_run(self, study: str, algorithm: str, seed: int) -> Path:
        """One comparison run's row as it arrived (its history and archive beside it:
        :meth:`compare_run_parts`): what a killed comparison continues from."""
        run = f"study={study}/algorithm={algorithm}/seed={int(seed)}"
        return self.compare / "runs" / run / "run.parquet"

    def compare_run_parts(self, study: str, algorithm: str, seed: int) -> tuple[Path, Path]:
        """The archive (f1..f5) and the history stored beside one run's row as it arrived."""
        folder = self.compare_run(study, algorithm, seed).parent
        return folder / RUN_FILES["archive"], folder / RUN_FILES["history"]

    @property
    def questions(self) -> Path:
        """The open questions' table."""
        return self.root / "questions" / "questions.parquet"

    def retune(self, design: str) -> Path:
        """One design re-tuned for a list of spacings (``python -m study retune``)."""
        return self.root / "retune" / f"{design}.parquet"

    @property
    def sensitivity(self) -> Path:
        """The sensitivity study's folder."""
        return self.root / "sensitivity"


def check_output_dir(path: Path | str, what: str = "output folder") -> Path:
    """Check, before any work, that ``path`` is or can become a writable folder.

    Raises InputError naming the path when it, or a folder above it, is a file, or when it
    cannot be created or written. Creates nothing: a folder that does not exist yet is checked
    through its nearest existing parent.
    """
    path = Path(path)
    probe = path
    while True:
        if probe.exists():
            if not probe.is_dir():
                where = "" if probe == path else f" ({str(probe)!r} is a file)"
                raise InputError(f"{what} {str(path)!r} is not a folder{where}")
            if not os.access(probe, os.W_OK | os.X_OK):
                raise InputError(f"{what} {str(path)!r} cannot be written (no permission on {str(probe)!r})")
            return path
        if probe.parent == probe:
            raise InputError(f"{what} {str(path)!r} cannot be created")
        probe = probe.parent
