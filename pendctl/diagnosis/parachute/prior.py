"""Prior knowledge of the parachute baseline: a Gaussian prior on the five aerodynamic
parameters from a wind-tunnel database (:func:`aerodynamic_prior`)."""

from __future__ import annotations

import math

from ...params import AERO_NAMES, Parameters, parameter_set_argument

__all__ = ["aerodynamic_prior"]


@parameter_set_argument()
def aerodynamic_prior(params: Parameters, sd_pct=10.0) -> dict:
    """Gaussian prior ``{name: (mean, sd)}`` on the five aerodynamic parameters.

    Parameters
    ----------
    params : Parameters
        The database values (e.g. ``preset("cdt311")``).
    sd_pct : float or mapping
        Standard deviation in percent of each value (one number for all, or
        ``{name: pct}``; names left out get no prior).

    Examples
    --------
    >>> from pendctl.params import preset
    >>> prior = aerodynamic_prior(preset("cdt311"), sd_pct={"CN_alpha": 10.0})
    >>> mean, sd = prior["CN_alpha"]
    >>> round(sd / mean, 3)
    0.1
    """
    pct = sd_pct if isinstance(sd_pct, dict) else dict.fromkeys(AERO_NAMES, sd_pct)
    prior = {}
    for name, p in pct.items():
        if name not in AERO_NAMES:
            raise ValueError(f"sd_pct: unknown aerodynamic parameter {name!r}")
        value, p = float(getattr(params, name)), float(p)
        if not (math.isfinite(p) and p > 0.0) or value == 0.0:
            raise ValueError(f"sd_pct[{name!r}]: needs a positive percentage of a non-zero value")
        prior[name] = (value, abs(value) * p / 100.0)
    return prior
