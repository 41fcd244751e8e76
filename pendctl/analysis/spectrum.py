"""Discrete Fourier transform of a swing-angle history and its harmonics (Fig. 15).

The record after the transient is detrended (mean removed), Hann-windowed and zero-padded,
and the one-sided amplitude spectrum is scaled so that a sinusoid of amplitude A shows a
peak of height A (division by the window sum). Peaks are refined by parabolic
interpolation of the log-amplitude over the three bins around the maximum (exact for a
Gaussian peak; with a Hann window and 8x zero padding the frequency bias is a small fraction
of a padded bin). The fundamental is the global maximum; the second and third harmonics
are the maxima within +/- 25% of the fundamental around 2 f and 3 f, when they stand out
as peaks (``second_detected``, ``third_detected``).

A limit cycle with the odd symmetry theta(t + T/2) = -theta(t) -- both models have it in
still air -- holds odd harmonics only: there is then no second-harmonic peak, only the
window's leakage, and the result reports ``second_detected = False``, the nominal 2 f and the
(tiny) spectrum value there.

Examples
--------
>>> import numpy as np
>>> t = np.arange(0.0, 900.0, 0.1)
>>> sp = theta_spectrum(t, 0.3 * np.sin(2 * np.pi * 0.07 * t) + 0.01 * np.sin(2 * np.pi * 0.21 * t))
>>> round(sp.fundamental_hz, 5), round(sp.third_hz, 5), round(sp.third_amplitude_rad, 4)
(0.07, 0.21, 0.01)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.plotting import control_plot, panel_axes
from ..core.validation import require_finite_array

__all__ = ["ThetaSpectrum", "theta_spectrum"]


@dataclass
class ThetaSpectrum:
    """Amplitude spectrum of theta and its first three harmonics.

    Attributes
    ----------
    f_hz : ndarray
        Frequency grid (zero-padded), Hz.
    amplitude : ndarray
        One-sided amplitude spectrum, rad (a sinusoid of amplitude A peaks at A).
    fundamental_hz, second_hz, third_hz : float
        Interpolated peak frequencies.
    fundamental_amplitude_rad, second_amplitude_rad, third_amplitude_rad : float
        Interpolated peak amplitudes.
    second_detected, third_detected : bool
        Whether a peak stands out near 2 f and 3 f (its maximum in the central 70% of the
        +/- ``search_width`` window, 3 times above the outer bands). When not, the frequency
        is the nominal k f and the amplitude the spectrum's value there (leakage level, an
        upper bound of the harmonic).
    t_start_s, duration_s : float
        The analysed window.
    resolution_hz : float
        Bin width of the unpadded record, 1 / duration.
    """

    f_hz: np.ndarray = field(repr=False)
    amplitude: np.ndarray = field(repr=False)
    fundamental_hz: float
    second_hz: float
    third_hz: float
    fundamental_amplitude_rad: float
    second_amplitude_rad: float
    third_amplitude_rad: float
    second_detected: bool
    third_detected: bool
    t_start_s: float
    duration_s: float
    resolution_hz: float

    @property
    def harmonic_ratios(self) -> tuple[float, float]:
        """(second, third) harmonic amplitude over the fundamental's."""
        a1 = self.fundamental_amplitude_rad
        return self.second_amplitude_rad / a1, self.third_amplitude_rad / a1

    def to_dict(self) -> dict:
        """The ``harmonics`` block of ``pendctl analyze`` (plus amplitudes)."""
        keys = ("fundamental_hz", "second_hz", "third_hz", "fundamental_amplitude_rad",
                "second_amplitude_rad", "third_amplitude_rad", "t_start_s", "duration_s",
                "resolution_hz")  # fmt: skip
        out = {k: float(getattr(self, k)) for k in keys}
        out["second_detected"] = bool(self.second_detected)
        out["third_detected"] = bool(self.third_detected)
        return out

    def to_pandas(self):
        """The amplitude spectrum: frequency (Hz) and |DFT| amplitude of theta (rad)."""
        import pandas as pd

        return pd.DataFrame({"f_hz": self.f_hz, "amplitude_rad": self.amplitude})

    def plot(self, ax=None, f_max_hz=None):
        """Amplitude spectrum (log scale), the three harmonics marked; a control.ControlPlot."""
        (ax,) = panel_axes(ax, figsize=(7, 4)).flat
        f_max_hz = 4.0 * self.fundamental_hz if f_max_hz is None else f_max_hz
        keep = self.f_hz <= f_max_hz
        floor = max(self.amplitude[keep].max() * 1e-9, 1e-300)
        ax.semilogy(self.f_hz[keep], np.maximum(self.amplitude[keep], floor), lw=1.0,
                    label="|DFT| (Hann, zero-padded)")  # fmt: skip
        marks = (
            ("fundamental", self.fundamental_hz, self.fundamental_amplitude_rad, True, "C3"),
            ("2nd harmonic", self.second_hz, self.second_amplitude_rad, self.second_detected, "C2"),
            ("3rd harmonic", self.third_hz, self.third_amplitude_rad, self.third_detected, "C1"),
        )
        for label, f, a, found, color in marks:
            note = "" if found else " (no peak: leakage level)"
            ax.plot([f], [max(a, floor)], "o", color=color, mfc=color if found else "none",
                    label=f"{label}: {f:.5f} Hz, {a:.3g} rad{note}")  # fmt: skip
        ax.set_ylim(top=self.amplitude[keep].max() * 3e3)  # headroom for the legend
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("theta amplitude [rad]")
        ax.set_title("discrete Fourier transform of theta")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
        return control_plot(ax)

    def __repr__(self):
        return (
            f"ThetaSpectrum(fundamental_hz={self.fundamental_hz:.6g}, "
            f"second_hz={self.second_hz:.6g}, third_hz={self.third_hz:.6g}, "
            f"amplitudes_rad=({self.fundamental_amplitude_rad:.4g}, "
            f"{self.second_amplitude_rad:.3g}, {self.third_amplitude_rad:.3g}))"
        )


def _refine_peak(f_hz, amplitude, k):
    """Parabolic interpolation of log-amplitude at bin k; returns (f, amplitude)."""
    if k <= 0 or k >= amplitude.size - 1:
        return float(f_hz[k]), float(amplitude[k])
    tiny = np.finfo(float).tiny
    a, b, c = np.log(np.maximum(amplitude[k - 1 : k + 2], tiny))
    denom = a - 2.0 * b + c
    delta = 0.0 if denom == 0.0 else 0.5 * (a - c) / denom
    delta = float(np.clip(delta, -0.5, 0.5))
    df = f_hz[1] - f_hz[0]
    return float(f_hz[k] + delta * df), float(np.exp(b - 0.25 * (a - c) * delta))


def _harmonic(f_hz, amplitude, f_nominal, half_width):
    """Peak near a harmonic: (f, amplitude, detected).

    A harmonic is detected when the window's maximum lies in its central 70% and stands a
    factor 3 above everything in the two outer bands (15% each): the window's leakage
    from a neighbouring peak has side lobes, but its envelope falls monotonically across
    the window, so its maximum sits in an outer band. Without a peak, the frequency is the
    nominal k f1 and the amplitude the spectrum there.
    """
    sel = np.flatnonzero((f_hz >= f_nominal - half_width) & (f_hz <= f_nominal + half_width))
    if sel.size < 7:
        raise ValueError("time_s: record too short to resolve the harmonics")
    band = max(1, int(0.15 * sel.size))
    core = sel[band:-band]
    k = int(core[np.argmax(amplitude[core])])
    outer = max(amplitude[sel[:band]].max(), amplitude[sel[-band:]].max())
    if amplitude[k] > 3.0 * outer:
        return (*_refine_peak(f_hz, amplitude, k), True)
    return float(f_nominal), float(np.interp(f_nominal, f_hz, amplitude)), False


def theta_spectrum(time_s, theta_rad, t_start_s: float | None = None, zero_pad: int = 8,
                   search_width: float = 0.25) -> ThetaSpectrum:  # fmt: skip
    """Hann-windowed, zero-padded DFT of theta with the first three harmonics.

    Parameters
    ----------
    time_s, theta_rad : array_like
        Uniformly sampled history.
    t_start_s : float, optional
        Start of the analysed window (drop the transient). Default: a third of the record.
    zero_pad : int
        FFT length as a multiple of the record length (rounded up to a power of two).
    search_width : float
        Half-width of the harmonic search windows, as a fraction of the fundamental.

    Returns
    -------
    ThetaSpectrum
    """
    t = np.asarray(time_s, dtype=float)
    y = np.asarray(theta_rad, dtype=float)
    if t.ndim != 1 or y.shape != t.shape:
        raise ValueError("theta_rad: must be a 1-D array of the same length as time_s")
    if t.size < 16:
        raise ValueError(f"time_s: need at least 16 samples, got {t.size}")
    require_finite_array("time_s", t)
    require_finite_array("theta_rad", y)
    dt = np.diff(t)
    if np.any(dt <= 0) or np.ptp(dt) > 1e-6 * dt.mean():
        raise ValueError("time_s: must be uniformly spaced and increasing")
    if not zero_pad >= 1:
        raise ValueError(f"zero_pad: must be >= 1, got {zero_pad!r}")
    if not 0.0 < search_width < 0.5:
        raise ValueError(f"search_width: must be in (0, 0.5), got {search_width!r}")
    t_start_s = t[0] + (t[-1] - t[0]) / 3.0 if t_start_s is None else float(t_start_s)
    keep = t >= t_start_s
    if keep.sum() < 16:
        raise ValueError(f"t_start_s: leaves fewer than 16 samples ({t_start_s!r})")
    seg = y[keep] - y[keep].mean()
    n = seg.size
    step = float(dt.mean())
    window = np.hanning(n)
    nfft = 1 << int(np.ceil(np.log2(zero_pad * n)))
    spec = np.fft.rfft(seg * window, nfft)
    f_hz = np.fft.rfftfreq(nfft, step)
    amplitude = 2.0 * np.abs(spec) / window.sum()
    # The fundamental: the global maximum away from DC (the window's main lobe is 2/T wide).
    resolution = 1.0 / (n * step)
    above_dc = f_hz > 2.0 * resolution
    k1 = int(np.flatnonzero(above_dc)[np.argmax(amplitude[above_dc])])
    f1, a1 = _refine_peak(f_hz, amplitude, k1)
    w = search_width * f1
    f2, a2, found2 = _harmonic(f_hz, amplitude, 2 * f1, w)
    f3, a3, found3 = _harmonic(f_hz, amplitude, 3 * f1, w)
    return ThetaSpectrum(
        f_hz=f_hz,
        amplitude=amplitude,
        fundamental_hz=f1,
        second_hz=f2,
        third_hz=f3,
        fundamental_amplitude_rad=a1,
        second_amplitude_rad=a2,
        third_amplitude_rad=a3,
        second_detected=found2,
        third_detected=found3,
        t_start_s=float(t[keep][0]),
        duration_s=float(n * step),
        resolution_hz=resolution,
    )
