"""Exceptions raised by slipkit."""


class ParameterError(ValueError):
    """An argument or parameter is outside its allowed range.

    The message names the parameter, the value, the allowed range and, where it
    helps, the fix (for example "pass radians, not degrees").
    """
