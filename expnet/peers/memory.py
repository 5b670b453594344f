"""A replay memory that writes in place: skrl's random-sampling memory on numpy buffers.

skrl 2.1's JAX memories keep their buffers as JAX arrays, which are immutable: every write
(``dst.at[i].set(x)``) makes a new copy of the whole buffer, so a 100,000-transition memory costs
several megabytes of copying per frame. This memory holds the same buffers as numpy arrays, writes
each transition into them in place, and hands the learner its sampled batch as numpy arrays (a
jitted step takes them as they are; ``jnp.asarray`` would cost a dispatch per tensor). Sampling
is skrl's own (``RandomMemory.sample``: a permutation from numpy's global generator), and the stored
values are the same float32s, so a learner samples the same batches as with skrl's memory.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def in_place_memory(memory_size: int) -> Any:
    """A ``skrl.memories.jax.RandomMemory`` for one environment, on numpy buffers written in place."""
    from skrl.memories.jax import RandomMemory
    from skrl.utils.spaces.jax import compute_space_size

    class InPlaceMemory(RandomMemory):
        memory_index: int
        filled: bool

        def create_tensor(
            self, name: str, *, size: Any, dtype: Any = None, keep_dimensions: bool = False
        ) -> bool:
            if size is None:
                return False
            width = list(size) if keep_dimensions else [compute_space_size(size, occupied_size=True)]
            if name in self.tensors:
                if self.tensors[name].shape[2:] != tuple(width):
                    raise ValueError(f"tensor {name!r}: size {width} differs from the existing one")
                return False
            kind = np.dtype(dtype) if dtype is not None else np.dtype(np.float32)
            buffer = np.zeros((self.memory_size, self.num_envs, *width), dtype=kind)
            if np.issubdtype(kind, np.floating):
                buffer.fill(np.nan)  # as skrl does: a slot read before it is written shows
            self.tensors[name] = buffer
            self.tensors_view[name] = buffer.reshape((-1, *width))
            self._views = True
            return True

        def add_samples(self, **tensors: Any) -> None:
            first = tensors.get("observations", next(iter(tensors.values())))
            if np.ndim(first) != 2 or np.shape(first)[0] != self.num_envs:
                raise ValueError(f"expected samples of shape ({self.num_envs}, size), got {np.shape(first)}")
            at: int = self.memory_index
            for name, value in tensors.items():
                if name in self.tensors and value is not None:
                    self.tensors[name][at] = np.asarray(value)
            self.memory_index = at + 1 if at + 1 < self.memory_size else 0
            self.filled = self.filled or at + 1 >= self.memory_size

        def sample_by_index(
            self, names: list[str], *, indexes: Any, mini_batches: int = 1
        ) -> list[list[Any]]:
            batches = np.array_split(indexes, mini_batches) if mini_batches > 1 else [indexes]
            return [[self.tensors_view[n][b] if n in self.tensors else None for n in names] for b in batches]

    return InPlaceMemory(memory_size=memory_size, num_envs=1, device="cpu")
