"""A growable array: the storage of experiences, links and plans."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray


class Column:
    """A growable array (amortised O(1) append) whose live part is ``self.view``.

    ``view`` is an attribute, renewed by each append (reads, many per frame, cost no call).
    """

    def __init__(self, shape: tuple[int, ...], dtype: Any) -> None:
        self._data = np.zeros((16, *shape), dtype=dtype)
        self.size = 0
        self.view: NDArray[Any] = self._data[:0]

    def append(self, row: Any) -> int:
        if self.size == len(self._data):
            grown = np.zeros((2 * len(self._data), *self._data.shape[1:]), dtype=self._data.dtype)
            grown[: self.size] = self._data[: self.size]
            self._data = grown
        self._data[self.size] = row
        self.size += 1
        self.view = self._data[: self.size]
        return self.size - 1

    def extend(self, rows: NDArray[Any]) -> int:
        """Append many rows at once; returns the index of the first."""
        first, need = self.size, self.size + len(rows)
        if need > len(self._data):
            grown = np.zeros((max(need, 2 * len(self._data)), *self._data.shape[1:]), dtype=self._data.dtype)
            grown[: self.size] = self._data[: self.size]
            self._data = grown
        self._data[first:need] = rows
        self.size = need
        self.view = self._data[:need]
        return first
