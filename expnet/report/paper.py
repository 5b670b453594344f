"""The paper's studies' headlines, in one table: every report, table, figure and check that sets
ours beside the paper's reads them from here.

Glover, Schulz, Wyeth & Wiles (2010), §4 and Figures 5–10. Where the paper gives a figure rather than
a number, the value is read off it (marked ≈); where it only states a direction, the claim has no
value and says the direction.

A headline's value for one seed is computed from its ``results.json`` by
``expnet.sweep.stats.headlines`` (the one definition of each); the table says what each is called,
what the paper claims for it and in which unit it is shown.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Claim:
    """What the paper says of a quantity: as it puts it (``text``), its number when it gives one
    (``value``) and how ours should stand to it (``compare``: ``"≈"``, ``"<"``, ``">"``, or ``""``
    when the paper only describes it)."""

    text: str
    value: float | None = None
    compare: str = "≈"


@dataclass(frozen=True)
class Headline:
    """One headline: its key in the sweep's statistics, its label, the unit it is shown in
    (``"s"``, ``"x"`` a ratio, ``"%"`` a share, ``"n"`` a count, ``"+"`` a signed difference) and
    the paper's claim."""

    key: str
    label: str
    unit: str
    paper: Claim


HEADLINES: tuple[Headline, ...] = (
    Headline("study1_random_s", "study 1: random exploration, time to goal", "s", Claim("≈147 s", 147.0)),
    Headline("study1_grounded_s", "study 1: grounded EN, last 5 runs", "s", Claim("≈10 s", 10.0)),
    Headline("study1_speedup", "study 1: random / grounded, per seed", "x", Claim("≈15×", 15.0)),
    Headline("study1_over_bound", "study 1: grounded EN / bound, per seed", "x", Claim("≈1", 1.0)),
    Headline(
        "study1_following_last5",
        "study 1: time following, last 5 runs",
        "%",
        Claim('"the majority"', 0.5, ">"),
    ),
    Headline("study1_experiences", "study 1: final network, experiences", "n", Claim("41", 41.0)),
    Headline("study1_links", "study 1: final network, links", "n", Claim("117", 117.0)),
    Headline("study2_pregrounded_s", "study 2: pre-grounded EN, per run", "s", Claim("about study 1's")),
    Headline("study2_over_bound", "study 2: pre-grounded EN / bound, per seed", "x", Claim("≈1", 1.0)),
    Headline(
        "study2_pregrounded_following", "study 2: time following, pre-grounded", "%", Claim("most", 0.5, ">")
    ),
    Headline(
        "study2_fresh_first10_s", "study 2: fresh EN, first 10 runs", "s", Claim("a learning curve", None, "")
    ),
    Headline(
        "study2_fresh_minus_pre_s",
        "study 2: fresh first 10 − pre-grounded, paired",
        "+",
        Claim("> 0", 0.0, ">"),
    ),
    Headline(
        "study3_in_view_ratio",
        "study 3: time with the object in view, EN / wander, paired",
        "x",
        Claim("≈0.5×", 0.5),
    ),
    Headline(
        "study3_not_carried_ratio", "study 3: the same, time not carried, paired", "x", Claim("", None, "")
    ),
    Headline(
        "study3_collisions_en_minus_wander",
        "study 3: collisions, EN − wander, paired (3 pairs)",
        "+",
        Claim("fewer with the EN", 0.0, "<"),
    ),
)
BY_KEY = {h.key: h for h in HEADLINES}

# What the paper says of the per-seed report's other rows (no statistic over seeds of their own).
OTHER_CLAIMS = {
    "study1_network": Claim("41 experiences, 117 links", None, ""),
    "study1_following": Claim('"the majority of time"', 0.5, ">"),
    "study2_growth": Claim("41 → 46 experiences, 117 → 177 links", None, ""),
    "study2_following": Claim('most ("the small amount of time exploring")', 0.5, ">"),
    "study2_reached": Claim("all", 1.0),
    "study3_collisions": Claim("fewer with the EN", None, "<"),
}

PAPER = {**{h.key: h.paper.text for h in HEADLINES}, **{key: c.text for key, c in OTHER_CLAIMS.items()}}
"""Headline → what the paper reports for it (text for a table's "paper" column)."""


def paper_value(key: str) -> float:
    """The paper's number for a headline (a figure's reference line), refusing one it has none for."""
    claim = BY_KEY[key].paper if key in BY_KEY else OTHER_CLAIMS[key]
    if claim.value is None:
        raise KeyError(f"the paper gives no number for {key}")
    return claim.value
