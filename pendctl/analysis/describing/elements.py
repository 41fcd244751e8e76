"""Nonlinear elements for describing-function analysis.

Three kinds of element feed :func:`~pendctl.analysis.describing.describing_function`
(:func:`as_element` sorts a callable or a python-control system into one):

* memoryless q = f(x) or q = f(x, x_dot) (:class:`NonlinearElement`), evaluated on whole
  (A, omega, phase) grids at once;
* python-control nonlinearities with memory (backlash, relay with hysteresis; any callable
  whose ``_isstatic()`` is False), a :class:`NonlinearElement` with ``memoryless=False``,
  advanced sample by sample;
* input/output systems with internal dynamics (:class:`DynamicElement`, from a
  :class:`control.NonlinearIOSystem`, :class:`control.StateSpace` or
  :class:`control.TransferFunction`), integrated with the exact sinusoid as input.

A nonlinearity's own describing function (python-control's ``describing_function(A)``
method, as on :class:`control.saturation_nonlinearity`) is kept with the element and used
instead of the quadrature. The other way round, every element speaks python-control's
describing-function protocol (``__call__``, ``describing_function(A)``, ``_isstatic()``):
one that ignores the input rate directly, one that depends on it (N depends on omega)
through its frozen-frequency view :meth:`NonlinearElement.at_frequency`, a
:class:`FrozenFrequencyElement`, so that :func:`control.describing_function` and
:func:`control.describing_function_response` evaluate pendctl's N(A, omega) at that omega.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["NonlinearElement", "DynamicElement", "FrozenFrequencyElement", "as_element"]


class _FrequencyViews:
    """python-control's describing-function protocol for pendctl's elements."""

    def at_frequency(self, omega_rad_s) -> FrozenFrequencyElement:
        """The element at the fixed input frequency ``omega_rad_s``: N(A) = N(A, omega_rad_s).

        The view is what :func:`control.describing_function` and
        :func:`control.describing_function_response` expect of a nonlinearity: its
        ``describing_function(A)`` method returns pendctl's N(A, omega_rad_s).

        Examples
        --------
        >>> import control as ct
        >>> rate = NonlinearElement(lambda x, x_dot: x_dot, uses_rate=True)
        >>> complex(np.round(ct.describing_function(rate.at_frequency(3.0), 2.0), 12))  # j omega
        3j
        """
        return FrozenFrequencyElement(self, omega_rad_s)

    def _isstatic(self) -> bool:
        return bool(self.memoryless)


@dataclass(frozen=True)
class NonlinearElement(_FrequencyViews):
    """A nonlinear element q = f(x) or q = f(x, x_dot) for describing-function analysis.

    Parameters
    ----------
    func : callable
        ``func(x)`` or, with ``uses_rate``, ``func(x, x_dot)``.
    uses_rate : bool
        True if the output depends on x_dot; N then depends on omega.
    memoryless : bool
        False for an element with internal state (hysteresis, backlash): ``func`` is then
        called on scalars in time order and each evaluation starts from a deep copy of it.
    vectorized : bool
        True if a memoryless ``func`` accepts numpy arrays element-wise.
    num_points : int, optional
        Phase samples per period of a uniform grid that resolves this element (None: the
        adaptive quadrature of :mod:`.quadrature` decides).
    name : str
        Label for plots and reprs.
    df_method : callable, optional
        The element's own describing function, ``df_method(A)`` (``df_method(A, omega)``
        with ``uses_rate``) for one amplitude, used instead of the quadrature; it may raise
        NotImplementedError, and where it returns a non-finite value the quadrature is used.

    Examples
    --------
    >>> from pendctl.analysis.describing import describing_function
    >>> cubic = NonlinearElement(lambda x: x**3, name="x^3")
    >>> round(float(describing_function(cubic, 2.0).real), 12)   # 3/4 A^2
    3.0
    """

    func: Callable
    uses_rate: bool = False
    memoryless: bool = True
    vectorized: bool = True
    num_points: int | None = None
    name: str = "n"
    df_method: Callable | None = None

    def __call__(self, x, x_dot=None):
        if not self.uses_rate:
            return self.func(x)
        if x_dot is None:
            raise TypeError(
                f"{self.name}: the output depends on the input rate; call it as (x, x_dot),"
                " or give python-control the view .at_frequency(omega_rad_s)"
            )
        return self.func(x, x_dot)

    def describing_function(self, A):
        """N(A) of an element that ignores the input rate (python-control's protocol).

        Raises
        ------
        ValueError
            If A <= 0, or if the element depends on the input rate (then N depends on
            omega: use :meth:`at_frequency`).
        """
        if self.uses_rate:
            raise ValueError(
                f"{self.name}: N depends on omega; use"
                " .at_frequency(omega_rad_s).describing_function"
            )
        return _evaluate(self, A, None)


@dataclass(frozen=True)
class DynamicElement(_FrequencyViews):
    """An element with internal dynamics: a SISO python-control input/output system.

    The state is integrated (``scipy.integrate.solve_ivp``, DOP853) with the exact input
    x(t) = A sin(omega t) from ``initial_state`` (zero by default) until the output is periodic.

    Parameters
    ----------
    sys : control.NonlinearIOSystem or control.StateSpace
        One input (x), one output (q).
    initial_state : array_like, optional
        State at t = 0; zeros if None.
    rtol, atol : float
        Integration tolerances.
    name : str
        Label.
    """

    sys: Any
    initial_state: np.ndarray | None = None
    rtol: float = 1e-11
    atol: float = 1e-13
    name: str = "dynamic element"

    uses_rate = True  # the response of a dynamic element depends on omega
    memoryless = False
    num_points = None
    df_method = None


@dataclass(frozen=True)
class FrozenFrequencyElement:
    """A rate-dependent element at one input frequency, for python-control.

    python-control's describing functions depend on the amplitude only. This view fixes
    the frequency, N(A) = N(A, omega_rad_s), and implements python-control's
    :class:`control.DescribingFunctionNonlinearity` protocol, so
    ``ct.describing_function(view, A)`` is pendctl's
    ``describing_function(element, A, omega_rad_s)`` and
    ``ct.describing_function_response(G, view, A, omega)`` finds the intersections of
    G(j omega) with the fixed-frequency locus -1/N(A, omega_rad_s); the one at
    omega = omega_rad_s is a harmonic-balance solution.

    Parameters
    ----------
    element : NonlinearElement or DynamicElement
        The element.
    omega_rad_s : float
        The frozen input frequency, rad/s, > 0.
    """

    element: Any
    omega_rad_s: float

    def __post_init__(self):
        w = float(self.omega_rad_s)
        if not (math.isfinite(w) and w > 0.0):
            raise ValueError(f"omega_rad_s: need a positive frequency, got {w:g}")
        object.__setattr__(self, "omega_rad_s", w)

    @property
    def name(self) -> str:
        return f"{self.element.name} at ω = {self.omega_rad_s:g} rad/s"

    def __call__(self, x, x_dot=None):
        """The element output; the rate ``x_dot`` is needed if the element uses it."""
        return self.element(x, x_dot) if x_dot is not None else self.element(x)

    def describing_function(self, A):
        """N(A, omega_rad_s), python-control's ``describing_function(A)``; A > 0."""
        return _evaluate(self.element, A, self.omega_rad_s)

    def _isstatic(self) -> bool:
        return bool(self.element.memoryless)


def _evaluate(element, A, omega):
    """pendctl's N at amplitude(s) A, with python-control's message for A < 0."""
    from .fourier import describing_function

    A_arr = np.asarray(A, dtype=float)
    if np.any(A_arr < 0):
        raise ValueError("cannot evaluate describing function for A < 0")
    return describing_function(element, A_arr, omega)


def _probe_vectorized(func) -> bool:
    probe = np.linspace(-0.5, 0.5, 6).reshape(2, 3)
    try:
        out = np.asarray(func(probe), dtype=float)
    except Exception:  # any failure on an array means "call it on scalars"
        return False
    return out.shape == probe.shape


def as_element(F, *, uses_rate=None, memoryless=None, num_points=None, name=None):
    """Wrap ``F`` as an element for :func:`~pendctl.analysis.describing.describing_function`.

    Parameters
    ----------
    F : NonlinearElement, DynamicElement, control.InputOutputSystem or callable
        A callable of x only is taken python-control style: memoryless unless it has an
        ``_isstatic()`` method returning False (python-control's backlash and relay with
        hysteresis), and with its own describing function if it has a
        ``describing_function(A)`` method. Unlike :func:`control.describing_function`, a
        plain function without ``_isstatic`` is assumed memoryless; pass
        ``memoryless=False`` otherwise.
        A SISO input/output system with states becomes a :class:`DynamicElement`; one
        without states a memoryless element.
    uses_rate, memoryless, num_points, name : optional
        Override what is inferred from ``F``.

    Returns
    -------
    NonlinearElement or DynamicElement
    """
    if isinstance(F, NonlinearElement | DynamicElement):
        return F
    import control as ct

    if isinstance(F, ct.InputOutputSystem):
        if F.ninputs != 1 or F.noutputs != 1:
            raise ValueError(
                f"F: element must be SISO, got {F.ninputs} inputs, {F.noutputs} outputs"
            )
        sys = ct.ss(F) if isinstance(F, ct.TransferFunction) else F
        if sys.nstates == 0:

            def static_output(x, _sys=sys):
                return float(np.squeeze(_sys.output(0.0, np.zeros(0), np.atleast_1d(x))))

            return NonlinearElement(
                static_output, vectorized=False, num_points=num_points, name=name or sys.name
            )
        return DynamicElement(sys, name=name or sys.name)
    if not callable(F):
        raise ValueError(
            f"F: expected a callable or an input/output system, got {type(F).__name__}"
        )
    if memoryless is None:
        memoryless = bool(F._isstatic()) if hasattr(F, "_isstatic") else True
    uses_rate = bool(uses_rate)
    vectorized = memoryless and not uses_rate and _probe_vectorized(F)
    method = getattr(F, "describing_function", None)
    return NonlinearElement(
        F,
        uses_rate=uses_rate,
        memoryless=memoryless,
        vectorized=vectorized,
        num_points=num_points,
        name=name or getattr(F, "name", None) or getattr(F, "__name__", type(F).__name__),
        df_method=method if callable(method) else None,
    )


def _kind(element) -> str:
    """The Fourier path that evaluates ``element``: memoryless, sequential or dynamic."""
    if isinstance(element, DynamicElement):
        return "dynamic"
    return "memoryless" if element.memoryless else "sequential"
