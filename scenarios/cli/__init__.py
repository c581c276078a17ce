"""The ``crosswind`` command line: a root that owns the parser, exit codes and error mapping, one module per
subcommand (its flags, its typed request, what it prints), shared flag groups defined once.

Nothing in the project imports this package: it sits on top of the Python API (``crosswind.scenarios.api``).
"""

from .root import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, EXIT_TERMINATED, EXIT_USAGE, failure_line, main

__all__ = ["EXIT_FAILED", "EXIT_INTERRUPTED", "EXIT_OK", "EXIT_TERMINATED", "EXIT_USAGE", "failure_line", "main"]
