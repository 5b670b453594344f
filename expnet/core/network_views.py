"""The read-only side of an ``ExperienceNetwork``: its size, its experiences and links as views, its
arrays for vectorised algorithms, and the change logs it hands out.

``ExperienceNetwork`` (``expnet.core.network``) grows the storage these read; the attributes are
declared here, where they are read, and set in its ``__init__``.
"""

from __future__ import annotations

import weakref
from collections.abc import Iterator, Mapping, Sequence
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from expnet.core.changes import Changes
from expnet.core.column import Column
from expnet.core.spec import MotorSpec, SensorSpec
from expnet.core.views import Experience, Link


class NetworkViews:
    """Reads of a network's storage: experiences (flags, values, counts) and links (source, target,
    motor, time, counts), one row an id."""

    sensor: SensorSpec
    motor: MotorSpec
    _flags: Column
    _values: Column
    _counts: Column
    _src: Column
    _dst: Column
    _motor: Column
    _time: Column
    _link_counts: Column
    _current: int | None
    _link_version: int
    _readers: list[weakref.ref[Changes]]
    _arrays: tuple[tuple[int, int], dict[str, NDArray[Any]]] | None

    @property
    def n_experiences(self) -> int:
        return self._counts.size

    @property
    def n_links(self) -> int:
        return self._src.size

    @property
    def link_version(self) -> int:
        """A count of changes to the links (added or consolidated): plans depend on the links and on
        which experiences are goals, and nothing else, so a plan made at the same ``link_version``
        and goal mask is still exact."""
        return self._link_version

    @property
    def current(self) -> int | None:
        """The id of the current experience, or ``None`` before the first observation."""
        return self._current

    def features(self, i: int) -> Mapping[str, bool | float]:
        """The features of experience ``i`` (continuous elements whose gate is off are NaN)."""
        self._check_experience(i)
        out: dict[str, bool | float] = {}
        for k, name in enumerate(self.sensor.flags):
            out[name] = bool(self._flags.view[i, k])
        for k, c in enumerate(self.sensor.continuous):
            out[c.name] = float(self._values.view[i, k])
        return MappingProxyType(out)

    def experience(self, i: int) -> Experience:
        self._check_experience(i)
        return Experience(i, int(self._counts.view[i]), self.features(i))

    def link(self, k: int) -> Link:
        if not 0 <= k < self.n_links:
            raise IndexError(f"no link {k}: the network has {self.n_links}")
        return Link(
            k,
            int(self._src.view[k]),
            int(self._dst.view[k]),
            tuple(float(m) for m in self._motor.view[k]),
            float(self._time.view[k]),
            int(self._link_counts.view[k]),
        )

    @property
    def experiences(self) -> Sequence[Experience]:
        return [self.experience(i) for i in range(self.n_experiences)]

    @property
    def links(self) -> Sequence[Link]:
        return [self.link(k) for k in range(self.n_links)]

    def arrays(self) -> dict[str, NDArray[Any]]:
        """Read-only views of the storage, for vectorised algorithms (planning, drawing, export).

        Keys: ``flags`` (N, F) bool, ``values`` (N, C) float (NaN where gated off), ``counts`` (N,),
        ``source``, ``target``, ``link_counts`` (L,) int, ``motor`` (L, M), ``time`` (L,) frames.
        The same views are returned while no experience or link is added (they see consolidations).
        """
        size = (self.n_experiences, self.n_links)
        if self._arrays is not None and self._arrays[0] == size:
            return dict(self._arrays[1])
        out = {
            "flags": self._flags.view,
            "values": self._values.view,
            "counts": self._counts.view,
            "source": self._src.view,
            "target": self._dst.view,
            "motor": self._motor.view,
            "time": self._time.view,
            "link_counts": self._link_counts.view,
        }
        for name, a in out.items():
            out[name] = a = a.view()  # a view of the view: the storage itself stays writeable
            a.flags.writeable = False
        self._arrays = (size, out)
        return dict(out)

    def columns(self) -> dict[str, NDArray[Any]]:
        """Each element's values over all experiences, by name (read-only; NaN where gated off):
        the table a goal's vectorised form reads (``expnet.core.goals``)."""
        a = self.arrays()
        out = {name: a["flags"][:, k] for k, name in enumerate(self.sensor.flags)}
        out.update({c.name: a["values"][:, k] for k, c in enumerate(self.sensor.continuous)})
        return out

    def changes(self) -> Changes:
        """A new change log of this network: from now on, every experience added or consolidated is
        added to its ``moved``, every experience whose out-links are grounded or consolidated to its
        ``touched``, and a bulk load (``extend``) sets ``reloaded``. Its reader clears it. The
        network holds it weakly: a log that its reader dropped is no longer written."""
        log = Changes()
        self._readers = [r for r in self._readers if r() is not None]
        self._readers.append(weakref.ref(log))
        return log

    def _logged(self, what: str, i: int) -> None:
        """Experience ``i`` goes into every change log's ``what`` (``touched`` or ``moved``)."""
        for ref in self._readers:
            log = ref()
            if log is not None:
                getattr(log, what).add(i)

    def __repr__(self) -> str:
        return f"ExperienceNetwork({self.n_experiences} experiences, {self.n_links} links)"

    def __iter__(self) -> Iterator[Experience]:
        return iter(self.experiences)

    def _check_experience(self, i: int) -> None:
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)):
            raise TypeError(f"an experience id must be an integer, got {i!r}")
        if not 0 <= i < self.n_experiences:
            raise IndexError(f"no experience {i}: the network has {self.n_experiences}")
