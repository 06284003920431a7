"""What the commands share: the configuration option, number types for argparse, the designs a
command is given (``--design``, ``--x``, ``--row``; ``recommended`` and ``recommended-STUDY``
wherever a design is taken, one message when none is given) and the folders a command writes
into (checked before any work)."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from study.errors import InputError
from study.inputs.designs import design_deg_from_row, named_design_deg, parse_design_deg, parse_row_spec
from study.results.layout import check_output_dir

CONFIG_HELP = "study configuration (default: study.toml in the data folder, see README)"
#: what a command calls the folders of results it writes into
RESULTS = "results folder"


def add_config(parser: argparse.ArgumentParser) -> None:
    """The ``--config`` option (a command reads the configuration by :func:`config`)."""
    parser.add_argument("--config", default=None, help=CONFIG_HELP)


def config(args):
    """The study configuration of ``--config`` (default: study.toml in the data folder)."""
    from study.inputs.config import load_config

    return load_config(args.config)


def sample_count(text: str) -> int:
    """``--samples``: an integer of at least 8. [-]"""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--samples {text!r} is not an integer") from None
    if n < 8:
        raise argparse.ArgumentTypeError(f"--samples {n} must be at least 8")
    return n


def positive(text: str) -> float:
    """A positive finite number from the command line; one message naming it otherwise."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"{text!r} must be a positive finite number")
    return value


def at_least_one(option: str, value: int | None) -> None:
    """A count option (``--workers``, ``--n-gen``, ``--top``): not given, or at least 1; one
    InputError naming the option and its value otherwise."""
    if value is not None and value < 1:
        raise InputError(f"{option} {value} must be at least 1")


def add_seeded_search(parser: argparse.ArgumentParser, writes: str) -> None:
    """``--data`` (the root folder; the command writes DATA/``writes``), ``--seed`` (repeat) and
    ``--n-gen`` of a seeded DE search. Defaults None: an option not given keeps the default of
    the command's settings (declared once, on their field; :func:`seeded_settings`)."""
    parser.add_argument("--data", default="data", help=f"root folder (writes DATA/{writes})")
    parser.add_argument("--seed", type=int, action="append", help="a seed (repeat; default: the settings')")
    parser.add_argument(
        "--n-gen", type=int, default=None, help="DE generations per seed (default: the settings')"
    )


def seeded_settings(args, settings):
    """``settings`` (a dataclass of a seeded search, with ``seeds`` and ``n_gen``) with the
    ``--seed`` and ``--n-gen`` of :func:`add_seeded_search` where given, each checked: one
    InputError naming the bad value."""
    from dataclasses import replace

    from study.inputs.validation import check_seeds

    given = {}
    if args.seed:
        given["seeds"] = check_seeds(args.seed, "--seed")
    at_least_one("--n-gen", args.n_gen)
    if args.n_gen is not None:
        given["n_gen"] = args.n_gen
    return replace(settings, **given)


# ---------------------------------------------------------------- designs

#: how the message of a missing design names each design option
DESIGN_OPTIONS = {
    "design": "--design NAME (a named design, recommended or recommended-STUDY)",
    "row": "--row FILE:INDEX",
    "x": "--x VALUES",
}


def design_wanted(how: str, options: Sequence[str], got: int | None = None) -> InputError:
    """The one message of a command given no design, or not the one it takes: ``give HOW
    design: --design NAME (...), --row FILE:INDEX or --x VALUES`` for the ``options`` it has."""
    words = [DESIGN_OPTIONS[o] for o in options]
    listed = ", ".join(words[:-1]) + " or " + words[-1] if len(words) > 1 else words[0]
    return InputError(f"give {how} design: {listed}" + (f" (got {got})" if got is not None else ""))


def design_deg(name: str, root, cfg) -> np.ndarray:
    """The design of ``--design NAME``: ``recommended`` or ``recommended-STUDY`` from the stored
    results under ``root`` (:func:`recommended_deg`), else a named design of data/designs.toml.
    [mm, deg]"""
    if name.startswith("recommended"):
        return recommended_deg(Path(root), name, cfg)
    return named_design_deg(name)


def designs_from_args(
    args, cfg, x_label: str = "x[{k}]", how: str = "at least one"
) -> tuple[list[str], np.ndarray]:
    """Every design of ``--design`` (each a name, ``recommended`` or ``recommended-STUDY``, from
    ``--data``) and ``--x``, in that order, with their labels (``x_label`` formatted with the
    index of each ``--x``). [mm, deg]"""
    labels, rows = [], []
    for name in args.design or []:
        rows.append(design_deg(name, args.data, cfg))
        labels.append(name)
    for k, text in enumerate(args.x or []):
        rows.append(parse_design_deg(text))
        labels.append(x_label.format(k=k))
    if not rows:
        raise design_wanted(how, ("design", "x"))
    return labels, np.stack(rows)


def recommended_deg(root, name: str = "recommended", cfg=None) -> np.ndarray:
    """``recommended`` (chosen from every study, data/recommended.parquet) or
    ``recommended-STUDY`` (the default rule on that study's global front). [mm, deg]"""
    import pandas as pd

    from study.inputs.config import STUDIES, load_config
    from study.results.decide import default_recommendation
    from study.results.layout import Layout

    cfg = cfg or load_config()
    if name == "recommended":
        path = Layout(root).recommended
        if not path.exists():
            raise InputError(f"{path} does not exist: run `make pareto` first")
        return design_deg_from_row(pd.read_parquet(path).iloc[0], str(path))
    study = name.removeprefix("recommended-")
    if study not in STUDIES:
        raise InputError(
            f"--design {name!r}: expected recommended or recommended-STUDY ({', '.join(STUDIES)})"
        )
    folder = Layout(root).study(study)
    row = default_recommendation(folder.load_front(), cfg)["row"].iloc[0]
    return design_deg_from_row(row, f"{name} of {folder.front}")


def row_design(spec: str):
    """FILE.parquet:INDEX -> the design of that row (angles in degrees)."""
    import pandas as pd

    path, k = parse_row_spec(spec)
    try:
        df = pd.read_parquet(path)
    except Exception:
        raise InputError(f"--row: cannot read {path!r} as Parquet") from None
    if k >= len(df):
        raise InputError(f"--row: {path} has {len(df)} rows, no row {k}")
    return [f"{path}:{k}"], design_deg_from_row(df.iloc[k], f"--row: {path}")[None, :]


# ---------------------------------------------------------------- the folders a command writes


def check_folders(args) -> None:
    """Before any work: every folder the command writes into (its ``writes``: (what, path)
    pairs of the parsed arguments) is, or can become, a writable folder
    (``study.results.layout.check_output_dir``); an output file's folder likewise, and the file
    itself is not a folder. InputError names the first that is not."""
    for what, path in getattr(args, "writes", lambda a: [])(args):
        if what == "output file":
            if path.is_dir():
                raise InputError(f"output file {str(path)!r} is a folder")
            check_output_dir(path.parent, f"output file {str(path)!r}: folder")
        else:
            check_output_dir(path, what)
