"""How large the residual is against the sensors' stated noise.

The localisation (:mod:`.localisation`) asks where a residual concentrates, in time,
frequency or swing phase, against a null made of the residual itself; a residual spread
evenly passes it at any level. What it cannot tell is how large the sensor noise is. When
the user states it (a datasheet figure or a static test, the standard deviation of each
channel's noise in the channel's units), the residual's level becomes evidence too: with
the model right, a channel's mean squared residual estimates the noise variance.

Test, per stated channel k: ``T_k = mean(r_k^2) / sigma_k^2``. Under the null its mean
is 1 - p/N (the fit absorbs p of N degrees of freedom) and its standard error is
sqrt(2 / n_k) for Gaussian noise, n_k the residual's effective number of independent
samples (:func:`.measures.effective_sample_size`; for the square of a correlated process
the sum of rho_k^2, not rho_k, sets it, so for positively correlated noise, a low-passed
sensor's, this n_k is on the safe side). A channel is
flagged when ``T_k`` exceeds 1 by more than the one-sided ``1 - alpha / m`` normal
quantile of that error (m stated channels, Bonferroni) and its rms is more than
``margin`` times the stated figure (a datasheet's noise is a typical value, not an exact
one).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.stats import norm

from .measures import effective_sample_size

__all__ = ["level_against_noise"]


def level_against_noise(residuals, channel_names, stated: dict, *, alpha=0.01, margin=1.5) -> dict:
    """The residual's rms against the stated sensor noise, channel by channel.

    Parameters
    ----------
    residuals : ndarray (N, n_y)
        A fit's residuals on one record, in the channels' units.
    channel_names : sequence of str
    stated : dict
        ``{channel: noise standard deviation}`` for some or all channels.
    alpha : float
        Family-wise significance level over the stated channels.
    margin : float
        A channel is flagged only when its residual rms is more than this many times the
        stated noise.

    Returns
    -------
    dict
        ``channel -> {residual_rms, stated_noise, ratio, p_value, significant}`` for the
        stated channels.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> r = rng.normal(0.0, [0.01, 2.0], (3000, 2))
    >>> out = level_against_noise(r, ["theta_rad", "v_lat_air_fps"], {"theta_rad": 0.01,
    ...                                                       "v_lat_air_fps": 0.5})
    >>> out["theta_rad"]["significant"], out["v_lat_air_fps"]["significant"]
    (False, True)
    >>> round(out["v_lat_air_fps"]["ratio"], 1)
    4.0
    """
    r = np.asarray(residuals, dtype=float)
    names = list(channel_names)
    m = max(len(stated), 1)
    out = {}
    for name, sigma in stated.items():
        v = r[:, names.index(name)]
        ratio2 = float(np.mean(v**2)) / sigma**2
        n_eff = effective_sample_size(v)
        p = float(norm.sf((ratio2 - 1.0) / math.sqrt(2.0 / n_eff)))
        ratio = math.sqrt(ratio2)
        out[name] = {
            "residual_rms": math.sqrt(float(np.mean(v**2))),
            "stated_noise": float(sigma),
            "ratio": ratio,
            "p_value": p,
            "significant": bool(p < alpha / m and ratio > margin),
        }
    return out
