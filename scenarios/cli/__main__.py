"""``python -m crosswind.scenarios.cli``: the same as the ``crosswind`` command."""

import sys

from .root import console

sys.exit(console())
