"""The one error type a user sees for bad input."""

from __future__ import annotations


class ScenarioError(Exception):
    """A problem in an input file: names the file, the field, what was expected and found."""

    def __init__(self, file, field: str, expected: str, found):
        self.file, self.field, self.expected, self.found = str(file), field, expected, found
        super().__init__(f"{self.file}: {field or '(top level)'}: expected {expected}, found {_show(found)}")


def _show(value) -> str:
    # texts are shown as written (they describe what was found); values as Python shows them
    text = value if isinstance(value, str) else repr(value)
    return text if len(text) <= 80 else text[:77] + "..."
