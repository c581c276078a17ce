"""The error types a user sees: bad input files and bad arguments, each one line."""

from __future__ import annotations


class ScenarioError(Exception):
    """A problem in an input file: names the file, the field, what was expected and found."""

    def __init__(self, file, field: str, expected: str, found):
        self.file, self.field, self.expected, self.found = str(file), field, expected, found
        super().__init__(f"{self.file}: {field or '(top level)'}: expected {expected}, found {_show(found)}")


class UsageError(Exception):
    """A bad command-line argument or an output location that cannot be used."""


def _show(value) -> str:
    # texts are shown as written (they describe what was found); values as Python shows them,
    # shortened without expanding huge or self-referencing structures
    if isinstance(value, str):
        text = value
    elif isinstance(value, (list, tuple, dict)) and len(value) > 20:
        text = f"a {type(value).__name__} of {len(value)} entries"
    else:
        try:
            text = repr(value)
        except RecursionError:
            text = f"a self-referencing {type(value).__name__}"
    text = " ".join(text.split())
    return text if len(text) <= 80 else text[:77] + "..."
