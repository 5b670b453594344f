"""What changed in a network since its reader last looked: the log a kept plan reads.

The network writes every change that a plan depends on into each log it handed out
(``ExperienceNetwork.changes``); a reader (``expnet.core.replan.Planner``) takes what it needs
and clears the log. The network holds its logs weakly and imports none of their readers, so the
graph never depends on its algorithms.
"""

from __future__ import annotations


class Changes:
    """One reader's log of a network's changes since it last cleared it.

    Attributes:
        touched: the experiences whose out-links were grounded or consolidated (Eq. 3–4).
        moved: the experiences added or consolidated (Eq. 2): their goal status may have changed.
        reloaded: whether links were added in bulk (``extend``): nothing else is logged for them.
    """

    __slots__ = ("__weakref__", "moved", "reloaded", "touched")

    def __init__(self) -> None:
        self.touched: set[int] = set()
        self.moved: set[int] = set()
        self.reloaded = False

    def __bool__(self) -> bool:
        return bool(self.touched or self.moved or self.reloaded)

    def clear(self) -> None:
        self.touched.clear()
        self.moved.clear()
        self.reloaded = False
