"""Exceptions raised by slipkit."""

__all__ = ["ParameterError", "ParameterTypeError"]


class ParameterError(ValueError):
    """An argument or parameter is outside its allowed range.

    The message names the parameter, the value, the allowed range and, where it
    helps, the fix (for example "pass radians, not degrees").
    """


class ParameterTypeError(ParameterError, TypeError):
    """An argument or parameter has the wrong type (a string, a bool, a complex number, None ...).

    It is a :class:`TypeError`, and also a :class:`ParameterError`, so code that
    catches ``ParameterError`` for any bad parameter keeps working.  The message
    names the argument, the value and the type expected.
    """
