"""False-alarm rate of the spectral-line test on records without any effect.

A record without an unmodelled effect, scored by a model that is exactly right, leaves
the measurement noise as its residual. This study draws such residuals for the three
channels of a parachute record (theta, V_n3,air, V_lat,air) over the range a real flight
may have: white noise or Gauss-Markov (first-order) noise of correlation time 0.2-3 s
plus a white floor, record lengths 120-900 s, sampling 10-50 Hz, the swing frequency of
either vehicle preset (the lower edge of the searched band). The noise here is generated
by this script, not by pendctl's truth simulator. For each record it runs
``pendctl.diagnosis.evidence.spectral_lines`` and counts a false alarm when the line test
rejects at the family-wise level alpha (``p_value < alpha``), and when the full rule
flags a line (the test plus a share of more than 10 % of the channel's power). For
comparison it runs the neighbour-median ratio test that the line test replaced.

Run:  python scripts/false_alarm_study.py [--records 600] [--seed 1]
"""

from __future__ import annotations

import argparse
import itertools
import math
import time

import numpy as np
from scipy.signal import lfilter
from scipy.stats import beta

from pendctl.core.oscillation import dominant_frequency_fft
from pendctl.diagnosis.evidence import spectral_lines
from pendctl.gapbench.truth import simulate_truth
from pendctl.params import preset

NOISES = ("white", "GM 0.2 s", "GM 0.5 s", "GM 1 s", "GM 3 s")
LENGTHS_S = (120.0, 300.0, 900.0)
RATES_HZ = (10.0, 20.0, 50.0)
PRESETS = ("cdt311", "three_chute")
ALPHAS = (0.01, 0.05)


def swing_frequency(name: str) -> float:
    run = simulate_truth(preset(name), None, duration_s=200.0, dt_s=0.1, seed=0)
    return float(dominant_frequency_fft(run.time_s, run.theta_rad, zero_pad=8))


def noise(rng, kind: str, n: int, dt: float) -> np.ndarray:
    """Three channels of noise, each with its own random mix of white and coloured parts."""
    white = rng.standard_normal((n, 3))
    if kind == "white":
        return white
    tau = float(kind.split()[1])
    phi = math.exp(-dt / tau)
    # Exact discretisation of a first-order Gauss-Markov process, started stationary.
    e = rng.standard_normal((n, 3)) * math.sqrt(1.0 - phi**2)
    e[0] /= math.sqrt(1.0 - phi**2)
    colored = lfilter([1.0], [1.0, -phi], e, axis=0)
    floor = rng.uniform(0.05, 0.5, 3)  # white floor relative to the coloured part
    return colored + floor * white


def previous_ratio_test(v, dt, f0, alpha, min_share=0.1):
    """The neighbour-median periodogram ratio test the multitaper F-test replaced."""
    n = v.shape[0]
    freqs = np.fft.rfftfreq(n, dt)
    df = freqs[1] - freqs[0]
    spec = np.abs(np.fft.rfft((v - v.mean(axis=0)) * np.hanning(n)[:, None], axis=0)) ** 2
    half = max(int(round(0.5 * f0 / df)), 8)
    lo = max(int(round(0.5 * f0 / df)), half + 3)
    idx = np.arange(lo, freqs.size - half - 3)
    threshold = math.log(idx.size * v.shape[1] / alpha)
    rejected = flagged = False
    for k in range(v.shape[1]):
        p = spec[:, k]
        # A running median of the neighbours, the line's own bins left out (as before).
        best, best_i = -np.inf, lo
        for i in idx:
            neigh = np.concatenate([p[i - half : i - 2], p[i + 3 : i + half + 1]])
            r = p[i] * math.log(2.0) / max(np.median(neigh), 1e-300)
            if r > best:
                best, best_i = r, i
        share = np.sum(p[best_i - 2 : best_i + 3]) / max(np.sum(p[1:]), 1e-300)
        rejected |= best > threshold
        flagged |= best > threshold and share > min_share
    return rejected, flagged


def interval(k: int, n: int) -> str:
    """Clopper-Pearson 95 % interval of a rate k / n, in %."""
    lo = 0.0 if k == 0 else beta.ppf(0.025, k, n - k + 1)
    hi = 1.0 if k == n else beta.ppf(0.975, k + 1, n - k)
    return f"{100 * lo:.1f}-{100 * hi:.1f}"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--records", type=int, default=600)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--previous", action="store_true", help="also run the previous test")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    f0 = {name: swing_frequency(name) for name in PRESETS}
    cells = list(itertools.product(NOISES, LENGTHS_S, RATES_HZ, PRESETS))
    counts = {}  # (noise, length) -> [n, rejections per alpha..., flagged per alpha...]
    prev = {}
    t0 = time.perf_counter()
    for i in range(args.records):
        kind, length, rate, name = cells[i % len(cells)]
        dt = 1.0 / rate
        n = int(round(length * rate))
        v = noise(rng, kind, n, dt)
        v /= v.std(axis=0)
        row = counts.setdefault((kind, length), [0] + [0] * (2 * len(ALPHAS)))
        row[0] += 1
        for a, alpha in enumerate(ALPHAS):
            lines = spectral_lines(v, dt, f0[name], ("theta", "v_down", "v_lat"), alpha)
            row[1 + a] += any(ln["p_value"] < alpha for ln in lines)
            row[1 + len(ALPHAS) + a] += any(ln["significant"] for ln in lines)
        if args.previous and length <= 300.0 and rate <= 20.0:
            pr = prev.setdefault(kind, [0, 0, 0])
            r, f = previous_ratio_test(v, dt, f0[name], 0.01)
            pr[0] += 1
            pr[1] += r
            pr[2] += f
    seconds = time.perf_counter() - t0

    print(f"Spectral-line test on {args.records} records without effect "
          f"(swing frequency {f0['cdt311']:.4f} Hz cdt311, {f0['three_chute']:.4f} Hz three_chute; "
          f"{seconds:.0f} s)\n")  # fmt: skip
    head = "| noise | length (s) | records |"
    for alpha in ALPHAS:
        head += f" test rejects @ {alpha:g} |"
    for alpha in ALPHAS:
        head += f" line flagged @ {alpha:g} |"
    print(head)
    print("|" + "---|" * (3 + 2 * len(ALPHAS)))
    totals = [0] * (1 + 2 * len(ALPHAS))
    for kind in NOISES:
        for length in LENGTHS_S:
            row = counts.get((kind, length))
            if not row:
                continue
            totals = [a + b for a, b in zip(totals, row, strict=True)]
            cells_txt = " | ".join(f"{100 * c / row[0]:.1f} %" for c in row[1:])
            print(f"| {kind} | {length:.0f} | {row[0]} | {cells_txt} |")
    n = totals[0]
    cells_txt = " | ".join(f"{100 * c / n:.1f} % ({interval(c, n)})" for c in totals[1:])
    print(f"| all | 120-900 | {n} | {cells_txt} |")
    if prev:
        print("\nPrevious neighbour-median ratio test (records of 120-300 s at 10-20 Hz), "
              "alpha 0.01:\n")  # fmt: skip
        print("| noise | records | rejects | flagged |\n|---|---|---|---|")
        for kind in NOISES:
            if kind in prev:
                m, r, f = prev[kind]
                print(f"| {kind} | {m} | {100 * r / m:.1f} % | {100 * f / m:.1f} % |")


if __name__ == "__main__":
    main()
