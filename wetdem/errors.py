"""Exceptions raised by wetdem."""

from __future__ import annotations

__all__ = ["SimulationError"]


class SimulationError(RuntimeError):
    """A run stopped because the simulation became unstable or invalid.

    Attributes
    ----------
    step : int
        Step count at which the run stopped.
    reason : str
        What the core detected (non-finite state, runaway displacement, time step past the
        stability limit of the current contacts, particle leaving the wall box).
    """

    def __init__(self, reason: str, step: int):
        super().__init__(f"simulation stopped at step {step}: {reason}")
        self.reason = reason
        self.step = step
