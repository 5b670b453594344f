"""The paper's own numbers, in one place: every report, table and check that sets ours beside the
paper's reads them from here.

Glover, Schulz, Wyeth & Wiles (2010), §4 and Figures 5–10. Where the paper gives a figure rather than
a number, the value is read off it (marked ≈); where it only states a direction, the text says so.
"""

from __future__ import annotations

PAPER = {
    "study1_random_s": "≈147 s",
    "study1_grounded_s": "≈10 s",
    "study1_speedup": "≈15×",
    "study1_over_bound": "≈1 (its ≈10 s is the bound's)",
    "study1_following": '"the majority of time"',
    "study1_network": "41 experiences, 117 links",
    "study1_experiences": "41",
    "study1_links": "117",
    "study2_growth": "41 → 46 experiences, 117 → 177 links",
    "study2_pregrounded_s": "about study 1's",
    "study2_over_bound": "≈1 (about study 1's)",
    "study2_following": 'most ("the small amount of time exploring")',
    "study2_fresh_first10_s": "a learning curve",
    "study2_reached": "all",
    "study3_in_view_ratio": "≈0.5×",
    "study3_collisions": "fewer with the EN",
}
"""Headline → what the paper reports for it (text for a table's "paper" column)."""
