"""Result objects of the gap diagnosis: one candidate's fit and scores
(:class:`CandidateResult`) and a whole run (:class:`DiagnosisResult`, the ``diagnose``
JSON of ``docs/cli.md``)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..core.jsonsafe import to_json
from ..core.plotting import control_plot, panel_axes

__all__ = ["CandidateResult", "DiagnosisResult"]


@dataclass
class CandidateResult:
    """One candidate's fit and scores."""

    effect: str
    parameters: dict
    delta_bic: float
    gap_train: float
    gap_holdout: float
    shrink_train_pct: float
    shrink_holdout_pct: float
    channel_gaps_holdout: list
    converged: bool
    supported: bool = False
    message: str = ""
    holdout_fit: np.ndarray | None = field(default=None, repr=False)
    delta_bic_holdout: float = math.nan
    train_residuals: np.ndarray | None = field(default=None, repr=False)
    #: Residual on the holdout records (stacked as the holdout problem stacks them).
    holdout_residuals: np.ndarray | None = field(default=None, repr=False)
    #: Holdout gap with the extras re-fitted on the holdout charged, and with a prior
    #: its chi-square change folded in (ranking key; module notes).
    holdout_score: float = math.nan
    #: Change of the prior's chi-square against the baseline (0 without a prior).
    delta_chi2_prior: float = 0.0
    #: Shared parameters against the prior, in prior standard deviations.
    prior_z: dict = field(default_factory=dict)
    #: Extra parameters against the baseline, (training, holdout).
    n_extra: tuple = (0, 0)
    #: A pair against each member supported alone: ``member -> {delta_bic,
    #: delta_bic_holdout, shrink_holdout_pct}`` of the pair relative to that member.
    pair_evidence: dict = field(default_factory=dict)
    #: Holdout shrinkage predicted from the training records alone, % (None when not
    #: predicted; :mod:`~pendctl.diagnosis.prediction`), its band [lo, hi] (%), the
    #: method, why there is none ("" when predicted) and the folds behind it.
    predicted_shrink_holdout_pct: float | None = None
    predicted_shrink_holdout_band_pct: list | None = None
    prediction_method: str = ""
    prediction_reason: str = "not predicted"
    prediction_folds: list = field(default_factory=list, repr=False)

    def set_prediction(self, found: dict) -> None:
        """Take the entries of :func:`~pendctl.diagnosis.prediction.predict_shrinkage`."""
        for key, value in {**self.no_prediction(""), **found}.items():
            setattr(self, key, value)

    @staticmethod
    def no_prediction(reason: str) -> dict:
        """The prediction entries of the JSON when there is none, with its reason."""
        return {
            "predicted_shrink_holdout_pct": None,
            "predicted_shrink_holdout_band_pct": None,
            "prediction_method": "",
            "prediction_reason": reason,
            "prediction_folds": [],
        }

    def prediction_dict(self) -> dict:
        """The prediction entries of the JSON (strict: no NaN)."""
        band = self.predicted_shrink_holdout_band_pct
        return {
            "predicted_shrink_holdout_pct": _num(self.predicted_shrink_holdout_pct)
            if self.predicted_shrink_holdout_pct is not None
            else None,
            "predicted_shrink_holdout_band_pct": None if band is None else [_num(x) for x in band],
            "prediction_method": self.prediction_method,
            "prediction_reason": self.prediction_reason,
            "prediction_folds": to_json(self.prediction_folds, nonfinite="null"),
        }

    def to_dict(self):
        return {
            "effect": self.effect,
            "delta_bic": _num(self.delta_bic),
            "delta_bic_holdout": _num(self.delta_bic_holdout),
            "delta_chi2_prior": _num(self.delta_chi2_prior),
            "shrink_train_pct": _num(self.shrink_train_pct),
            "shrink_holdout_pct": _num(self.shrink_holdout_pct),
            "parameters": {k: _num(v) for k, v in self.parameters.items()},
            "gap_train": _num(self.gap_train),
            "gap_holdout": _num(self.gap_holdout),
            "channel_gaps_holdout": [_num(x) for x in self.channel_gaps_holdout],
            "supported": bool(self.supported),
            "converged": bool(self.converged),
            "pair_evidence": {
                m: {k: _num(v) for k, v in ev.items()} for m, ev in self.pair_evidence.items()
            },
            **self.prediction_dict(),
        }

    @classmethod
    def from_dict(cls, data: dict) -> CandidateResult:
        """The candidate of its :meth:`to_dict` entry (numbers stored as null are NaN
        again; the arrays and the ranking score, not in the JSON, are missing).

        ``from_dict(d).to_dict() == d`` for every entry ``to_dict`` writes.
        """
        prediction = {k: data[k] for k in cls.no_prediction("")}
        band = prediction["predicted_shrink_holdout_band_pct"]
        return cls(
            effect=data["effect"],
            parameters={k: _float(v) for k, v in data["parameters"].items()},
            delta_bic=_float(data["delta_bic"]),
            gap_train=_float(data["gap_train"]),
            gap_holdout=_float(data["gap_holdout"]),
            shrink_train_pct=_float(data["shrink_train_pct"]),
            shrink_holdout_pct=_float(data["shrink_holdout_pct"]),
            channel_gaps_holdout=[_float(x) for x in data["channel_gaps_holdout"]],
            converged=bool(data["converged"]),
            supported=bool(data["supported"]),
            delta_bic_holdout=_float(data["delta_bic_holdout"]),
            delta_chi2_prior=_float(data["delta_chi2_prior"]),
            pair_evidence={
                m: {k: _float(v) for k, v in ev.items()} for m, ev in data["pair_evidence"].items()
            },
            predicted_shrink_holdout_pct=prediction["predicted_shrink_holdout_pct"],
            predicted_shrink_holdout_band_pct=None if band is None else list(band),
            prediction_method=prediction["prediction_method"],
            prediction_reason=prediction["prediction_reason"],
            prediction_folds=prediction["prediction_folds"],
        )


def _float(x) -> float:
    """A number of the JSON: NaN for null (a number that was not finite)."""
    return math.nan if x is None else float(x)


def _num(x):
    """A number for the JSON: None when missing or not finite."""
    try:
        return to_json(float(x), nonfinite="null")
    except (TypeError, ValueError):
        return None


@dataclass
class DiagnosisResult:
    """Verdict, ranking, localisation and shrinkage of one diagnosis run."""

    family: str
    baseline: dict
    localisation: dict
    ranking: list
    verdict: dict
    holdout_overlay: dict = field(default_factory=dict, repr=False)
    notes: list = field(default_factory=list)
    #: What each side covers (amplitude, altitude, density, time) and whether the
    #: holdout's residual holds structure outside the training envelope.
    envelope: dict = field(default_factory=dict)
    #: The evidence between the verdict's candidate and each other supported one
    #: (:func:`~pendctl.diagnosis.evidence.discrimination.compare_candidates`).
    discrimination: list = field(default_factory=list)

    def to_pandas(self):
        """The ranking: one row per candidate, best first (the JSON ``ranking`` numbers)."""
        import pandas as pd

        rows = []
        for c in self.ranking:
            skip = ("parameters", "pair_evidence", "prediction_folds")
            row = {k: v for k, v in c.to_dict().items() if k not in skip}
            row["channel_gaps_holdout"] = list(c.channel_gaps_holdout)
            row["holdout_score"] = c.holdout_score
            rows.append(row)
        return pd.DataFrame(rows).set_index("effect") if rows else pd.DataFrame()

    def to_dict(self) -> dict:
        """The docs/cli.md ``diagnose`` JSON."""
        return {
            "family": self.family,
            "baseline": self.baseline,
            "localisation": self.localisation,
            "ranking": [c.to_dict() for c in self.ranking],
            "verdict": self.verdict,
            "envelope": self.envelope,
            # A cosine of a vanishing change is undefined: null, not NaN.
            "discrimination": to_json(self.discrimination, nonfinite="null"),
            "notes": list(self.notes),
        }

    @classmethod
    def from_dict(cls, data: dict) -> DiagnosisResult:
        """The result of its docs/cli.md ``diagnose`` JSON (:meth:`to_dict`), e.g. as a
        diagnosis of many flights stores it; ``from_dict(d).to_dict() == d``.

        The JSON does not hold the arrays (residuals, the holdout overlay of
        :meth:`plot`'s last panel) nor each candidate's ranking score.
        """
        return cls(
            family=data["family"],
            baseline=data["baseline"],
            localisation=data["localisation"],
            ranking=[CandidateResult.from_dict(c) for c in data["ranking"]],
            verdict=data["verdict"],
            envelope=data["envelope"],
            discrimination=data["discrimination"],
            notes=list(data["notes"]),
        )

    def prediction_summary(self) -> str:
        """One line: the verdict's predicted holdout shrinkage (training records alone)
        against the realised one, or why there is no prediction."""
        v = self.verdict
        pred = v.get("predicted_shrink_holdout_pct")
        if pred is None:
            why = v.get("prediction_reason") or "not predicted"
            return f"predicted holdout shrinkage: none ({why})"
        lo, hi = v["predicted_shrink_holdout_band_pct"]
        return (
            f"predicted holdout shrinkage {pred:.1f} % (folds {lo:.1f} to {hi:.1f} %, from the "
            f"training records alone), realised {v['shrink_holdout_pct']:.1f} %"
        )

    def __repr__(self):
        v = self.verdict
        return (
            f"DiagnosisResult(verdict={v['effect']!r}, confidence={v['confidence']}, "
            f"gap {v['gap_before']:.4f} -> {v['gap_after']:.4f} on the holdout)"
        )

    def plot(self, ax=None, fig=None):
        """Residual map by time window, ranking with shrinkage bars, holdout overlay.

        ``ax``: the 2 x 2 panels (else drawn into ``fig``, or a new figure). Returns a
        :class:`control.ControlPlot`.
        """
        axes = panel_axes(ax, (2, 2), fig=fig, figsize=(11, 7))
        fig = axes[0, 0].figure
        ax = axes[0, 0]
        tw = self.localisation.get("time_windows", [])
        if tw:
            centers = [0.5 * (w["t_start_s"] + w["t_end_s"]) for w in tw]
            widths = [w["t_end_s"] - w["t_start_s"] for w in tw]
            colors = ["C3" if w["significant"] else "C0" for w in tw]
            ax.bar(centers, [w["share"] for w in tw], width=widths, color=colors, edgecolor="k")
            ax.axhline(1.0 / len(tw), color="k", ls=":", label="uniform share")
            ax.legend()
        ax.set_xlabel("time [s]")
        ax.set_ylabel("share of squared residual")
        ax.set_title("where: residual by time window (red: significant)")
        ax = axes[0, 1]
        fr = self.localisation.get("frequency", [])
        if fr:
            ax.bar([f"{f['harmonic']}f" for f in fr], [f["share"] for f in fr],
                   color=["C3" if f["significant"] else "C0" for f in fr])  # fmt: skip
            ax.plot([f"{f['harmonic']}f" for f in fr], [f["null_share"] for f in fr], "k_", ms=20,
                    label="noise null")  # fmt: skip
            ax.legend()
        ax.set_ylabel("share of residual power")
        ax.set_title("where: residual at the swing harmonics")
        ax = axes[1, 0]
        names = [c.effect for c in self.ranking]
        vals = [
            c.shrink_holdout_pct if math.isfinite(c.shrink_holdout_pct) else 0 for c in self.ranking
        ]
        ax.barh(
            names[::-1],
            vals[::-1],
            color=["C2" if c.supported else "0.6" for c in self.ranking[::-1]],
        )
        ax.axvline(0, color="k", lw=0.8)
        ax.set_xlabel("holdout gap shrinkage [%]")
        ax.set_title(f"which: verdict {self.verdict['effect']}")
        ax = axes[1, 1]
        ov = self.holdout_overlay
        if ov:
            ax.plot(ov["time_s"], ov["measured"], color="0.5", lw=0.8, label="holdout data")
            ax.plot(ov["time_s"], ov["baseline"], color="C0", lw=1, label="baseline")
            if ov.get("after") is not None:
                ax.plot(
                    ov["time_s"],
                    ov["after"],
                    color="C3",
                    lw=1,
                    label=f"with {self.verdict['effect']}",
                )
            ax.set_ylabel(ov.get("label", "output"))
            ax.legend(loc="upper right", fontsize=8)
        ax.set_xlabel("time [s]")
        ax.set_title("how far: holdout before/after")
        fig.tight_layout()
        return control_plot(axes)
