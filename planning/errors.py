"""The one error type for bad input: it names the field and the accepted range."""

from __future__ import annotations

from typing import Any


class InputError(ValueError):
    """Bad input. ``str(err)`` is one line: ``<field>: expected <accepted>, got <value>``.

    The command line prints it and exits with status 2.
    """

    def __init__(self, field: str, accepted: str, got: Any = None, *, detail: str | None = None):
        self.field = field
        self.accepted = accepted
        self.got = got
        message = f"{field}: expected {accepted}"
        if got is not None:
            message += f", got {got!r}"
        if detail:
            message += f" ({detail})"
        super().__init__(" ".join(message.split()))
