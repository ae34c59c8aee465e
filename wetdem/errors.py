"""Exceptions raised by wetdem."""

from __future__ import annotations

__all__ = ["SimulationError", "CellTooSmallError"]


class SimulationError(RuntimeError):
    """A run stopped because the simulation became unstable or invalid.

    Attributes
    ----------
    step : int
        Step count at which the run stopped.
    reason : str
        What the core detected (non-finite state, runaway displacement, time step past the
        stability limit of the current contacts, particle leaving the wall box, walls closer
        than the largest diameter, a periodic cell inverted or narrower than twice the
        interaction distance, a servo running away: boundary strain per step past
        ``Scene._core.max_step_strain``, 100 x ``wetdem.scene.MAX_STEP_STRAIN``).
        The state at the start of the failing chunk is kept: ``Scene.restore_last_good()``.
    """

    def __init__(self, reason: str, step: int):
        super().__init__(f"simulation stopped at step {step}: {reason}")
        self.reason = reason
        self.step = step


class CellTooSmallError(ValueError, RuntimeError):
    """A periodic cell narrower than twice the largest interaction distance (largest diameter
    + interaction range + Verlet skin), which the minimum-image neighbour search needs.

    Raised by the Scene constructor and :meth:`~wetdem.Scene.wet`, before anything runs; the
    message names the parameter that makes the distance too long (``skin``,
    ``interaction_range``, ``water_content``, ``suction``...) or the cell itself. A
    ValueError (bad input) and, for code written against earlier versions, a RuntimeError.
    During a run the same condition stops it with :class:`SimulationError`.
    """
