"""Exceptions raised by strider.

Bad input raises :class:`InvalidInput` (also a ``ValueError``) whose message is the one the
``strider`` CLI prints after ``error:``: it names the value and the accepted range. A
limit cycle or gait that does not exist raises :class:`NoCycle`. A walker that falls does
*not* raise: it returns an outcome whose ``fall`` is a :class:`strider.Fall`.
"""


class StriderError(Exception):
    """Base class of every strider exception."""


class InvalidInput(StriderError, ValueError):
    """A value outside its accepted range (the message names the value and the range)."""


class NoCycle(StriderError):
    """No limit cycle (or periodic gait) for the requested parameters."""


__all__ = ["StriderError", "InvalidInput", "NoCycle"]
