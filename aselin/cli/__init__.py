"""The ``aselin`` command: a thin layer over the library.

Every subcommand reads a design file, applies ``--set`` overrides and calls the library.
Bad input of any kind (a design key, an override, a flag, an output path) exits with status 2
and one line naming the file, key or flag, the value and what was expected; Ctrl-C exits with
status 130 and one line. Anything else that escapes is a bug and keeps its traceback.
"""

from __future__ import annotations

from aselin.cli.main import main

__all__ = ["main"]
