"""Touchdown statistics of a Monte Carlo study: exceedance, intervals, sensitivities, plots.

Every run falls in one class (:data:`RUN_CLASSES`, decided by the runner where the run
is integrated): ``landed``, ``left_validity`` (a limit of the model's domain crossed
before the ground), ``integration_failure`` or ``timeout``. Statistics are over the
landed runs, with their count. Exceedance of a limit is the event "touchdown value >
limit"; its probability is the fraction of landed runs with the event, and its 95 %
interval is Wilson's score interval (default) or the Clopper-Pearson exact interval, both
from :func:`scipy.stats.binomtest`. Both keep their coverage near the nominal level for
the small probabilities a touchdown study is after, where the normal approximation fails
(Newcombe 1998). The conservative bound counts every run that did not land as
exceeding.

Sensitivity of each limit to each dispersed input, two ways:

- the Spearman rank correlation of the input with the touchdown metric and with the
  exceedance indicator (monotone association, no model);
- the coefficient of a logistic regression of the indicator on all dispersed inputs,
  standardised (change of the log-odds of exceeding per standard deviation of the
  input, the others held), with a weak ridge penalty (1/2 sum beta^2) that keeps the
  estimate finite when an input separates the classes.

The swing phase at full open is circular, so it enters neither (its linear correlation
means nothing); theta0 and theta_dot0 columns hold the same information.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core.plotting import control_plot, panel_axes
from .dispersions import TOUCHDOWN_METRICS, Dispersions

__all__ = [
    "RUN_CLASSES",
    "proportion_interval",
    "wilson_interval",
    "clopper_pearson_interval",
    "logistic_sensitivity",
    "MonteCarloResult",
]

#: The ``method`` names of the intervals and scipy's for them.
_CI_METHODS = {"wilson": "wilson", "clopper-pearson": "exact"}
#: Run classes (the ``status`` column), landed first.
RUN_CLASSES = ("landed", "left_validity", "integration_failure", "timeout")


def proportion_interval(
    successes: int, trials: int, confidence: float = 0.95, method: str = "wilson"
):
    """Confidence interval of a binomial proportion, from :func:`scipy.stats.binomtest`.

    ``method`` is ``"wilson"`` (the score interval) or ``"clopper-pearson"`` (the exact
    one); with no trials the interval is [0, 1].

    Examples
    --------
    >>> lo, hi = proportion_interval(81, 263)
    >>> round(lo, 4), round(hi, 4)
    (0.2553, 0.3662)
    """
    from scipy.stats import binomtest

    if method not in _CI_METHODS:
        raise ValueError(f"method: expected 'wilson' or 'clopper-pearson', got {method!r}")
    k, n = _check_counts(successes, trials)
    if n == 0:
        return (0.0, 1.0)
    ci = binomtest(k, n).proportion_ci(_check_conf(confidence), method=_CI_METHODS[method])
    return (float(ci.low), float(ci.high))


def wilson_interval(successes: int, trials: int, confidence: float = 0.95):
    """Wilson score interval (:func:`proportion_interval` with ``method="wilson"``).

    Examples
    --------
    >>> lo, hi = wilson_interval(81, 263)
    >>> round(lo, 4), round(hi, 4)
    (0.2553, 0.3662)
    """
    return proportion_interval(successes, trials, confidence, "wilson")


def clopper_pearson_interval(successes: int, trials: int, confidence: float = 0.95):
    """Clopper-Pearson interval (:func:`proportion_interval`, ``method="clopper-pearson"``).

    Examples
    --------
    >>> lo, hi = clopper_pearson_interval(0, 20)
    >>> lo, round(hi, 4)
    (0.0, 0.1684)
    """
    return proportion_interval(successes, trials, confidence, "clopper-pearson")


def _check_counts(k, n):
    if int(n) != n or n < 0:
        raise ValueError(f"trials: expected a non-negative integer, got {n!r}")
    if int(k) != k or not 0 <= k <= n:
        raise ValueError(f"successes: expected an integer in [0, trials], got {k!r}")
    return int(k), int(n)


def _check_conf(c):
    if not 0 < c < 1:
        raise ValueError(f"confidence: must be in (0, 1), got {c!r}")
    return float(c)


def _rank_correlation(x, y) -> float | None:
    from scipy.stats import spearmanr

    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if np.ptp(x) == 0 or np.ptp(y) == 0:
        return None
    return float(spearmanr(x, y).statistic)


def logistic_sensitivity(X, y, penalty: float = 1.0, iterations: int = 50):
    """Standardised logistic-regression coefficients of a 0/1 outcome on inputs.

    Parameters
    ----------
    X : ndarray (n, p)
        Inputs (standardised inside: zero mean, unit standard deviation).
    y : ndarray (n,) of bool
    penalty : float
        Ridge weight on the slopes (not on the intercept).

    Returns
    -------
    ndarray (p,) or None
        Log-odds change per standard deviation of each input; None when ``y`` is all
        one class.
    """
    X = np.asarray(X, dtype=float)
    y = np.asarray(y, dtype=float)
    if y.min() == y.max():
        return None
    Z = (X - X.mean(axis=0)) / X.std(axis=0)
    A = np.column_stack([np.ones(len(y)), Z])
    beta = np.zeros(A.shape[1])
    beta[0] = math.log(y.mean() / (1 - y.mean()))
    ridge = np.full(A.shape[1], float(penalty))
    ridge[0] = 0.0
    for _ in range(iterations):  # Newton on the penalised log-likelihood
        eta = np.clip(A @ beta, -35, 35)
        p = 1.0 / (1.0 + np.exp(-eta))
        grad = A.T @ (y - p) - ridge * beta
        H = (A * (p * (1 - p))[:, None]).T @ A + np.diag(ridge)
        step = np.linalg.solve(H, grad)
        beta += step
        if np.max(np.abs(step)) < 1e-10:
            break
    return beta[1:]


def _interval(method):
    if method not in _CI_METHODS:
        raise ValueError(f"method: expected 'wilson' or 'clopper-pearson', got {method!r}")
    return lambda k, n, confidence: proportion_interval(k, n, confidence, method)


def _percentile_ranks(values) -> np.ndarray:
    """Percentile rank (0-100) of each value among ``values`` (ties share their mean rank)."""
    from scipy.stats import rankdata

    v = np.asarray(values, dtype=float)
    if v.size < 2:
        return np.full(v.size, 50.0)
    return 100.0 * (rankdata(v) - 0.5) / v.size


def _summary(values) -> dict:
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        out = {k: None for k in ("p50", "p99", "max", "mean", "std", "p1", "p5", "p95")}
        return out | {"count": 0}
    if not np.all(np.isfinite(v)):  # the runner never lands a non-finite state
        raise ValueError("touchdown: a landed run carries a non-finite value")
    return {
        "count": int(v.size),
        "p50": float(np.percentile(v, 50)),
        "p99": float(np.percentile(v, 99)),
        "max": float(v.max()),
        "mean": float(v.mean()),
        "std": float(v.std(ddof=1)) if v.size > 1 else 0.0,
        "p1": float(np.percentile(v, 1)),
        "p5": float(np.percentile(v, 5)),
        "p95": float(np.percentile(v, 95)),
    }


@dataclass(repr=False)
class MonteCarloResult:
    """A finished (or partial) touchdown study.

    Attributes
    ----------
    table : pandas.DataFrame
        One row per run, sorted by ``run_index``: every input beside the touchdown
        state (the columns of ``results.parquet``).
    runs, seed : int
    engine : dict
        ``{"kind": ..., "workers": ...}`` as in docs/cli.md.
    dispersions : Dispersions
        The inputs and the (illustrative) limits.
    params : Parameters
    results_path : Path or None
        ``results.parquet`` (None while runs are missing).
    out_dir : Path
    complete : bool
        Every run present.
    chunks : dict
        Chunks computed by this call, reused from the folder, in all.
    elapsed_s : float
        Wall time of the computing part of the call (cluster start-up included).
    integration : dict
        ``dt_s`` and ``max_step_s``.
    """

    table: object
    runs: int
    seed: int
    engine: dict
    dispersions: Dispersions
    params: object
    results_path: Path | None
    out_dir: Path
    complete: bool
    chunks: dict = field(default_factory=dict)
    elapsed_s: float = 0.0
    integration: dict = field(default_factory=dict)

    def __post_init__(self):
        if "reached_ground" not in self.table:  # no chunk yet: an empty table of runs
            import pandas as pd

            cols = {k: pd.Series(dtype=float) for k in TOUCHDOWN_METRICS + ("touchdown_time_s",)}
            cols |= {
                "status": pd.Series(dtype=object),
                "validity_limit": pd.Series(dtype=object),
                "reached_ground": pd.Series(dtype=bool),
                "attempts": pd.Series(dtype="int64"),
                "aero_redraws": pd.Series(dtype="int64"),
            }
            self.table = pd.DataFrame(cols)

    # ------------------------------------------------------------------ views
    @property
    def landed(self):
        """Rows of the runs that landed (touched down inside the model's domain)."""
        if "reached_ground" not in self.table:
            return self.table
        return self.table[self.table["reached_ground"].to_numpy(bool)]

    @property
    def not_landed(self):
        """Rows of the runs that did not land: left the model's validity, failed, timed out."""
        if "reached_ground" not in self.table:
            return self.table
        return self.table[~self.table["reached_ground"].to_numpy(bool)]

    @property
    def limits(self) -> dict:
        return dict(self.dispersions.limits)

    def touchdown_summary(self) -> dict:
        """``metric -> {count, p50, p99, max, mean, std, p1, p5, p95}`` over the landed runs."""
        landed = self.landed
        keys = TOUCHDOWN_METRICS + ("touchdown_time_s",)
        return {k: _summary(landed[k].to_numpy()) for k in keys}

    def exceeded(self, limit_name: str) -> np.ndarray:
        """Indicator of ``metric > limit`` over the landed runs."""
        if limit_name not in self.limits:
            raise ValueError(f"limit_name: no limit {limit_name!r}; have {', '.join(self.limits)}")
        return self.landed[limit_name].to_numpy() > self.limits[limit_name]

    def exceedance(self, method: str = "wilson", confidence: float = 0.95) -> dict:
        """``limit name -> {limit, probability, ci95, count, trials, counting_not_landed}``.

        ``probability`` and ``ci95`` (the docs/cli.md keys) are over the landed runs;
        ``counting_not_landed`` gives the same with every run that did not land (its state
        left the model's domain, see ``status``) counted as an exceedance, the
        conservative reading. ``method`` is ``"wilson"`` or ``"clopper-pearson"``.
        """
        interval = _interval(method)
        n, f = len(self.landed), len(self.not_landed)
        out = {}
        for name, limit in self.limits.items():
            k = int(self.exceeded(name).sum())
            out[name] = {
                "limit": float(limit),
                "probability": k / n if n else None,
                "ci95": list(interval(k, n, confidence)),
                "count": k,
                "trials": n,
                "counting_not_landed": {
                    "probability": (k + f) / (n + f) if n + f else None,
                    "ci95": list(interval(k + f, n + f, confidence)),
                },
            }
        return out

    def exceedance_any(self, method: str = "wilson", confidence: float = 0.95) -> dict:
        """Probability that at least one limit is exceeded, with its interval.

        ``counting_not_landed`` counts every run that did not land as exceeding.
        """
        interval = _interval(method)
        n, f = len(self.landed), len(self.not_landed)
        if not self.limits:
            return {"probability": None, "ci95": [0.0, 1.0], "count": 0, "trials": n}
        any_ = np.any([self.exceeded(k) for k in self.limits], axis=0)
        k = int(any_.sum())
        return {
            "probability": k / n if n else None,
            "ci95": list(interval(k, n, confidence)),
            "count": k,
            "trials": n,
            "counting_not_landed": {
                "probability": (k + f) / (n + f) if n + f else None,
                "ci95": list(interval(k + f, n + f, confidence)),
            },
        }

    def sensitivity_inputs(self) -> list:
        """Dispersed inputs that vary in the table (the swing phase left out: circular)."""
        cols = [c for c in self.dispersions.dispersed if c != "swing_phase_deg"]
        if "swing_phase_deg" in self.dispersions.dispersed:
            cols += ["theta0_rad", "theta_dot0_rad_s"]
        landed = self.landed
        if len(landed) < 3:
            return []
        return [c for c in cols if c in landed and np.ptp(landed[c].to_numpy()) > 0]

    def sensitivity(self) -> dict:
        """``limit -> input -> {rank_correlation_metric, rank_correlation_exceedance,
        logistic_coefficient}`` (None where undefined)."""
        inputs = self.sensitivity_inputs()
        landed = self.landed
        X = landed[inputs].to_numpy(float) if inputs else np.empty((len(landed), 0))
        out = {}
        for name in self.limits:
            metric = landed[name].to_numpy(float)
            hit = self.exceeded(name)
            coef = logistic_sensitivity(X, hit) if inputs and len(landed) > 2 else None
            out[name] = {
                col: {
                    "rank_correlation_metric": _rank_correlation(X[:, j], metric),
                    "rank_correlation_exceedance": _rank_correlation(X[:, j], hit),
                    "logistic_coefficient": None if coef is None else float(coef[j]),
                }
                for j, col in enumerate(inputs)
            }
        return out

    def _count(self, status: str) -> int:
        return int(np.count_nonzero(self.table["status"] == status)) if len(self.table) else 0

    def run_classes(self) -> dict:
        """``class -> {count, ...}`` for every class of :data:`RUN_CLASSES`.

        Each class that is not ``landed`` and holds runs also gives ``limits`` (runs per
        crossed limit of the model's domain, ``left_validity`` only), ``attempts`` (runs
        per number of attempts: the retries made) and ``inputs``: for every dispersed
        input its ``min`` and ``max`` over the class and ``percentile``, the mean
        percentile rank of the class's values among all runs (50: typical; near 0 or
        100: the class comes from a tail of that input).
        """
        table = self.table
        status = table["status"].to_numpy() if len(table) else np.zeros(0, dtype=object)
        inputs = [c for c in self.dispersions.dispersed if c in table]
        ranks = {c: _percentile_ranks(table[c].to_numpy(float)) for c in inputs}
        out = {}
        for name in RUN_CLASSES:
            sel = status == name
            block = {"count": int(np.count_nonzero(sel))}
            if name != "landed" and block["count"]:
                rows = table[sel]
                if name == "left_validity":
                    block["limits"] = {
                        str(k): int(v) for k, v in rows["validity_limit"].value_counts().items()
                    }
                block["attempts"] = {
                    str(k): int(v) for k, v in rows["attempts"].value_counts().sort_index().items()
                }
                block["inputs"] = {
                    c: {
                        "min": float(rows[c].min()),
                        "max": float(rows[c].max()),
                        "percentile": float(ranks[c][sel].mean()),
                    }
                    for c in inputs
                }
            out[name] = block
        return out

    def to_dict(self) -> dict:
        """The docs/cli.md ``montecarlo`` JSON, plus details (all JSON-ready)."""
        table = self.table
        n = len(table)
        redraws = table["aero_redraws"].to_numpy() if n else np.zeros(0)
        return {
            "runs": int(self.runs),
            "seed": int(self.seed),
            "engine": dict(self.engine),
            "touchdown": self.touchdown_summary(),
            "exceedance": self.exceedance(),
            "exceedance_any": self.exceedance_any(),
            "ci_method": "wilson",
            "ci_source": "scipy.stats.binomtest(...).proportion_ci",
            "limits_note": "illustrative limits: no public Orion touchdown limit is known",
            "sensitivity": self.sensitivity(),
            "results_path": None if self.results_path is None else str(self.results_path),
            "complete": bool(self.complete),
            "runs_present": int(len(table)),
            "runs_landed": int(len(self.landed)),
            "runs_diverged": int(len(self.not_landed) - self._count("timeout")),
            "runs_timeout": self._count("timeout"),
            "runs_by_class": self.run_classes(),
            "aero_redraws": {
                "runs_redrawn": int(np.count_nonzero(redraws)),
                "total": int(redraws.sum()),
            },
            "chunks": dict(self.chunks),
            "elapsed_s": float(self.elapsed_s),
            "integration": dict(self.integration),
            "dispersions": self.dispersions.to_dict(),
        }

    # ------------------------------------------------------------------ plots
    def to_pandas(self):
        """The runs table (one row per run, the columns of ``results.parquet``)."""
        return self.table.copy()

    def plot(self, ax=None, fig=None):
        """Touchdown distributions with their limits and a scatter of angle vs speed.

        ``ax``: the 2 x 2 panels (else drawn into ``fig``, or a new figure). Returns a
        :class:`control.ControlPlot`.
        """
        landed = self.landed
        grid = panel_axes(ax, (2, 2), fig=fig, figsize=(11, 7.5))
        axes, fig = grid, grid[0, 0].figure
        panels = (
            ("swing_angle_deg", "swing angle at touchdown [deg]"),
            ("horizontal_speed_fps", "capsule horizontal speed [ft/s]"),
            ("vertical_speed_fps", "capsule vertical speed [ft/s]"),
        )
        for ax, (key, label) in zip(axes.flat[:3], panels, strict=True):
            ax.hist(landed[key], bins=60, color="C0", alpha=0.8, label=f"{len(landed)} runs")
            if key in self.limits:
                ax.axvline(self.limits[key], color="C3", ls="--", label="limit (illustrative)")
            ax.set_xlabel(label)
            ax.set_ylabel("runs")
            ax.legend(loc="upper right")
            ax.grid(True, alpha=0.3)
        ax = axes.flat[3]
        hit = np.zeros(len(landed), dtype=bool)
        for name in self.limits:
            hit |= self.exceeded(name)
        ax.scatter(
            landed["swing_angle_deg"][~hit], landed["horizontal_speed_fps"][~hit],
            s=3, color="C0", label="within limits",
        )  # fmt: skip
        ax.scatter(
            landed["swing_angle_deg"][hit], landed["horizontal_speed_fps"][hit],
            s=3, color="C3", label="a limit exceeded",
        )  # fmt: skip
        for key, draw in (("swing_angle_deg", ax.axvline), ("horizontal_speed_fps", ax.axhline)):
            if key in self.limits:
                draw(self.limits[key], color="k", ls="--", lw=0.8)
        ax.set_xlabel("swing angle at touchdown [deg]")
        ax.set_ylabel("capsule horizontal speed [ft/s]")
        ax.legend(loc="upper left", markerscale=4)
        ax.grid(True, alpha=0.3)
        fig.suptitle(f"Touchdown Monte Carlo: {len(landed)} runs, seed {self.seed}")
        fig.tight_layout()
        return control_plot(grid)

    def plot_sensitivity(self, ax=None, fig=None):
        """Rank correlation of each dispersed input with each exceedance indicator.

        Returns a :class:`control.ControlPlot`.
        """
        sens = self.sensitivity()
        inputs = self.sensitivity_inputs()
        (ax,) = panel_axes(ax, fig=fig, figsize=(9, 0.35 * len(inputs) + 2)).flat
        fig = ax.figure
        y = np.arange(len(inputs))
        width = 0.8 / max(1, len(sens))
        for m, (name, block) in enumerate(sens.items()):
            vals = [block[c]["rank_correlation_exceedance"] or 0.0 for c in inputs]
            ax.barh(y + m * width, vals, height=width, label=f"{name} > {self.limits[name]:g}")
        ax.set_yticks(y + 0.4 - width / 2, inputs)
        ax.axvline(0, color="k", lw=0.8)
        ax.set_xlabel("Spearman rank correlation with the exceedance indicator [-]")
        ax.legend(loc="lower right")
        ax.grid(True, axis="x", alpha=0.3)
        fig.tight_layout()
        return control_plot(ax)

    def __repr__(self):
        ex = ", ".join(
            f"P({k}>{v['limit']:g})={v['probability']:.3g}"
            for k, v in self.exceedance().items()
            if v["probability"] is not None
        )
        state = "" if self.complete else f", incomplete: {len(self.table)} runs present"
        if len(self.not_landed):
            state += f", {len(self.not_landed)} not landed"
        return (
            f"MonteCarloResult(runs={self.runs}, seed={self.seed}, "
            f"engine={self.engine['kind']}{state}{'; ' + ex if ex else ''})"
        )
