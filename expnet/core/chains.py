"""The links out of each experience, newest first, as a chain through two arrays (Eq. 3's candidates).

Grounding a link compares it with the links already between the same two experiences (Eq. 3), so
the network needs the links out of an experience, fast, at every change of experience. Each
experience keeps its newest out-link (``head``) and each link its next older sibling (``next``):
16 bytes per experience and link, where a dict of (i, j) pairs took over 1 kB per experience.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from expnet.core.column import Column


class LinkChains:
    """Each experience's out-links, newest first; rebuilt from the link arrays after a bulk load."""

    def __init__(self) -> None:
        self.head = Column((), np.int64)  # each experience's newest out-link, or −1
        self.next = Column((), np.int64)  # each link's next older sibling, or −1
        self.fresh = True  # False after a bulk load: rebuilt when next needed (``ensure``)

    def stale(self) -> None:
        """Links were added in bulk: rebuild the chains when they are next needed."""
        self.fresh = False

    def add_experience(self) -> None:
        """A new experience, with no out-links yet."""
        if self.fresh:
            self.head.append(-1)

    def add_link(self, k: int, source: int) -> None:
        """Link ``k`` (the newest) leaves ``source``; call ``ensure`` first."""
        self.next.append(self.head.view[source])
        self.head.view[source] = k

    def between(self, i: int, j: int, target: NDArray[np.int64]) -> list[int]:
        """The ids of the links from ``i`` to ``j`` (``target``: every link's), ascending."""
        nxt = self.next.view
        found = []
        k = self.head.view.item(i)
        while k >= 0:
            if target.item(k) == j:
                found.append(k)
            k = nxt.item(k)
        found.reverse()
        return found

    def ensure(self, source: NDArray[np.int64], n: int) -> None:
        """Rebuild the chains of ``n`` experiences from every link's ``source``, if they are stale."""
        if self.fresh:
            return
        order = np.argsort(source, kind="stable")  # by source, ids ascending within
        nxt = np.full(len(source), -1, dtype=np.int64)
        same = source[order[1:]] == source[order[:-1]]
        nxt[order[1:][same]] = order[:-1][same]
        head = np.full(n, -1, dtype=np.int64)
        last = order[np.r_[~same, True]] if len(order) else order  # each source's newest link
        head[source[last]] = last
        self.head, self.next = Column((), np.int64), Column((), np.int64)
        self.head.extend(head)
        self.next.extend(nxt)
        self.fresh = True
