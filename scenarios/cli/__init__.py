"""The ``crosswind`` command line: a root that owns the parser, exit codes and error mapping, one module per
subcommand (its flags, its typed request, what it prints), shared flag groups defined once.

Nothing in the project imports this package: it sits on top of the Python API (``crosswind.scenarios.api``).
"""

import os as _os
import signal as _signal
import sys as _sys


def _stopped_while_starting(signum, frame):  # until main() installs its own handlers
    code = 130 if signum == _signal.SIGINT else 143
    _sys.stderr.write(f"crosswind: {'interrupted' if code == 130 else 'terminated'} while starting\n")
    _os._exit(code)


if _signal.getsignal(_signal.SIGINT) is _signal.default_int_handler:  # not when a host program chose otherwise
    _signal.signal(_signal.SIGINT, _stopped_while_starting)
if _signal.getsignal(_signal.SIGTERM) == _signal.SIG_DFL:
    _signal.signal(_signal.SIGTERM, _stopped_while_starting)

# after the handlers: a signal while importing is one line too
from .root import (  # noqa: E402
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_TERMINATED,
    EXIT_USAGE,
    console,
    failure_line,
    main,
)

__all__ = ["console", "EXIT_FAILED", "EXIT_INTERRUPTED", "EXIT_OK", "EXIT_TERMINATED", "EXIT_USAGE", "failure_line", "main"]
