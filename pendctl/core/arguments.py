"""Keyword-argument hygiene for the public API: renamed spellings and checked extras.

pendctl's arguments carry their unit in the name (``duration_s``, ``dt_s``,
``theta0_rad``); earlier spellings keep working for a while with a
:class:`DeprecationWarning` that names the new one.

Examples
--------
>>> import warnings
>>> @renamed_arguments(duration="duration_s")
... def run(duration_s=1.0):
...     return duration_s
>>> with warnings.catch_warnings(record=True) as caught:
...     warnings.simplefilter("always")
...     value = run(duration=3.0)
>>> value, caught[0].category.__name__
(3.0, 'DeprecationWarning')
>>> str(caught[0].message)
"run(): 'duration' is deprecated, use 'duration_s'"
"""

from __future__ import annotations

import functools
import warnings

__all__ = ["renamed_arguments", "check_keywords"]


def renamed_arguments(**renames: str):
    """Decorator: accept each old keyword ``old=new`` as ``new``, with a DeprecationWarning.

    Giving both spellings is a TypeError naming both.
    """

    def decorate(func):
        name = func.__qualname__.removesuffix(".__init__")

        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            for old, new in renames.items():
                if old not in kwargs:
                    continue
                if new in kwargs:
                    raise TypeError(f"{name}(): got both {old!r} and its new name {new!r}")
                warnings.warn(
                    f"{name}(): {old!r} is deprecated, use {new!r}",
                    DeprecationWarning,
                    stacklevel=2,
                )
                kwargs[new] = kwargs.pop(old)
            return func(*args, **kwargs)

        return wrapper

    return decorate


def check_keywords(function_name: str, given: dict, allowed) -> None:
    """Raise TypeError naming the first keyword of ``given`` that is not in ``allowed``.

    For functions that take ``**kwargs`` and pass them on (python-control's convention:
    an unknown keyword is an error, not silently dropped).

    >>> check_keywords("simulate_batch", {"wind": None, "dens": 1}, ("wind", "density"))
    Traceback (most recent call last):
    ...
    TypeError: simulate_batch() got an unexpected keyword argument 'dens'
    """
    for key in given:
        if key not in allowed:
            raise TypeError(f"{function_name}() got an unexpected keyword argument {key!r}")
