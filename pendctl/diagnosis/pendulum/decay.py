"""The decay envelope of free-decay records: loss per cycle and log-decrement by amplitude,
the exponent p of ``loss = a A^p`` and the decay law it indicates, against the exponents
of pure viscous, Coulomb and quadratic damping on the nonlinear pendulum."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.special import ellipk

from ...core.arguments import renamed_arguments
from ...core.jsonsafe import to_json
from ...core.plotting import control_plot, panel_axes
from ...flightdata import FlightData
from .candidates import AMPLITUDE_BANDS_RAD, REGIME_PERIOD_RATIOS
from .dynamics import loss_per_cycle_from_rest, period_law
from .records import _equilibrium, _name, join_consecutive, turning_points

__all__ = ["classify_decay", "DecayEnvelope", "decay_envelope"]


def _cycles(tp_t, tp_x, equilibrium):
    """Cycle table from turning points: A_k -> A_(k+2) on the same side."""
    A = np.abs(tp_x - equilibrium)
    if A.size < 3:
        return {k: np.empty(0) for k in ("time_s", "amplitude_rad", "loss_rad", "log_dec", "T")}
    a0, a2 = A[:-2], A[2:]
    with np.errstate(invalid="ignore", divide="ignore"):
        logdec = np.log(a0 / a2)
    return {
        "time_s": tp_t[:-2],
        "amplitude_rad": 0.5 * (a0 + a2),
        "loss_rad": a0 - a2,
        "log_dec": logdec,
        "T": tp_t[2:] - tp_t[:-2],
    }


def _concat_cycles(parts):
    keys = ("time_s", "amplitude_rad", "loss_rad", "log_dec", "T")
    return {k: np.concatenate([p[k] for p in parts]) if parts else np.empty(0) for k in keys}


def _power_fit(A, loss):
    """Slope p and its OLS standard error of ln(loss) on ln(A) (positive losses only)."""
    ok = np.isfinite(A) & np.isfinite(loss) & (loss > 0) & (A > 0)
    n = int(np.sum(ok))
    if n < 4 or np.max(A[ok]) / np.min(A[ok]) < 1.1:
        return math.nan, math.nan, n
    x, y = np.log(A[ok]), np.log(loss[ok])
    X = np.column_stack([np.ones(n), x])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    r = y - X @ coef
    s2 = float(r @ r) / (n - 2)
    cov = s2 * np.linalg.inv(X.T @ X)
    return float(coef[1]), float(math.sqrt(cov[1, 1])), n


def _reference_exponents(A, omega0):
    """Exponents p that pure viscous, Coulomb and quadratic damping show at amplitudes A."""
    A = np.asarray(A, dtype=float)
    A = A[np.isfinite(A) & (A > 0)]
    if A.size < 4 or np.max(A) / np.min(A) < 1.1:
        return {"viscous": math.nan, "coulomb": math.nan, "quadratic": math.nan}
    grid = np.geomspace(np.min(A), np.max(A), 9)
    # Small coefficients: a loss of about 0.5 % of the amplitude per cycle keeps the
    # loss linear in the coefficient, so the exponent is that of the law alone.
    laws = {
        "viscous": {"c_per_s": 0.001 * omega0},
        "coulomb": {"mu_rad_s2": 0.0012 * omega0**2 * grid[0]},
        "quadratic": {"q_per_rad": 0.002 / grid[-1]},
    }
    out = {}
    for name, extra in laws.items():
        loss, _, _ = loss_per_cycle_from_rest(grid, {"omega0_rad_s": omega0, **extra})
        out[name] = _power_fit(grid, loss)[0]
    return out


def classify_decay(p: float, reference: dict) -> str | None:
    """Name the decay law an exponent indicates, against the pure-law exponents.

    The reference exponents order the laws (Coulomb < viscous < quadratic). ``p`` within
    a quarter of the spacing of a reference is that law; beyond the Coulomb or quadratic
    reference it is ``coulomb-like`` or ``quadratic-like``; in between it is a mix of the
    two neighbours.

    Examples
    --------
    >>> classify_decay(0.05, {"coulomb": 0.1, "viscous": 1.05, "quadratic": 2.05})
    'coulomb-like'
    >>> classify_decay(0.6, {"coulomb": 0.14, "viscous": 1.10, "quadratic": 2.06})
    'mixed viscous+coulomb'
    """
    pc, pv, pq = (reference.get(k, math.nan) for k in ("coulomb", "viscous", "quadratic"))
    if not all(math.isfinite(x) for x in (p, pc, pv, pq)):
        return None
    low, high = 0.25 * (pv - pc), 0.25 * (pq - pv)
    if p <= pc + low:
        return "coulomb-like"
    if p >= pq - high:
        return "quadratic-like"
    if abs(p - pv) <= (low if p < pv else high):
        return "viscous"
    return "mixed viscous+coulomb" if p < pv else "mixed viscous+quadratic"


def _regime_edges(omega0):
    """Amplitudes where the period exceeds T0 by the REGIME_PERIOD_RATIOS."""
    A = np.linspace(0.01, 3.0, 3000)
    ratio = 2.0 * ellipk(np.sin(A / 2.0) ** 2) / math.pi
    return tuple(float(np.interp(r, ratio, A)) for r in REGIME_PERIOD_RATIOS)


@dataclass(repr=False)
class DecayEnvelope:
    """Decay of the swing amplitude, measured from turning points, against a model.

    Attributes
    ----------
    equilibrium_rad : float
        Centre of the swing: median of the decay-corrected midpoints of successive
        turning points (amplitudes are measured from it).
    omega0_rad_s, period_law_rms_s : float
        omega0 of the rigid-pendulum period law fitted to the cycle periods, and the rms
        period residual.
    cycles : dict of ndarray
        Per cycle (turning point k to k + 2): ``time_s``, ``amplitude_rad`` (mean of the
        two), ``loss_rad``, ``log_decrement``, ``period_s``, ``record``.
    bands : list of dict
        Per amplitude band: cycles, mean amplitude, period, loss per cycle (mean, sd),
        log-decrement, and the model's loss and log-decrement for one cycle from rest at
        the band's mean amplitude.
    pieces : list of dict
        Per record: amplitude first -> last, exponent p (+- se) of loss = a A^p, the
        pure-law reference exponents and the indicated law; the model's p from its own
        turning points when given.
    regimes : dict
        ``small``, ``middle``, ``large`` (by period lengthening, REGIME_PERIOD_RATIOS):
        amplitude range, p, se, references and law.
    overall : dict
        The same over all cycles.
    model_parameters : dict
        The model compared with (empty when none).
    """

    equilibrium_rad: float
    omega0_rad_s: float
    period_law_rms_s: float
    cycles: dict
    bands: list
    pieces: list
    regimes: dict
    overall: dict
    model_parameters: dict = field(default_factory=dict)
    model_cycles: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready content (NaN as None)."""
        return to_json(
            {
                "equilibrium_rad": self.equilibrium_rad,
                "omega0_rad_s": self.omega0_rad_s,
                "period_law_rms_s": self.period_law_rms_s,
                "n_cycles": int(self.cycles["amplitude_rad"].size),
                "bands": self.bands,
                "pieces": self.pieces,
                "regimes": self.regimes,
                "overall": self.overall,
                "model_parameters": self.model_parameters,
            },
            nonfinite="null",
        )

    def __repr__(self):
        laws = ", ".join(f"{k}: {v.get('law')}" for k, v in self.regimes.items())
        return (
            f"DecayEnvelope({self.cycles['amplitude_rad'].size} cycles, "
            f"omega0 {self.omega0_rad_s:.5f} rad/s, overall p {self.overall.get('p', math.nan):.2f}"
            f" ({self.overall.get('law')}); {laws})"
        )

    @renamed_arguments(axes="ax")
    def to_pandas(self):
        """The cycles table: time, amplitude, loss, log-decrement, period, record."""
        import pandas as pd

        return pd.DataFrame({k: np.asarray(v) for k, v in self.cycles.items()})

    def plot(self, ax=None):
        """Loss per cycle and log-decrement against amplitude, data and model.

        ``ax``: the two panels (a new figure if None). Returns a :class:`control.ControlPlot`
        with ``axes`` of shape (1, 2).
        """
        grid = panel_axes(ax, (1, 2), figsize=(10, 4))
        axes = grid[0]
        c = self.cycles
        mc = self.model_cycles
        ax = axes[0]
        ax.loglog(c["amplitude_rad"], c["loss_rad"], ".", color="0.4", label="data cycles")
        if mc:
            ax.loglog(mc["amplitude_rad"], mc["loss_rad"], ".", color="C0", ms=3,
                      label="model cycles")  # fmt: skip
        bands = [b for b in self.bands if b["cycles"]]
        if bands and self.model_parameters:
            ax.loglog([b["mean_amplitude_rad"] for b in bands],
                      [b["model_loss_per_cycle_rad"] for b in bands], "s-", color="C3",
                      mfc="none", label="model, one cycle from rest")  # fmt: skip
        ax.set_xlabel("amplitude A [rad]")
        ax.set_ylabel("loss per cycle [rad]")
        ax.legend(fontsize=8)
        ax = axes[1]
        ax.semilogx(c["amplitude_rad"], c["log_decrement"], ".", color="0.4", label="data")
        if bands and self.model_parameters:
            ax.semilogx([b["mean_amplitude_rad"] for b in bands],
                        [b["model_log_decrement"] for b in bands], "s-", color="C3",
                        mfc="none", label="model")  # fmt: skip
        ax.set_xlabel("amplitude A [rad]")
        ax.set_ylabel("log-decrement per cycle [-]")
        ax.legend(fontsize=8)
        from matplotlib.ticker import NullFormatter, ScalarFormatter

        for ax in axes:  # plain numbers on the log axes
            ax.xaxis.set_major_formatter(ScalarFormatter())
            ax.xaxis.set_minor_formatter(NullFormatter())
        axes[0].yaxis.set_major_formatter(ScalarFormatter())
        axes[0].yaxis.set_minor_formatter(NullFormatter())
        return control_plot(grid)


def _law_summary(A, loss, omega0, lo=None, hi=None):
    p, se, n = _power_fit(A, loss)
    ref = _reference_exponents(A, omega0) if math.isfinite(p) else {}
    out = {"cycles": n, "p": p, "p_stderr": se, "p_reference": ref}
    out["law"] = classify_decay(p, ref) if ref else None
    if lo is not None:
        out["amplitude_range_rad"] = [lo, hi]
    return out


def decay_envelope(
    records: Sequence[FlightData],
    model: dict | None = None,
    *,
    model_theta: Sequence | None = None,
    amplitude_bands_rad=AMPLITUDE_BANDS_RAD,
    coulomb_eps_rad_s: float | None = None,
) -> DecayEnvelope:
    """Loss per cycle, log-decrement and decay law of free-decay records.

    Parameters
    ----------
    records : sequence of FlightData
        Free-decay records; consecutive pieces are joined (:func:`join_consecutive`) so
        cycles spanning a cut count.
    model : dict, optional
        Model parameters (``omega0_rad_s``, ``c_per_s``, ...) to compare with: its loss
        and log-decrement for one cycle from rest at each band's mean amplitude.
    model_theta : sequence of ndarray, optional
        The model's simulated theta on each record's grid (same order as ``records``),
        for the model's own exponents per piece.
    amplitude_bands_rad : sequence of (lo, hi)
        Bands of the band table (a cycle belongs to the band of its mean amplitude).
    coulomb_eps_rad_s : float, optional
        Coulomb smoothing of ``model`` (see
        :class:`~pendctl.diagnosis.pendulum.PendulumFamily`).

    Returns
    -------
    DecayEnvelope
    """
    records = list(records)
    joined = join_consecutive(records)
    tps = [turning_points(r.time_s, r.theta_rad) for r in joined]
    eq = _equilibrium([x for _, x in tps])
    parts = [_cycles(t, x, eq) for t, x in tps]
    cyc = _concat_cycles(parts)
    A, loss, T = cyc["amplitude_rad"], cyc["loss_rad"], cyc["T"]
    omega0, rms = period_law(A, T)
    if not math.isfinite(omega0) and model:
        omega0 = float(model["omega0_rad_s"])
    # Which input record each cycle starts in.
    rec_of = np.full(A.size, -1)
    for i, r in enumerate(records):
        inside = (cyc["time_s"] >= r.time_s[0]) & (cyc["time_s"] <= r.time_s[-1])
        rec_of[inside] = i
    bands = _band_table(cyc, amplitude_bands_rad, model, coulomb_eps_rad_s)
    pieces, model_parts = _piece_table(records, rec_of, cyc, eq, omega0, model_theta)
    regimes = _regime_table(A, loss, omega0)
    overall = _law_summary(A, loss, omega0) if math.isfinite(omega0) else {}
    cycles = {
        "time_s": cyc["time_s"],
        "amplitude_rad": A,
        "loss_rad": loss,
        "log_decrement": cyc["log_dec"],
        "period_s": T,
        "record": rec_of,
    }
    model_cycles = {}
    if model_parts:
        mc = _concat_cycles(model_parts)
        model_cycles = {"amplitude_rad": mc["amplitude_rad"], "loss_rad": mc["loss_rad"]}
    return DecayEnvelope(
        equilibrium_rad=eq,
        omega0_rad_s=omega0,
        period_law_rms_s=rms,
        cycles=cycles,
        bands=bands,
        pieces=pieces,
        regimes=regimes,
        overall=overall,
        model_parameters=dict(model or {}),
        model_cycles=model_cycles,
    )


def _band_table(cyc, amplitude_bands_rad, model, coulomb_eps_rad_s) -> list:
    """Per amplitude band: cycles, mean amplitude, period, loss and log-decrement, and the
    model's for one cycle from rest at the band's mean amplitude."""
    A, loss, T = cyc["amplitude_rad"], cyc["loss_rad"], cyc["T"]
    bands = []
    for lo, hi in amplitude_bands_rad:
        m = (A >= lo) & (A < hi)
        entry = {"band_rad": [lo, hi], "cycles": int(np.sum(m))}
        if np.any(m):
            entry.update(
                mean_amplitude_rad=float(np.mean(A[m])),
                period_s=float(np.mean(T[m])),
                loss_per_cycle_rad=float(np.mean(loss[m])),
                loss_sd_rad=float(np.std(loss[m], ddof=1)) if np.sum(m) > 1 else math.nan,
                log_decrement=float(np.mean(cyc["log_dec"][m])),
            )
            if model:
                ml, md, _ = loss_per_cycle_from_rest(
                    [entry["mean_amplitude_rad"]], model, coulomb_eps_rad_s=coulomb_eps_rad_s
                )
                entry["model_loss_per_cycle_rad"] = float(ml[0])
                entry["model_log_decrement"] = float(md[0])
        bands.append(entry)
    return bands


def _piece_table(records, rec_of, cyc, eq, omega0, model_theta):
    """Per record: amplitudes, decay law and, with ``model_theta``, the model's own law;
    returns the table and the model's cycle tables."""
    A, loss = cyc["amplitude_rad"], cyc["loss_rad"]
    names = [_name(r) for r in records]
    model_parts = []
    pieces = []
    for i, r in enumerate(records):
        m = rec_of == i
        tp_t, tp_x = turning_points(r.time_s, r.theta_rad)
        entry = {"record": names[i]}
        if tp_x.size:
            amps = np.abs(tp_x - eq)
            entry.update(amplitude_first_rad=float(amps[0]), amplitude_last_rad=float(amps[-1]))
        entry.update(_law_summary(A[m], loss[m], omega0))
        if np.any(m):
            entry["loss_per_cycle_rad"] = float(np.mean(loss[m]))
            entry["log_decrement"] = float(np.mean(cyc["log_dec"][m]))
        if model_theta is not None:
            mt, mx = turning_points(r.time_s, model_theta[i])
            mc = _cycles(mt, mx, _equilibrium([mx]))
            model_parts.append(mc)
            mp, mse, _ = _power_fit(mc["amplitude_rad"], mc["loss_rad"])
            entry["model_p"] = mp
            entry["model_p_stderr"] = mse
            entry["model_law"] = classify_decay(mp, entry.get("p_reference", {}))
            entry["model_loss_per_cycle_rad"] = (
                float(np.mean(mc["loss_rad"])) if mc["loss_rad"].size else math.nan
            )
        pieces.append(entry)
    return pieces, model_parts


def _regime_table(A, loss, omega0) -> dict:
    """Decay law by amplitude regime (period lengthening, REGIME_PERIOD_RATIOS)."""
    regimes = {}
    if math.isfinite(omega0):
        small, large = _regime_edges(omega0)
        for key, lo, hi in (("small", 0.0, small), ("middle", small, large), ("large", large, 4.0)):
            m = (A >= lo) & (A < hi)
            if np.sum(m) >= 4:
                regimes[key] = _law_summary(A[m], loss[m], omega0, lo, hi)
    return regimes
