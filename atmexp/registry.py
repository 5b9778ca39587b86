"""Named choices: one registry per config group or config key, the only list of its options.

An option is a class or function that registers itself under its name, in the module that
implements it::

    @SOLVERS.register("sa")
    class SimulatedAnnealing(Solver): ...

The registry finds its options by importing every public module of its packages (not those named
``_*``, such as compiled kernels) the first time a name is asked for, so a new option is one module (plus, for a config group, one YAML file in ``conf/``
that selects it); nothing else lists the names. Allowed values in error messages, the schemas
stored in Hydra's ConfigStore and the dispatch of every stage come from here.

>>> COLOURS = Registry("colour", key="palette.colour")
>>> @COLOURS.register("red")
... def red():
...     return "#f00"
>>> COLOURS.names()
('red',)
>>> COLOURS.get("red")()
'#f00'
>>> COLOURS.get("blue")
Traceback (most recent call last):
...
atmexp.errors.UserError: palette.colour='blue' is not allowed; allowed values: red
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from atmexp.errors import UserError, not_allowed

T = TypeVar("T")


class Registry:
    """Options by name. ``key`` is the config key that selects one (for messages); ``packages``
    are imported, every module of them, before the first lookup."""

    def __init__(self, what: str, *, key: str, packages: Sequence[str] = ()):
        self.what = what
        self.key = key
        self._packages = tuple(packages)
        self._options: dict[str, Any] = {}
        self._extra: dict[str, dict[str, Any]] = {}
        self._loaded = not self._packages

    def register(
        self, name: str, *, schema: type | None = None, check: Callable | None = None, **meta: Any
    ) -> Callable[[T], T]:
        """Decorator: register the decorated class or function as option ``name``.

        ``schema`` is the option's config dataclass and ``check(cfg, root)`` its rules that types
        cannot state (default: the target's ``Config`` and ``check`` attributes); ``meta`` is
        anything else callers may ask of the option (:meth:`meta`).
        """

        def decorate(obj: T) -> T:
            known = self._options.get(name)
            if known is not None and known is not obj and _qualname(known) != _qualname(obj):
                raise ValueError(f"{self.what} {name!r} is registered twice: {_qualname(known)} and {_qualname(obj)}")
            self._options[name] = obj
            self._extra[name] = {
                "schema": schema if schema is not None else getattr(obj, "Config", None),
                "check": check if check is not None else getattr(obj, "check", None),
                **meta,
            }
            if isinstance(obj, type):
                obj.name = name  # type: ignore[attr-defined]
            return obj

        return decorate

    def _load(self) -> None:
        if self._loaded:
            return
        self._loaded = True
        for package in self._packages:
            pkg = importlib.import_module(package)
            for info in pkgutil.iter_modules(pkg.__path__, prefix=f"{package}."):
                # private modules (compiled kernels and their set-up) register nothing and may
                # import heavy libraries: they are left for the code that uses them
                if not info.name.rsplit(".", 1)[-1].startswith("_"):
                    importlib.import_module(info.name)

    def names(self) -> tuple[str, ...]:
        """Every option's name, sorted."""
        self._load()
        return tuple(sorted(self._options))

    def __contains__(self, name: object) -> bool:
        self._load()
        return name in self._options

    def __iter__(self) -> Iterator[tuple[str, Any]]:
        self._load()
        return iter(sorted(self._options.items()))

    def get(self, name: str, *, key: str | None = None) -> Any:
        """The option ``name``; a :class:`UserError` naming the key and the allowed values if none."""
        self._load()
        try:
            return self._options[name]
        except (KeyError, TypeError):
            raise UserError(self.not_allowed(name, key=key)) from None

    def schema(self, name: str) -> type | None:
        """Option ``name``'s config dataclass."""
        self.get(name)
        return self._extra[name]["schema"]

    def rules(self, name: str) -> Callable | None:
        """Option ``name``'s ``check(cfg, root)``."""
        self.get(name)
        return self._extra[name]["check"]

    def meta(self, name: str) -> dict[str, Any]:
        """What option ``name`` was registered with besides its schema and rules."""
        self.get(name)
        return {k: v for k, v in self._extra[name].items() if k not in ("schema", "check")}

    def not_allowed(self, value: Any, *, key: str | None = None) -> str:
        return not_allowed(key or self.key, value, self.names())

    def check(self, value: Any, *, key: str | None = None) -> None:
        """Raise the one-line :class:`UserError` unless ``value`` names an option."""
        self.get(value, key=key)


def _qualname(obj: Any) -> str:
    return f"{getattr(obj, '__module__', '?')}.{getattr(obj, '__qualname__', repr(obj))}"
