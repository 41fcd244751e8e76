"""Argument checks that raise a one-line ``ValueError`` naming the parameter.

Every message has the form ``"<name>: <what is wrong>, got <value>"``; the value is
shown as the plain Python repr of the number (a numpy scalar is converted first, so
a message never reads ``np.float64(0.9)``). The ``error`` argument picks a subclass
of ``ValueError`` (``ParameterError``, ``DispersionError``, ...) so that callers keep
their own exception types.

Examples
--------
>>> import numpy as np
>>> require_positive("L_ft", np.float64(235.0))
235.0
>>> try:
...     require_finite("CA0", np.float64("nan"))
... except ValueError as exc:
...     print(exc)
CA0: must be finite, got nan
>>> try:
...     require_positive_array("A", [0.1, -0.2], what="amplitudes")
... except ValueError as exc:
...     print(exc)
A: amplitudes must be positive and finite
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "format_value",
    "is_finite_number",
    "require_number",
    "require_finite",
    "require_positive",
    "require_finite_array",
    "require_positive_array",
]


def format_value(value) -> str:
    """``repr`` of ``value`` with numpy scalars shown as the Python number they hold.

    Examples
    --------
    >>> import numpy as np
    >>> format_value(np.float64(0.9)), format_value(np.int64(3)), format_value("x")
    ('0.9', '3', "'x'")
    """
    if isinstance(value, np.generic):
        value = value.item()
    return repr(value)


def is_finite_number(value) -> bool:
    """True for a finite real number (Python or numpy; ``bool`` is not a number).

    Examples
    --------
    >>> import numpy as np
    >>> is_finite_number(2), is_finite_number(np.float32(1.5)), is_finite_number(True)
    (True, True, False)
    >>> is_finite_number(float("inf")), is_finite_number("1.0")
    (False, False)
    """
    return (
        isinstance(value, (int, float, np.number))
        and not isinstance(value, bool)
        and math.isfinite(float(value))
    )


def require_number(name: str, value, *, error: type[ValueError] = ValueError) -> float:
    """``float(value)`` if it is a real number (Python or numpy, not ``bool``), else raise.

    Non-finite numbers pass; combine with :func:`require_finite` to exclude them.

    Raises
    ------
    ValueError (or ``error``)
        ``"<name>: expected a number, got <value>"``.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
        raise error(f"{name}: expected a number, got {format_value(value)}")
    return float(value)


def require_finite(name: str, value, *, error: type[ValueError] = ValueError) -> float:
    """``float(value)`` if it is finite, else raise.

    Raises
    ------
    ValueError (or ``error``)
        ``"<name>: must be finite, got <value>"`` for NaN or an infinity.
    """
    if not math.isfinite(float(value)):
        raise error(f"{name}: must be finite, got {format_value(value)}")
    return float(value)


def require_positive(name: str, value, *, error: type[ValueError] = ValueError) -> float:
    """``float(value)`` if it is greater than zero, else raise.

    NaN fails; ``+inf`` passes (call :func:`require_finite` first to exclude it).

    Raises
    ------
    ValueError (or ``error``)
        ``"<name>: must be > 0, got <value>"``.
    """
    if not float(value) > 0.0:
        raise error(f"{name}: must be > 0, got {format_value(value)}")
    return float(value)


def require_finite_array(
    name: str, values, *, what: str = "values", error: type[ValueError] = ValueError
) -> np.ndarray:
    """``values`` as a float array if every element is finite, else raise.

    Raises
    ------
    ValueError (or ``error``)
        ``"<name>: <what> must be finite"``.
    """
    arr = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise error(f"{name}: {what} must be finite")
    return arr


def require_positive_array(
    name: str, values, *, what: str = "values", error: type[ValueError] = ValueError
) -> np.ndarray:
    """``values`` as a float array if every element is finite and > 0, else raise.

    Raises
    ------
    ValueError (or ``error``)
        ``"<name>: <what> must be positive and finite"``.
    """
    arr = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise error(f"{name}: {what} must be positive and finite")
    return arr
