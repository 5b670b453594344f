"""The ``expnet`` command line.

Every command turns an ``ExpnetError`` (a bad file, argument or frame) into one line on stderr and
exit status 2; it never shows a traceback for bad input. Each command is a module of its own (``reproduce``, ``sweep``, ``study``, ``show``, ``peers``, ``robot``);
``options`` holds what they share.
"""

from __future__ import annotations

import sys

import typer

from expnet.cli import peers, reproduce, robot, show, study, sweep  # noqa: F401  (registers the commands)
from expnet.cli.app import app, console
from expnet.core.errors import ExpnetError

__all__ = ["app", "console", "main"]


def main() -> None:
    """Entry point: run the app; a bad argument, file or frame is one line on stderr and exit status 2.

    Click's own usage errors (an unknown option, a value of the wrong type) are turned into one line
    too, instead of its usage box.
    """
    try:
        code = app(standalone_mode=False)
    except (ExpnetError, OSError) as err:
        _fail(str(err))
    except typer.Abort:  # Ctrl-C
        from expnet.cli.options import RESUME

        if RESUME:
            print(f"expnet: interrupted; continue with: {RESUME[0]}", file=sys.stderr)
            sys.exit(130)
        _fail("aborted")
    except typer.TyperException as err:  # click's usage errors: a bad option, value or command
        message = err.format_message() if hasattr(err, "format_message") else str(err)
        if not message.strip():  # no command given: the help was printed
            sys.exit(2)
        ctx = getattr(err, "ctx", None)
        where = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
        _fail(message + where)
    sys.exit(code if isinstance(code, int) else 0)


def _fail(message: str) -> None:
    print(f"expnet: error: {' '.join(message.split())}", file=sys.stderr)
    sys.exit(2)
