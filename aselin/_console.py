"""The console script: :func:`aselin.cli.main`, with Ctrl-C and a closed pipe (``aselin ... | head``)
handled from the first instant, while the numerical libraries are still being imported."""

from __future__ import annotations

import os
import sys

INTERRUPTED = "aselin: interrupted; no output was left half-written"


def main() -> int:
    try:
        from aselin.outputs import catch_interrupts

        catch_interrupts()
        from aselin.cli import main as run

        status = run()
        sys.stdout.flush()
        return status
    except KeyboardInterrupt:
        print(INTERRUPTED, file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away: stop quietly, as Unix tools do
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 128 + 13  # SIGPIPE


if __name__ == "__main__":
    sys.exit(main())
