"""The one error type for bad input: it names the field and the accepted range."""

from __future__ import annotations

import math
from typing import Any


class InputError(ValueError):
    """Bad input. ``str(err)`` is one line: ``<field>: expected <accepted>, got <value>``.

    The command line prints it and exits with status 2.
    """

    def __init__(self, field: str, accepted: str, got: Any = None, *, detail: str | None = None):
        self.field = field
        self.accepted = accepted
        self.got = got
        self.detail = detail
        message = f"{field}: expected {accepted}"
        if got is not None:
            message += f", got {got!r}"
        if detail:
            message += f" ({detail})"
        super().__init__(" ".join(message.split()))

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickled by its fields, so that one raised in a worker process (a study's search)
        reaches the parent as itself."""
        return (_input_error, (self.field, self.accepted, self.got, self.detail))


def _input_error(field: str, accepted: str, got: Any, detail: str | None) -> InputError:
    return InputError(field, accepted, got, detail=detail)


def finite_above(name: str, value: float, bound: float) -> float:
    """``value`` as a float if finite and > bound, else an InputError naming ``name``."""
    if not math.isfinite(value) or value <= bound:
        raise InputError(name, f"a finite number > {bound:g}", value)
    return float(value)


def finite_at_least(name: str, value: float, bound: float) -> float:
    """``value`` as a float if finite and >= bound, else an InputError naming ``name``."""
    if not math.isfinite(value) or value < bound:
        raise InputError(name, f"a finite number >= {bound:g}", value)
    return float(value)


class NoResultError(RuntimeError):
    """A solve or simulation that gave no trustworthy result (no feasible plan, a diverged
    simulation). The command line prints it on one line and exits with status 1."""


def parse_yaml(text: str, field: str, got: Any = None) -> Any:
    """``yaml.safe_load(text)``; broken YAML is an InputError naming ``field`` and the line."""
    import yaml

    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(err, "problem", None) or "not valid YAML"
        raise InputError(field, "valid YAML", got, detail=f"{problem}{at}") from None
