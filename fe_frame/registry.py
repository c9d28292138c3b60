"""Registries of named, pluggable parts: back ends, contact laws, the Exudyn contact components.

A `Registry` maps a name (what a scenario file or the command line says) to an entry — a class or
a function — given either as the object itself or as the text ``"package.module:attribute"``,
imported on first use: listing the back ends, or checking a name, imports none of them (the
Exudyn back end loads Exudyn only when it runs). Names keep their registration order, the
default first. A new part registers itself with one `Registry.register` call; nothing else
needs editing.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping
from typing import Generic, TypeVar

T = TypeVar("T")


def split_entry(path: str) -> tuple[str, str]:
    """(module, attribute) of ``"package.module:attribute"``; ValueError if it does not read so."""
    module, sep, attribute = path.partition(":")
    if not sep or not module.strip() or not attribute.strip():
        raise ValueError(f"an entry given as text must read 'package.module:attribute', got {path!r}")
    return module, attribute


def import_entry(path: str) -> object:
    """The object named by ``"package.module:attribute"`` (the attribute may be dotted)."""
    module, attribute = split_entry(path)
    obj: object = importlib.import_module(module)
    for part in attribute.split("."):
        obj = getattr(obj, part)
    return obj


class Registry(Mapping[str, T], Generic[T]):
    """Name → entry, entries imported on first use.

    A `Mapping`: ``name in registry`` and iteration (the names, in registration order) import
    nothing; ``registry[name]`` imports the entry if it was registered as text. `check` and
    `resolve` refuse an unknown name with a `ValueError` naming the field and the known names.

    Parameters
    ----------
    field : str
        What the name is called in error messages, e.g. ``"backend"`` or ``"contact.model"``.
    protocol : str
        What an entry must be, for error messages (e.g. "fe_frame.backend.Backend").
    members : tuple of str
        Attributes every entry must have; checked once per entry when it is first resolved.
    name_attribute : str, optional
        An attribute of the entry that must equal its registered name (e.g. a back end's ``name``).
    """

    def __init__(self, field: str, *, protocol: str = "", members: tuple[str, ...] = (),
                 name_attribute: str | None = None) -> None:
        self.field = field
        self.protocol = protocol
        self.members = tuple(members)
        self.name_attribute = name_attribute
        self._entries: dict[str, T | str] = {}
        self._resolved: dict[str, T] = {}

    def register(self, name: str, entry: T | str, *, replace: bool = False) -> None:
        """Add ``entry`` (an object, or ``"package.module:attribute"``) under ``name``.

        Raises
        ------
        ValueError
            If ``name`` is empty or already taken (unless ``replace``), or a text entry is malformed.
        """
        if not isinstance(name, str) or not name.strip():
            raise ValueError(f"a {self.field} name must be a non-empty string, got {name!r}")
        if name in self._entries and not replace:
            raise ValueError(f"{self.field} {name!r} is already registered; pass replace=True to replace it")
        if isinstance(entry, str):
            try:
                split_entry(entry)
            except ValueError as exc:
                raise ValueError(f"{self.field} {name!r}: {exc}") from None
        self._entries[name] = entry
        self._resolved.pop(name, None)

    def unregister(self, name: str) -> None:
        """Remove ``name`` (a plug-in's own clean-up, or a test's)."""
        self.check(name)
        del self._entries[name]
        self._resolved.pop(name, None)

    def check(self, name: object, *, field: str | None = None) -> str:
        """Return ``name`` if registered, else raise ValueError naming ``field`` (default `field`) and the value."""
        if not isinstance(name, str) or name not in self._entries:
            known = ", ".join(map(repr, self._entries))
            raise ValueError(f"{field or self.field} must be one of {known}, got {name!r}")
        return name

    def resolve(self, name: object, *, field: str | None = None) -> T:
        """The entry of ``name`` (imported if registered as text); an unknown name as in `check`."""
        return self[self.check(name, field=field)]

    def names(self) -> tuple[str, ...]:
        """The registered names, the default first."""
        return tuple(self._entries)

    def __getitem__(self, name: str) -> T:
        if name in self._resolved:
            return self._resolved[name]
        entry = self._entries[name]  # KeyError for an unknown name, as a Mapping should
        obj = import_entry(entry) if isinstance(entry, str) else entry
        self._fits(name, obj)
        self._resolved[name] = obj  # type: ignore[assignment]
        return obj  # type: ignore[return-value]

    def _fits(self, name: str, obj: object) -> None:
        """Raise TypeError if ``obj`` lacks a required member or carries another name."""
        what = f" ({self.protocol})" if self.protocol else ""
        missing = [m for m in self.members if not hasattr(obj, m)]
        if missing:
            raise TypeError(f"{self.field} {name!r}: {obj!r} lacks {', '.join(missing)}{what}")
        own = getattr(obj, self.name_attribute, None) if self.name_attribute else name
        if own != name:
            raise TypeError(f"{self.field} {name!r}: {obj!r} has {self.name_attribute} = {own!r}, not the name it "
                            f"is registered under{what}")

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(tuple(self._entries))

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return f"Registry({self.field!r}: {', '.join(self._entries)})"
