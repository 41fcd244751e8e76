"""The report's diagnosis section: the synthetic flights and one sealed case (Figs. R5-R8)."""

from __future__ import annotations

from ..context import CASE_EFFECT, CASE_MAGNITUDE, CASE_SEED, BuildContext
from ..document import Report
from ..figures import localisation_figure, shrinkage_figure, styled
from .formatting import add_figure

__all__ = ["diagnosis_section"]


def _ranking_rows(diagnosis):
    """Rows of a ranking table: each candidate effect with its scores and parameters."""
    return [
        {
            "effect": c.effect,
            "ΔBIC": c.delta_bic,
            "shrink train [%]": c.shrink_train_pct,
            "shrink holdout [%]": c.shrink_holdout_pct,
            "supported": c.supported,
            "parameters": ", ".join(f"{k} = {v:.4g}" for k, v in c.parameters.items()),
        }
        for c in diagnosis.ranking
    ]


def diagnosis_section(rep: Report, ctx: BuildContext) -> dict:
    """The sim-to-real gap diagnosis of the synthetic flights and of one sealed case."""
    flights_dg, case, case_dg = ctx.diagnosis_flights, ctx.case, ctx.diagnosis_case
    train, holdout = ctx.train.name, None if ctx.holdout is None else ctx.holdout.name
    rep.section(
        "Sim-to-real gap diagnosis",
        "Where does the baseline model miss the data, which unmodelled effect causes it, and "
        "how much of the gap does adding it close? The baseline is re-identified on the "
        "training record; its residual is broken down by channel, time window, swing "
        "harmonic and swing phase/amplitude and tested against a noise null (block bootstrap "
        "of the residual itself); each candidate effect is fitted as an augmentation and "
        "judged by ΔBIC (effective sample size) and by how much it shrinks the gap on the "
        "holdout record, predicted in free run with the training parameters. The gap is the "
        "root-mean normalised squared output error (0 = perfect, 1 = no better than the mean)."
        + (
            " Fast build: only the candidates capsule_drag and sensor_bias, on the first "
            "150 s of the flights and a 100-s sealed case."
            if ctx.settings.fast
            else ""
        ),
    )
    if flights_dg is None:
        rep.subsection(
            f"The flight {train}",
            "No holdout flight was given (--holdout): the diagnosis judges each candidate by "
            f"how much it shrinks the gap on a holdout record, so {train} is not diagnosed. "
            "The method is shown on the sealed case below.",
        )
    else:
        _flights_subsection(rep, flights_dg, train, holdout, ctx.demo)
    _case_subsection(rep, case, case_dg)
    _verdicts_table(rep, flights_dg, train, holdout, ctx.demo, case, case_dg.verdict)
    return {
        "diagnosis": {
            "flights": None if flights_dg is None else flights_dg.to_dict(),
            "case": case_dg.to_dict(),
            "case_answer": [case.effect, case.magnitude],
        }
    }


def _flights_subsection(rep: Report, flights_dg, train: str, holdout: str, demo: bool):
    """The flights (the stand-ins' right answer is none): verdict, Figs. R5 and R6, ranking."""
    rep.subsection(
        f"The flights: {train} (train) against {holdout} (holdout)",
        "Both stand-ins come from the baseline model itself, so the right answer is none: "
        "nothing beyond noise is left to explain."
        if demo
        else "The answer is not known: the verdict is the diagnosis' finding on these records.",
    )
    v = flights_dg.verdict
    rep.paragraph(
        f"Verdict: {v['effect']} (confidence {v['confidence']}); holdout gap "
        f"{v['gap_before']:.4f}. " + " ".join(flights_dg.notes)
    )
    with styled():
        fig = localisation_figure(flights_dg, train)
    quiet = not flights_dg.localisation.get("significant")
    add_figure(
        rep,
        fig,
        "diagnosis_flights_localisation",
        f"Fig. R5. Localisation map of the baseline residual on {train}. "
        + (
            "No bar stands out against the noise null (black ticks, dashed limit): the "
            "residual is noise, spread evenly over time, harmonics and swing phase."
            if quiet
            else "Red bars stand out against the noise null (black ticks, dashed limit)."
        ),
    )
    rep.table(
        _ranking_rows(flights_dg),
        "diagnosis_flights_ranking",
        f"Candidates on {train} against {holdout}, best first ("
        + (
            "supported: " + ", ".join(c.effect for c in flights_dg.ranking if c.supported)
            if any(c.supported for c in flights_dg.ranking)
            else "none supported"
        )
        + ").",
        "{:.4g}",
    )
    with styled():
        fig = shrinkage_figure(flights_dg, f"{train} (train) vs {holdout} (holdout)")
    supported = [c.effect for c in flights_dg.ranking if c.supported]
    add_figure(
        rep,
        fig,
        "diagnosis_flights_shrinkage",
        "Fig. R6. Holdout shrinkage of each candidate (left) and the holdout gap per "
        "channel (right). "
        + (
            "No candidate has both ΔBIC support and enough shrinkage, so nothing is "
            "added and the gap stays."
            if not supported
            else f"Supported: {', '.join(supported)}."
        ),
    )


def _case_subsection(rep: Report, case, case_dg):
    """The sealed case with a known effect: verdict, Figs. R7 and R8, ranking."""
    rep.subsection(
        f"A sealed case with a known effect: {CASE_EFFECT}, magnitude {CASE_MAGNITUDE}",
        f"A check of the method independent of the flights above: "
        f"pendctl.gapbench.cases.make_case({CASE_EFFECT!r}, {CASE_MAGNITUDE}, seed={CASE_SEED}) "
        "makes a training and a holdout flight of one vehicle (Table 2 varied by up to ±10 %) "
        "with a drag force on the capsule that the baseline ignores (Sec. II); the truth-side "
        "form (quadratic drag) differs from the candidate the diagnosis fits (linear damping), "
        "so the diagnosis cannot just find its own echo. The diagnosis sees only the two "
        "records.",
    )
    cv = case_dg.verdict
    found = cv["effect"] == case.effect
    rep.paragraph(
        f"Verdict: {cv['effect']} (confidence {cv['confidence']}) — the hidden answer is "
        f"{case.effect}: {'found' if found else 'missed'}. Holdout gap {cv['gap_before']:.4f} → "
        f"{cv['gap_after']:.4f} ({cv['shrink_holdout_pct']:.1f} % shrinkage), ΔBIC "
        f"{cv['delta_bic']:.4g}."
    )
    _case_localisation_figure(rep, case_dg)
    rep.table(
        _ranking_rows(case_dg),
        "diagnosis_case_ranking",
        "Candidates on the sealed case, best first.",
        "{:.4g}",
    )
    with styled():
        fig = shrinkage_figure(case_dg, f"sealed case: {CASE_EFFECT}")
    add_figure(
        rep,
        fig,
        "diagnosis_case_shrinkage",
        f"Fig. R8. Before/after: {cv['effect']} shrinks the holdout gap by "
        f"{cv['shrink_holdout_pct']:.1f} % (left, green: supported candidates); per channel "
        f"(right) the gain is where the localisation pointed.",
    )


def _case_localisation_figure(rep: Report, case_dg):
    """Fig. R7, captioned with where the sealed case's residual is concentrated."""
    ch = case_dg.localisation.get("channels", {})
    top = max(ch, key=lambda k: ch[k]["share"]) if ch else "n/a"
    fr = case_dg.localisation.get("frequency", [])
    sig_h = [f"{f['harmonic']}f" for f in fr if f["significant"]]
    sig_t = any(w["significant"] for w in case_dg.localisation.get("time_windows", []))
    with styled():
        fig = localisation_figure(case_dg, "sealed case (training flight)")
    add_figure(
        rep,
        fig,
        "diagnosis_case_localisation",
        f"Fig. R7. Localisation map of the baseline residual on the sealed case's training "
        f"flight. The residual is concentrated in {top} and at the "
        f"{', '.join(sig_h) or 'no'} harmonic(s) of the swing, and in particular swing-phase "
        f"sectors (red: significant), the signature of a force that acts with the swing "
        f"(capsule drag opposes the capsule's lateral velocity), not of noise"
        + (
            ", and in some time windows."
            if sig_t
            else " or of a start-up transient (no time window stands out)."
        ),
    )


def _verdicts_table(rep: Report, flights_dg, train, holdout, demo, case, cv: dict):
    """Both verdicts (the flights', the sealed case ``cv``) against the known answers."""
    verdicts = []
    if flights_dg is not None:
        v = flights_dg.verdict
        verdicts.append(
            {
                "run": f"{train} vs {holdout}",
                "answer": "none" if demo else "unknown",
                "verdict": v["effect"],
                "confidence": v["confidence"],
                "gap before": v["gap_before"],
                "gap after": v["gap_after"],
                "shrink holdout [%]": v["shrink_holdout_pct"],
            }
        )
    verdicts.append(
        {
            "run": f"sealed case {CASE_EFFECT} {CASE_MAGNITUDE} (seed {CASE_SEED})",
            "answer": case.effect,
            "verdict": cv["effect"],
            "confidence": cv["confidence"],
            "gap before": cv["gap_before"],
            "gap after": cv["gap_after"],
            "shrink holdout [%]": cv["shrink_holdout_pct"],
        }
    )
    rep.table(
        verdicts, "diagnosis_verdicts", "Diagnosis verdicts against the known answers.", "{:.4g}"
    )
