"""``python -m study questions``: the targeted search for accepted designs meeting all goals."""

from __future__ import annotations

from pathlib import Path

from study.app.cli.options import (
    RESULTS,
    add_config,
    config,
)
from study.errors import InputError
from study.results.layout import Layout


def add_arguments(sub) -> None:
    """The ``questions`` command's parser, its options and the folders it writes."""
    q = sub.add_parser("questions", help="search on purpose for accepted designs meeting all goals")
    add_config(q)
    q.add_argument("--data", default="data", help="root folder (writes DATA/questions)")
    q.add_argument("--seed", type=int, action="append", help="a seed (repeat; default 1, 2, 3)")
    q.add_argument("--n-gen", type=int, default=300, help="DE generations per seed")
    q.set_defaults(
        func=run,
        writes=lambda a: [(RESULTS, Path(a.data)), (RESULTS, Layout(a.data).questions.parent)],
    )


def run(args) -> int:
    """Search on purpose for an accepted design meeting all goals, and for one beating paper-x
    everywhere and meeting all goals (issue 11 item 6)."""
    from pathlib import Path

    from study.experiments.questions import QuestionsSettings, write_questions
    from study.inputs.config import check_seeds

    cfg = config(args)
    if args.n_gen < 1:
        raise InputError(f"--n-gen {args.n_gen} must be at least 1")
    seeds = check_seeds(args.seed, "--seed") if args.seed else QuestionsSettings().seeds
    path = write_questions(cfg, Path(args.data), QuestionsSettings(seeds=seeds, n_gen=args.n_gen))
    print(f"wrote {path}")
    return 0
