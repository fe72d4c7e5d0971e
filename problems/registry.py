"""Name -> class registries of problems and methods, extended by installed plugins.

Built-in classes are listed by the package that owns them; other installed distributions add
theirs through an entry point (``[project.entry-points."sph_acoustics_bench.methods"]``,
``name = "module:Class"``). Plugins load on first use; one that fails to import or lacks a
required attribute is reported on stderr by name and skipped, so the others still load.
"""
from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from importlib import metadata


class Registry:
    """An ordered mapping ``name -> class``: built-ins first, then plugins in name order."""

    def __init__(self, kind: str, group: str, builtins: Iterable[type], required: tuple[str, ...],
                 base: type):
        self.kind, self.group, self.required, self.base = kind, group, required, base
        self._classes: dict[str, type] = {cls.name: cls for cls in builtins}
        self._loaded = False
        self.broken: dict[str, str] = {}

    def _load_plugins(self) -> None:
        if self._loaded:
            return
        self._loaded = True
        for ep in sorted(metadata.entry_points(group=self.group), key=lambda e: e.name):
            try:
                cls = ep.load()
                self._validate(cls)
            except Exception as exc:  # a broken plugin must not stop the others
                self.broken[ep.name] = f"{type(exc).__name__}: {exc}"
                print(f"harness: warning: {self.kind} plugin {ep.name!r} ({ep.value}) not "
                      f"loaded: {self.broken[ep.name]}", file=sys.stderr)
                continue
            if cls.name in self._classes:
                self.broken[ep.name] = f"name {cls.name!r} is taken"
                print(f"harness: warning: {self.kind} plugin {ep.name!r}: the name "
                      f"{cls.name!r} is taken; not loaded", file=sys.stderr)
                continue
            self._classes[cls.name] = cls

    def _validate(self, cls: type) -> None:
        if not (isinstance(cls, type) and issubclass(cls, self.base)):
            raise TypeError(f"{cls!r} is not a subclass of {self.base.__module__}."
                            f"{self.base.__qualname__}")
        missing = [a for a in self.required if not getattr(cls, a, None)]
        if missing:
            raise AttributeError(f"{cls.__qualname__} lacks {', '.join(missing)}")

    def register(self, cls: type) -> type:
        """Add a class (usable as a decorator); its name must be new."""
        self._load_plugins()
        self._validate(cls)
        if cls.name in self._classes:
            raise ValueError(f"a {self.kind} named {cls.name!r} is registered already")
        self._classes[cls.name] = cls
        return cls

    def unregister(self, name: str) -> None:
        self._classes.pop(name, None)

    @contextmanager
    def registered(self, cls: type) -> Iterator[type]:
        """Register ``cls`` for the duration of a ``with`` block (tests, notebooks)."""
        self.register(cls)
        try:
            yield cls
        finally:
            self.unregister(cls.name)

    def get(self, name: str) -> type:
        """The class registered as ``name``; unknown names list the valid choices."""
        self._load_plugins()
        try:
            return self._classes[name]
        except KeyError:
            raise ValueError(f"unknown {self.kind} {name!r}; valid choices: "
                             f"{', '.join(self._classes)}") from None

    def __getitem__(self, name: str) -> type:
        self._load_plugins()
        return self._classes[name]

    def __contains__(self, name: object) -> bool:
        self._load_plugins()
        return name in self._classes

    def __iter__(self) -> Iterator[str]:
        self._load_plugins()
        return iter(list(self._classes))

    def __len__(self) -> int:
        self._load_plugins()
        return len(self._classes)

    def items(self) -> list[tuple[str, type]]:
        self._load_plugins()
        return list(self._classes.items())

    def values(self) -> list[type]:
        return [c for _, c in self.items()]
