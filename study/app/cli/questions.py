"""``python -m study questions``: the targeted search for accepted designs meeting all goals."""

from __future__ import annotations

from pathlib import Path

from study.app.cli.options import RESULTS, add_config, add_seeded_search, config, seeded_settings
from study.results.layout import Layout


def add_arguments(sub) -> None:
    """The ``questions`` command's parser, its options and the folders it writes."""
    q = sub.add_parser("questions", help="search on purpose for accepted designs meeting all goals")
    add_config(q)
    add_seeded_search(q, "questions")
    q.set_defaults(
        func=run,
        writes=lambda a: [(RESULTS, Path(a.data)), (RESULTS, Layout(a.data).questions.parent)],
    )


def run(args) -> int:
    """Search on purpose for an accepted design meeting all goals, and for one beating paper-x
    everywhere and meeting all goals (issue 11 item 6)."""
    from study.experiments.questions import QuestionsSettings, write_questions

    cfg = config(args)
    path = write_questions(cfg, Path(args.data), seeded_settings(args, QuestionsSettings()))
    print(f"wrote {path}")
    return 0
