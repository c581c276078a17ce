"""Single values checked the way the file kinds check theirs (for callers that validate a value of their own)."""

from crosswind.symbolic.quantities import Quantity

from ..errors import ScenarioError


def number(value, file, field: str, unit: str = "", rule: str = "") -> float:
    """A finite number; ``rule`` 'positive' or 'non-negative' adds a sign check."""
    q = Quantity(unit or "1", rule or "any")
    expected = f"a {rule + ' ' if rule else ''}number" + (f" [{unit}]" if unit else "")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(file, field, expected, value)
    problem = q.problem(float(value))
    if problem is not None:
        raise ScenarioError(file, field, problem, float(value))
    return float(value)


def whole_number(value, file, field: str, minimum: int = 0, maximum: int | None = None) -> int:
    top = f" and <= {maximum}" if maximum is not None else ""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum or (
            maximum is not None and value > maximum):
        raise ScenarioError(file, field, f"a whole number >= {minimum}{top}", value)
    return value


def check_keys(data: dict, allowed, file, prefix: str) -> None:
    for key in data:
        if key not in allowed:
            raise ScenarioError(file, f"{prefix}{key}", f"one of the known fields ({', '.join(sorted(allowed))})",
                                f"unknown key {key!r}")
