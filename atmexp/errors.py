"""The one exception type for mistakes a user can make (bad config, bad input files), and the one
wording of "that value is not one of the choices".

``cli.py`` catches :class:`UserError` once, prints its one-line message and exits with code 2.
Anything else is a bug and keeps its traceback.

>>> not_allowed("model.speed", "fast", ["great_circle", "dataset"])
"model.speed='fast' is not allowed; allowed values: great_circle, dataset"
>>> check_choice("model.speed", "fast", ["great_circle", "dataset"])
Traceback (most recent call last):
...
atmexp.errors.UserError: model.speed='fast' is not allowed; allowed values: great_circle, dataset
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any


class UserError(Exception):
    """A problem in the user's configuration or input data, explained in one line."""


def not_allowed(key: str, value: Any, allowed: Iterable[Any]) -> str:
    """The one-line message for ``key=value`` outside ``allowed`` (listed in the given order)."""
    return f"{key}={value!r} is not allowed; allowed values: {', '.join(str(a) for a in allowed)}"


def check_choice(key: str, value: Any, allowed: Iterable[Any], *, error: type[Exception] = UserError) -> None:
    """Raise ``error`` with :func:`not_allowed`'s message unless ``value`` is in ``allowed``.

    ``error`` is :class:`UserError` for config keys; library functions whose arguments are checked
    the same way pass ``ValueError``.
    """
    allowed = list(allowed)
    if value not in allowed:
        raise error(not_allowed(key, value, allowed))
