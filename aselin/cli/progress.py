"""What a long command shows while it computes: a rich progress bar on a terminal (stderr, gone
when done), the report's steps as plain lines when stderr is a file or a pipe, nothing with
``--quiet``."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator

__all__ = ["progress"]


@contextlib.contextmanager
def progress(what: str, *, quiet: bool, log_steps: bool = False) -> Iterator[Callable[[str], None]]:
    """A context giving ``step(message)``: ``what`` is shown until the first step.

    ``log_steps``: off a terminal, print each step as a line (the report's log)."""
    if quiet:
        yield lambda _message: None
        return
    if not sys.stderr.isatty():
        if log_steps:
            yield lambda message: print(message, file=sys.stderr, flush=True)
        else:
            yield lambda _message: None
        return
    from rich.console import Console
    from rich.progress import BarColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    columns = (SpinnerColumn(), TextColumn("{task.description}"), BarColumn(), TimeElapsedColumn())
    with Progress(*columns, console=Console(file=sys.stderr), transient=True) as bar:
        task = bar.add_task(what, total=None)
        yield lambda message: bar.update(task, description=message.strip())
