"""Method options: each method declares a frozen dataclass of the options it reads.

A field made with :func:`option` carries its command-line help and, where the values are a
fixed set, its choices; the CLI adds one ``--flag`` per option name over all registered
methods, and validation names the valid choices before any work.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any


def option(default: Any, help: str, choices: tuple | None = None, type: type = str) -> Any:
    """A dataclass field of a method's options, with its CLI help, choices and value type."""
    return dataclasses.field(default=default, metadata={"help": help, "choices": choices,
                                                        "type": type})


@dataclass(frozen=True)
class MethodOptions:
    """Base of every method's options (a method without options uses it as it is)."""

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def specs(cls) -> list[dataclasses.Field]:
        return list(dataclasses.fields(cls))

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> MethodOptions:
        """The options this method reads from ``values`` (others ignored), defaults filled,
        validated."""
        opts = cls(**{k: values[k] for k in cls.names() if k in values and values[k] is not None})
        opts.validate()
        return opts

    def validate(self) -> None:
        """Refuse values outside a field's choices; subclasses add cross-field rules."""
        for f in dataclasses.fields(self):
            choices = f.metadata.get("choices")
            v = getattr(self, f.name)
            if choices is not None and v not in choices:
                raise ValueError(f"unknown --{f.name} {v!r}; valid choices: {', '.join(choices)}")

    def as_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)
