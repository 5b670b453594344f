"""The grid index of recognition: the experiences of one flag combination, and a grid over them.

Eq. 1 only ever compares a sensation with the experiences whose flags equal its own, so the network
keeps each combination's active continuous values together (a ``Group``) and, once a group is large,
a grid that finds the few experiences within one recognition radius without scanning them all.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from expnet.core.column import Column as _Column

INDEX_FROM = 2048  # a group this large is searched through its grid instead of scanned (see Group)


class Group:
    """The experiences sharing one combination of flags, with their compared (active) values.

    Recognition only ever compares a sensation with the experiences of its own group (flags must be
    equal), so each group keeps its active continuous values contiguous for one vectorised Eq. 1.

    A large group also keeps a grid index: the active values scaled by √ν_g, cut into cells one
    recognition radius (√d²_max) wide. An experience that can match a sensation (d² ≤ d²_max) lies
    within one radius of it in every scaled element, so in the sensation's cell or a neighbouring
    one: searching those 3^D cells finds what scanning the whole group finds (ties go to the lower
    slot, as ``argmin`` breaks them). The candidates' d² come from the same product on fewer rows;
    BLAS may round a row's last bit differently with the row count, so two experiences within one
    ulp of each other could in principle be ordered differently. Below ``INDEX_FROM`` experiences
    in a group (every Pioneer study), the group is scanned as before, and results are unchanged.
    """

    def __init__(self, active: NDArray[np.intp], variances: NDArray[np.float64], radius: float) -> None:
        self.active = active
        self.active_list: list[int] = active.tolist()
        self.everything = self.active_list == list(range(len(variances)))  # no element gated off
        self.weights = 1.0 / variances[active]  # Eq. 1's ν_g = 1/σ²_g
        self.ids = _Column((), np.int64)
        self.centres = _Column((active.size,), np.float64)
        self.indexed = active.size > 0 and math.isfinite(radius) and radius > 0
        self._scale = np.sqrt(self.weights) / radius if self.indexed else np.ones_like(self.weights)
        self._cells: dict[int, list[int]] = {}  # a cell's code → the slots in it, ascending
        self._codes = _Column((), np.uint64)  # each slot's cell code
        self._stale = self.indexed  # the grid is built when first searched
        self._around = (
            np.array(np.meshgrid(*([[-1, 0, 1]] * active.size), indexing="ij")).reshape(active.size, -1).T
            if self.indexed
            else np.zeros((0, 0), dtype=np.int64)
        )
        # odd multipliers that fold a cell's D coordinates into one 64-bit code; two cells that
        # fold to the same code share a bucket, which only adds candidates (compared exactly)
        self._mix = (np.random.default_rng(0x5EED).integers(1, 2**62, size=active.size) * 2 + 1).astype(
            np.uint64
        )

    def cells_of(self, values: NDArray[np.float64]) -> NDArray[np.int64]:
        """The grid cell of active values (one row or many)."""
        return np.floor(values * self._scale).astype(np.int64)

    def codes_of(self, cells: NDArray[np.int64]) -> NDArray[np.uint64]:
        """Each cell's code (arithmetic modulo 2⁶⁴)."""
        codes: NDArray[np.uint64] = (cells.astype(np.uint64) * self._mix).sum(axis=-1, dtype=np.uint64)
        return codes

    def add(self, values: NDArray[np.float64]) -> int:
        """Append an experience's active values; returns its slot. The grid is kept up to date
        only once the group is searched through it (``INDEX_FROM``)."""
        slot = self.centres.append(values)
        if self.indexed:
            if self._stale or self.ids.size < INDEX_FROM:
                self._stale = True
            else:
                code = self.codes_of(self.cells_of(values))
                self._codes.append(code)
                self._cells.setdefault(int(code), []).append(slot)
        return slot

    def add_many(self, values: NDArray[np.float64]) -> int:
        """Append many experiences' active values; returns the first slot. The grid is rebuilt
        when it is next needed (a large load need not pay for it)."""
        first = self.centres.extend(values)
        self._stale = self.indexed
        return first

    def _fresh(self) -> None:
        """Rebuild the grid from the centres, if it is stale."""
        if not self._stale:
            return
        codes = self.codes_of(self.cells_of(self.centres.view))
        self._codes = _Column((), np.uint64)
        self._codes.extend(codes)
        cells: dict[int, list[int]] = {}
        for slot, code in enumerate(codes.tolist()):
            cells.setdefault(code, []).append(slot)
        self._cells = cells
        self._stale = False

    def moved(self, slot: int) -> None:
        """The centre of ``slot`` changed (Eq. 2): move it to its new cell if it left its old one."""
        if not self.indexed or self._stale:
            return
        code = int(self.codes_of(self.cells_of(self.centres.view[slot])))
        old = int(self._codes.view[slot])
        if code != old:
            cell = self._cells[old]
            cell.remove(slot)
            if not cell:
                del self._cells[old]
            self._codes.view[slot] = code
            bucket = self._cells.setdefault(code, [])
            bucket.append(slot)
            bucket.sort()

    def candidates(self, values: NDArray[np.float64]) -> NDArray[np.int64] | None:
        """The slots that can match ``values`` (ascending), or ``None``: compare them all."""
        if not self.indexed or self.ids.size < INDEX_FROM:
            return None
        self._fresh()
        found: list[int] = []
        for code in set(self.codes_of(self.cells_of(values) + self._around).tolist()):
            found.extend(self._cells.get(code, ()))
        return np.sort(np.asarray(found, dtype=np.int64))

    def squared_distances(
        self, values: NDArray[np.float64], slots: NDArray[np.int64] | None
    ) -> NDArray[np.float64]:
        """Eq. 1's d² = Σ_g ν_g (s_g − e_g)² to every slot (``None``) or to ``slots``."""
        diff = (self.centres.view if slots is None else self.centres.view[slots]) - values
        d2: NDArray[np.float64] = (diff * diff) @ self.weights
        return d2
