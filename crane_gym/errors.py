"""Exceptions raised by the crane environments."""


class SimulationDivergedError(RuntimeError):
    """The integrated state became non-finite; the message names the state and the step."""
