"""Pairs of candidates: which to fit jointly, when a pair earns its second member, and
how the verdict names a pair or a set the records cannot separate.

The engine (:mod:`pendctl.diagnosis.engine`, module notes "Pairs") fits the pairs these
rules choose through its usual candidate fit; the evidence that separates two candidates
is :mod:`pendctl.diagnosis.evidence.discrimination`.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from .evidence import delta_bic, partner_score

__all__ = ["pairs_to_try", "mark_pair", "pair_verdict", "indistinguishable"]


def pairs_to_try(engine, ranking, train, base, bar) -> list:
    """The pairs ``a+b`` worth a joint fit (engine notes, "Pairs"), not yet tried.

    With no supported candidate: pairs with at least one member backed by the training
    data alone, best summed Delta BIC first, at most ``max_pairs``. With a supported
    best single candidate: that candidate with the others whose output change takes up
    part of its training residual (:func:`~.evidence.discrimination.partner_score`
    above ``bic_threshold``), or, when its residual still shows significant structure
    in the localisation (with its line test) although no other scores that high, with
    the best-scoring ones; at most ``max_partners``.
    """
    singles = {c.effect: c for c in ranking if "+" not in c.effect}
    tried = {frozenset(c.effect.split("+")) for c in ranking}
    dbic = {e: np.nan_to_num(c.delta_bic, nan=math.inf) for e, c in singles.items()}
    supported = [c for c in ranking if c.supported]
    if not supported:
        backed = {e for e, d in dbic.items() if d < -engine.bic_threshold}
        pairs = [
            (a, b) for a, b in itertools.combinations(singles, 2)
            if {a, b} & backed and frozenset((a, b)) not in tried
            and engine.family.combinable(a, b)
        ]  # fmt: skip
        pairs.sort(key=lambda ab: dbic[ab[0]] + dbic[ab[1]])
        return [f"{a}+{b}" for a, b in pairs[: engine.max_pairs]]
    lead = supported[0]
    if "+" in lead.effect or lead.train_residuals is None:
        return []
    # Which others would take up what the lead leaves (score test), and whether its
    # residual still holds structure at all (localisation, line test).
    score = {
        e: partner_score(base.res.residuals, lead.train_residuals, c.train_residuals)
        for e, c in singles.items()
        if e != lead.effect and c.train_residuals is not None
        and frozenset((lead.effect, e)) not in tried
        and engine.family.combinable(lead.effect, e)
    }  # fmt: skip
    partners = sorted(score, key=score.get, reverse=True)[: engine.max_partners]
    if not any(score[e] > engine.bic_threshold for e in partners):
        loc = engine._localise(train, base.prob, lead.train_residuals)
        if not loc.get("significant"):
            return []
    else:
        partners = [e for e in partners if score[e] > engine.bic_threshold]
    bar.status("pairs", f"{lead.effect} leaves structure that others may take up: trying pairs")
    return [f"{lead.effect}+{e}" for e in partners]


def mark_pair(pair, singles, bic_threshold, min_shrink_pct) -> None:
    """A pair must also earn its second member: against each member supported alone,
    the same rules with that member as the baseline (training Delta BIC below
    ``-bic_threshold``; on the holdout a shrinkage above ``min_shrink_pct`` % of the
    member's gap and a negative Delta BIC). Otherwise a single effect would always
    gain a spurious partner that fits a little of the noise or of its own form error."""
    for m in pair.effect.split("+"):
        alone = singles.get(m)
        if alone is None or not alone.supported or alone.train_residuals is None:
            continue
        k_train = pair.n_extra[0] - alone.n_extra[0]
        k_hold = pair.n_extra[1] - alone.n_extra[1]
        ev = {
            "delta_bic": (pair.delta_chi2_prior - alone.delta_chi2_prior)
            + delta_bic(pair.train_residuals, alone.train_residuals, k_train),
            "delta_bic_holdout": delta_bic(pair.holdout_residuals, alone.holdout_residuals, k_hold),
            "shrink_holdout_pct": 100.0 * (1.0 - pair.gap_holdout / alone.gap_holdout),
        }
        pair.pair_evidence[m] = ev
        if not (
            ev["delta_bic"] < -bic_threshold
            and ev["shrink_holdout_pct"] > min_shrink_pct
            and ev["delta_bic_holdout"] < 0
        ):
            pair.supported = False


def pair_verdict(verdict, best, ranking, confidence, gap_hold0) -> str:
    """Rewrite ``verdict`` for a supported pair; returns its note."""
    # Lead with the member that does better alone on the holdout (in the order
    # named when the members were not tried alone).
    alone = {c.effect: c for c in ranking if "+" not in c.effect}
    names = best.effect.split("+")
    members = sorted(
        names,
        key=lambda m: np.nan_to_num(alone[m].gap_holdout, nan=math.inf) if m in alone else math.inf,
    )
    verdict["effect"] = members[0]
    verdict["combined_with"] = members[1:]
    verdict["confidence"] = "low" if confidence == "low" else "medium"
    gaps = ", ".join(f"{m} {alone[m].gap_holdout:.4g}" for m in members if m in alone)
    head = (
        "no single candidate closes the gap; "
        if not any(c.supported for c in alone.values())
        else f"{members[0]} alone leaves structure in its residual; "
    )
    over = "; ".join(
        f"against {m} alone: Delta BIC {ev['delta_bic']:+.1f}, holdout "
        f"{ev['shrink_holdout_pct']:.1f} % smaller"
        for m, ev in best.pair_evidence.items()
    )
    return (
        head + f"{members[0]} together with {' and '.join(members[1:])} does (holdout gap "
        f"{gap_hold0:.4g} -> {best.gap_holdout:.4g})"
        + (f"; alone: {gaps}" if gaps else "")
        + (f"; {over}" if over else "")
    )


def indistinguishable(verdict, discrimination) -> list:
    """Name the set the evidence cannot separate in the verdict; returns its note."""
    rivals = [d for d in discrimination if d["indistinguishable"]]
    if not rivals:
        return []
    lead = rivals[0]["effects"][0]
    verdict["indistinguishable"] = [lead] + [d["effects"][1] for d in rivals]
    verdict["indistinguishable_reason"] = "; ".join(d["reason"] for d in rivals)
    verdict["confidence"] = "low"
    return [
        f"the records cannot separate {', '.join(verdict['indistinguishable'])}; "
        f"{lead} leads by the ranking rule only ({verdict['indistinguishable_reason']})"
    ]
