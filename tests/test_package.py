"""The package where engineers work: its data found from anywhere, the user's matplotlib backend
kept, a quiet closed pipe, an installable wheel with its data (issue 14 item 3)."""

import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
INPUTS = ("designs.toml", "paper_reported.toml", "study.toml")


def python(code: str, cwd: Path, **env: str) -> subprocess.CompletedProcess:
    """Run ``code`` with this checkout's package importable, from ``cwd``, STUDY_DATA unset."""
    environ = {k: v for k, v in os.environ.items() if k != "STUDY_DATA"}
    environ["PYTHONPATH"] = str(ROOT)
    environ.update(env)
    return subprocess.run(
        [sys.executable, "-c", code], cwd=cwd, env=environ, capture_output=True, text=True, timeout=600
    )


def test_packaged_data_is_found_from_another_folder(tmp_path):
    """STUDY_DATA unset and no data/ in the working folder: the inputs come with the package."""
    p = python(
        "import study.inputs.designs as d; print(d.data_dir()); print(d.named_design_deg('paper-x')[0])",
        tmp_path,
    )
    assert p.returncode == 0, p.stderr
    folder, l1 = p.stdout.split()
    assert all((Path(folder) / name).is_file() for name in INPUTS)
    assert float(l1) == 198.2  # paper section 3.4: l1 of X


def _inputs_with_l1(folder: Path, l1: float) -> Path:
    """A copy of the inputs whose paper-x has another l1. [mm]"""
    folder.mkdir(parents=True)
    for name in INPUTS:
        shutil.copy(ROOT / "data" / name, folder / name)
    text = (folder / "designs.toml").read_text()
    assert "l1_mm = 198.2" in text
    (folder / "designs.toml").write_text(text.replace("l1_mm = 198.2", f"l1_mm = {l1}", 1))
    return folder


def test_lookup_order_study_data_then_cwd_data_then_package(tmp_path):
    _inputs_with_l1(tmp_path / "work" / "data", 111.0)
    own = _inputs_with_l1(tmp_path / "own", 222.0)
    code = "import study.inputs.designs as d; print(d.named_design_deg('paper-x')[0])"
    assert python(code, tmp_path / "work").stdout.split() == ["111.0"]
    assert python(code, tmp_path / "work", STUDY_DATA=str(own)).stdout.split() == ["222.0"]
    assert python(code, tmp_path).stdout.split() == ["198.2"]
    # a data/ folder that is not the study's inputs is passed over
    (tmp_path / "other" / "data").mkdir(parents=True)
    assert python(code, tmp_path / "other").stdout.split() == ["198.2"]


def test_bad_study_data_is_one_line_exit_2(tmp_path):
    environ = {**os.environ, "PYTHONPATH": str(ROOT), "STUDY_DATA": str(tmp_path / "nowhere")}
    p = subprocess.run(
        [sys.executable, "-m", "study", "evaluate", "--design", "paper-x"],
        cwd=tmp_path, env=environ, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert p.returncode == 2
    assert "STUDY_DATA" in p.stderr and "nowhere" in p.stderr
    assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("module", ["study.figures.plots", "study.documents.report"])
def test_import_keeps_the_matplotlib_backend(tmp_path, module):
    code = (
        "import matplotlib; before = matplotlib.get_backend();"
        f" import {module}; print(before, matplotlib.get_backend())"
    )
    p = python(code, tmp_path, MPLBACKEND="svg")
    assert p.returncode == 0, p.stderr
    before, after = p.stdout.split()
    assert before == after == "svg"


def test_closed_pipe_exits_quietly(tmp_path):
    """`python -m study evaluate --design paper-x | head -1`: no BrokenPipeError traceback. The
    reader here closes before the command writes its first byte."""
    environ = {**os.environ, "PYTHONPATH": str(ROOT)}
    p = subprocess.Popen(
        [sys.executable, "-m", "study", "evaluate", "--design", "paper-x"],
        cwd=tmp_path, env=environ, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )  # fmt: skip
    p.stdout.close()
    err = p.stderr.read().decode()
    p.stderr.close()
    assert p.wait(timeout=600) == 141  # as a Unix tool killed by SIGPIPE
    assert err == ""


@pytest.mark.slow
def test_wheel_carries_the_inputs_once(tmp_path):
    """A wheel built from the checkout holds study/data/*.toml, and no results."""
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, src / name)
    shutil.copytree(ROOT / "study", src / "study", ignore=shutil.ignore_patterns("__pycache__"))
    (src / "data").mkdir()
    for name in INPUTS:
        shutil.copy(ROOT / "data" / name, src / "data" / name)
    (src / "data" / "pareto").mkdir()  # a results folder the wheel must leave out
    (src / "data" / "pareto" / "front.parquet").write_bytes(b"PAR1")
    p = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
         "-w", str(tmp_path), "."],
        cwd=src, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    (wheel,) = tmp_path.glob("study-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert sorted(n for n in names if n.startswith("study/data/")) == [
        f"study/data/{n}" for n in sorted(INPUTS)
    ]
    assert not [n for n in names if n.endswith(".parquet")]
    # every module of the checkout (a package left out of pyproject's list breaks `python -m study`)
    modules = {p.relative_to(ROOT).as_posix() for p in (ROOT / "study").rglob("*.py")}
    assert sorted(modules - set(names)) == []
    assert any(n.endswith("licenses/LICENSE") or n.endswith("/LICENSE") for n in names)


def _run_notebook(cwd: Path, monkeypatch, results: Path | None = None):
    import nbformat
    from nbclient import NotebookClient

    monkeypatch.setenv("PYTHONPATH", str(ROOT))
    monkeypatch.delenv("STUDY_DATA", raising=False)
    # as in a notebook: the kernel's own inline backend (`make test` exports MPLBACKEND=Agg)
    monkeypatch.delenv("MPLBACKEND", raising=False)
    if results is None:
        monkeypatch.delenv("STUDY_RESULTS", raising=False)
    else:
        monkeypatch.setenv("STUDY_RESULTS", str(results))
    nb = nbformat.read(ROOT / "examples" / "explore_a_design.ipynb", as_version=4)
    NotebookClient(
        nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(cwd)}}
    ).execute()
    return nb


def _text(nb) -> str:
    out = []
    for cell in nb.cells:
        for o in cell.get("outputs", []):
            out.append(o.get("text", "") + str(o.get("data", {}).get("text/plain", "")))
    return "\n".join(out)


def test_example_notebook_runs_without_results(tmp_path, monkeypatch):
    nb = _run_notebook(tmp_path, monkeypatch)
    text = _text(nb)
    assert "no fronts under data" in text
    height = float(re.search(r"height_mm\s+([-\d.]+)", text).group(1))
    assert abs(height - 300.0) < 0.5  # paper section 4: the path height of X is 300 mm
    assert any("image/png" in o.get("data", {}) for o in nb.cells[-1].outputs)


@pytest.mark.slow
def test_example_notebook_reads_the_fronts(tiny_results, tmp_path, monkeypatch):
    import pandas as pd

    nb = _run_notebook(tmp_path, monkeypatch, tiny_results)
    front = pd.read_parquet(tiny_results / "pareto")
    assert f"{len(front)} designs; {int(front.dominates_paper.sum())} better" in _text(nb)


def test_atomic_path_renames_on_success_and_leaves_nothing_on_failure(tmp_path):
    import pandas as pd

    from study.results.store import SCHEMA_VERSION, atomic_path, read_meta, write_parquet

    target = tmp_path / "sub" / "fig.png"
    with atomic_path(target) as tmp:
        assert tmp.parent == target.parent and tmp.suffix == ".png" and tmp != target
        tmp.write_bytes(b"whole")
    assert target.read_bytes() == b"whole"
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_bytes(b"half")
        raise RuntimeError("writer failed")
    assert target.read_bytes() == b"whole" and sorted(p.name for p in target.parent.iterdir()) == ["fig.png"]
    path = write_parquet(pd.DataFrame({"a": [1]}), tmp_path / "r.parquet", {"seed": 3})
    assert read_meta(path) == {"seed": 3, "schema_version": SCHEMA_VERSION} and SCHEMA_VERSION == 2


def _mode(path) -> int:
    return path.stat().st_mode & 0o777


@pytest.mark.parametrize("proc", [True, False], ids=["proc", "no-proc"])
def test_the_umask_is_read_without_being_changed(umask, proc, monkeypatch, tmp_path):
    """/proc/self/status where it is there, else os.umask set and restored; the same value."""
    import os

    from study.results import store
    from study.results.store import current_umask, umask_mode

    if not proc:
        monkeypatch.setattr(store, "PROC_STATUS", str(tmp_path / "no-proc"))
    elif not Path(store.PROC_STATUS).exists():
        pytest.skip(f"{store.PROC_STATUS} is not on this system (the no-proc case covers it)")
    assert current_umask() == umask and os.umask(umask) == umask  # read, and left as it was
    assert umask_mode() == {0o022: 0o644, 0o077: 0o600}[umask]
    assert umask_mode(0o777) == {0o022: 0o755, 0o077: 0o700}[umask]


def test_files_get_the_mode_of_the_umask(umask, tmp_path):
    """Every writer of the results and the report (Parquet, text, figures, the GIF, the
    explorer's picture): 0644 under umask 022, readable by others; 0600 under 077. mkstemp's own
    0600 is not kept."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    from study.app.explorer.screenshot import _write_atomically
    from study.documents.markdown import save_figure
    from study.results.store import atomic_path, write_parquet, write_text_atomic

    written = [
        write_parquet(pd.DataFrame({"a": [1]}), tmp_path / "front" / "front.parquet", {"seed": 3}),
        write_text_atomic(tmp_path / "report.md", "# report\n"),
        _write_atomically(tmp_path / "explorer.png", b"\x89PNG"),
    ]
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    save_figure(fig, tmp_path / "figures" / "paper_path.png")  # and its SVG copy
    written += [tmp_path / "figures" / "paper_path.png", tmp_path / "figures" / "paper_path.svg"]
    with atomic_path(tmp_path / "figures" / "anim.gif") as tmp:  # the report's GIF (PillowWriter)
        tmp.write_bytes(b"GIF89a")
    written.append(tmp_path / "figures" / "anim.gif")
    mode = {0o022: 0o644, 0o077: 0o600}[umask]
    assert {p.name: oct(_mode(p)) for p in written} == {p.name: oct(mode) for p in written}
    assert all(bool(_mode(p) & 0o044) == (umask == 0o022) for p in written)  # others read: 022 only
    assert sorted(p.name for p in tmp_path.rglob(".*")) == []  # no temporary file left
