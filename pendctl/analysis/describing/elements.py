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
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["NonlinearElement", "DynamicElement", "as_element"]


@dataclass(frozen=True)
class NonlinearElement:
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
        Phase samples per period this element needs (None: the module default).
    name : str
        Label for plots and reprs.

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

    def __call__(self, x, x_dot=None):
        return self.func(x, x_dot) if self.uses_rate else self.func(x)


@dataclass(frozen=True)
class DynamicElement:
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
        hysteresis). Unlike :func:`control.describing_function`, a plain function without
        ``_isstatic`` is assumed memoryless; pass ``memoryless=False`` otherwise.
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
    return NonlinearElement(
        F,
        uses_rate=uses_rate,
        memoryless=memoryless,
        vectorized=vectorized,
        num_points=num_points,
        name=name or getattr(F, "__name__", type(F).__name__),
    )


def _kind(element) -> str:
    """The Fourier path that evaluates ``element``: memoryless, sequential or dynamic."""
    if isinstance(element, DynamicElement):
        return "dynamic"
    return "memoryless" if element.memoryless else "sequential"
