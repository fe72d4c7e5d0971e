"""The suite's exceptions, in the bottom layer so that every package can raise them."""
from __future__ import annotations


class UsageError(ValueError):
    """Bad user input; the message names what is wrong and the valid choices."""


class DivergenceError(RuntimeError):
    """A run blew up: carries where (step, time, field) so a study can record it."""

    def __init__(self, step: int, t: float, field_name: str, value: float):
        super().__init__(f"diverged at step {step} (t = {t:.6g} s): max |{field_name}| = {value:.3g}")
        self.step, self.t, self.field_name, self.value = step, t, field_name, value
