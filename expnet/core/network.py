"""The Experience Network: experiences and links in arrays, grown frame by frame (Eq. 1–4).

``observe`` is called once per frame with the sensation and the motor measured over the frame that led
to it. It recognises the current experience (Eq. 1) or adds one, consolidates it (Eq. 2), and when the
experience changes it forms or consolidates the link that led there (Eq. 3–4).
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from expnet.core.chains import LinkChains
from expnet.core.changes import Changes
from expnet.core.column import Column as _Column
from expnet.core.goals import Goal, GoalLike, KeptMask, as_goal
from expnet.core.index import Group
from expnet.core.network_views import NetworkViews
from expnet.core.params import Params
from expnet.core.similarity import weighted_squared_distance
from expnet.core.spec import MotorSpec, SensorSpec, SpecError, pioneer_specs


class ExperienceNetwork(NetworkViews):
    """A graph of sensory experiences linked by the motor commands that led between them.

    Args:
        sensor: the experience elements (flags and continuous, see ``expnet.core.spec``).
        motor: the link's motor elements.
        params: thresholds and prior (Table 4). The variances live in the specs.

    Experiences and links are stored in arrays; ``experiences`` and ``links`` give read-only views.
    Ids are dense: experience ids are 0..N−1 in order of creation, and likewise for links.
    """

    def __init__(self, sensor: SensorSpec, motor: MotorSpec, params: Params | None = None) -> None:
        self.sensor = sensor
        self.motor = motor
        self.params = params or Params()
        self._transition_prior = self.params.recognition_prior == "transition"
        self._variances = sensor.variances
        self._motor_variances = motor.variances
        self._motor_weights = np.divide(1.0, self._motor_variances)
        gate = sensor.gate_index
        self._gate = gate
        nf, nc, nm = len(sensor.flags), len(sensor.continuous), len(motor.elements)
        self._flags = _Column((nf,), np.bool_)
        self._values = _Column((nc,), np.float64)
        self._counts = _Column((), np.int64)
        self._groups: dict[tuple[bool, ...], Group] = {}
        self._slot = _Column((), np.int64)  # each experience's row in its group
        p = self.params
        # Eq. 1 recognises j when prior · exp(−d²) ≥ E_t, i.e. when d² ≤ ln(prior / E_t).
        self._max_d2 = (
            math.log(p.experience_prior / p.experience_threshold) if p.experience_threshold > 0 else math.inf
        )
        self._src = _Column((), np.int64)
        self._dst = _Column((), np.int64)
        self._motor = _Column((nm,), np.float64)
        self._time = _Column((), np.float64)
        self._link_counts = _Column((), np.int64)
        self._chains = LinkChains()  # the links out of each experience (Eq. 3's candidates)
        self._current: int | None = None
        self._held = False  # whether the last recognition kept the current experience by the prior alone
        self._chained = False
        self.frozen = False  # ``freeze``: recognise only, add and consolidate nothing
        self._frames = 0
        self._motor_sum = [0.0] * nm  # Python floats: a few values summed every frame
        self._separated: KeptMask | None = None  # the separate= goal and its mask
        self._link_version = 0
        self._readers: list[weakref.ref[Changes]] = []  # the change logs handed out (``changes``)
        self._arrays: tuple[tuple[int, int], dict[str, NDArray[Any]]] | None = None  # arrays()

    def __getstate__(self) -> dict[str, Any]:
        """Pickled and copied without its change logs' readers and the cached views (both refer to
        this object's storage; a copy rebuilds its own)."""
        state = self.__dict__.copy()
        state["_readers"], state["_arrays"] = [], None
        return state

    @classmethod
    def pioneer(cls, params: Params | None = None) -> ExperienceNetwork:
        """An empty network with the paper's Pioneer specs (Tables 1, 2 and 4)."""
        sensor, motor = pioneer_specs(params)
        return cls(sensor, motor, params)

    # --- growing the network ----------------------------------------------------------------------

    def observe(
        self, sensation: Mapping[str, Any], motor: Sequence[float], *, separate: GoalLike | None = None
    ) -> int:
        """One frame: recognise or add the experience, consolidate it, form the link that led there.

        Args:
            sensation: one value per element of the sensor spec, e.g.
                ``{"detected": True, "x": 120.0, "y": 80.0, "haptic": False}``.
            motor: the motor over the frame that led to this sensation, e.g. ``(v, w)``.
            separate: an optional goal kept apart like a flag: a sensation that satisfies it is only
                recognised as an experience that satisfies it too (and vice versa), so that a goal the
                robot has sensed always has a goal experience to plan to. ``None``: the paper's Eq. 1.

        Returns:
            The id of the current experience.

        Examples:
            >>> net = ExperienceNetwork.pioneer()
            >>> [net.observe({"detected": True, "x": 160.0, "y": y, "haptic": y > 150}, (100.0, 0.0))
            ...  for y in (20.0, 80.0, 140.0, 200.0)]
            [0, 1, 2, 3]
            >>> net.n_experiences, net.n_links
            (4, 3)
        """
        flags, values = self.sensor.encode(sensation)
        m = self.motor.floats(motor)
        self._held = False
        if self.frozen:
            return self._observe_frozen(flags, values, separate, sensation)
        j = self._recognise(flags, values, separate, sensation)
        if j is None:
            j = self._add_experience(flags, values, 1)
        else:
            self._consolidate(j, flags, values, move=not self._held or self.params.consolidate_held)
        if self._chained and self._current is not None:
            self._frames += 1
            ms = self._motor_sum
            for e, v in enumerate(m):
                ms[e] += v
            if j != self._current:
                self._ground_link(self._current, j, self._mean_motor(), self._frames)
                self._enter(j)
        else:
            self._enter(j)
            self._chained = True
        return j

    def freeze(self, frozen: bool = True) -> None:
        """Stop (or, with ``False``, resume) growing: ``observe`` then recognises each sensation as
        Eq. 1's best match (with the prior) and, when none reaches E_t, as the nearest experience
        with its flags, adding, consolidating and linking nothing; ``ground_stall`` grounds nothing.
        A frozen network plans over what it has (the peers' zero-shot reading "frozen"). Not saved
        in a network file.

        Examples:
            >>> net = ExperienceNetwork.pioneer()
            >>> [net.observe({"detected": True, "x": x, "y": 60.0, "haptic": False}, (100.0, 0.0))
            ...  for x in (40.0, 280.0)]
            [0, 1]
            >>> net.freeze()
            >>> net.observe({"detected": True, "x": 100.0, "y": 60.0, "haptic": False}, (100.0, 0.0))
            0
            >>> net.n_experiences, net.n_links
            (2, 1)
        """
        self.frozen = bool(frozen)
        self._chained = False  # no link spans the change

    def _observe_frozen(
        self,
        flags: tuple[bool, ...],
        values: NDArray[np.float64],
        separate: GoalLike | None,
        sensation: Mapping[str, Any],
    ) -> int:
        j = self._recognise(flags, values, separate, sensation)
        if j is None:
            j = self._nearest(flags, values)
        if j is None:
            if self._current is None:
                raise SpecError("a frozen network with no experience of these flags has nowhere to be")
            return self._current  # no experience with these flags: it stays where it was
        if j != self._current:
            self._enter(j)
        self._chained = True  # for the transition prior only: a frozen network links nothing
        return j

    def _nearest(self, flags: tuple[bool, ...], values: NDArray[np.float64]) -> int | None:
        """The experience with ``flags`` of least d² (no threshold), or ``None``: none has them."""
        group = self._groups.get(flags)
        if group is None or group.ids.size == 0:
            return None
        if group.active.size == 0:
            return int(group.ids.view[0])
        compared = values if group.everything else values[group.active]
        return int(group.ids.view[int(group.squared_distances(compared, None).argmin())])

    def break_chain(self) -> None:
        """Make the next observation form no link (the object was moved; the robot paused)."""
        self._chained = False

    def restart_link(self) -> None:
        """Time the link out of the current experience afresh from this frame.

        The link formed at the next change of experience then holds only the motor and the frames
        from now on. The agent calls this when its behaviour changes action without a change of
        experience (the E_timeout), so that a link never averages two different actions.
        """
        self._frames = 0
        self._motor_sum = [0.0] * len(self._motor_sum)

    def ground_stall(self) -> int | None:
        """Ground an attempt that timed out (Eq. 3–4): the action run since the current experience
        was entered (or its timing restarted) stayed in it, so it is an outcome of that action: a
        link from the experience to itself, with the mean motor and the frames it ran. The timing
        then restarts. Returns the link's id, or ``None`` when nothing ran since the chain broke."""
        if self.frozen or not self._chained or self._current is None or self._frames == 0:
            return None
        i = self._current
        k = self._ground_link(i, i, self._mean_motor(), self._frames)
        self.restart_link()
        return k

    def add_experience(self, features: Mapping[str, Any], count: int = 1) -> int:
        """Add an experience directly (for building networks from other data); returns its id."""
        if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
            raise SpecError(f"an experience count must be an integer >= 1, got {count!r}")
        flags, values = self.sensor.encode(features)
        return self._add_experience(flags, values, int(count))

    def add_link(self, source: int, target: int, motor: Sequence[float], time: float, count: int = 1) -> int:
        """Add a link directly, without matching it against existing ones; returns its id. A link
        from an experience to itself is an attempt that stayed there (``ground_stall``)."""
        self._check_experience(source)
        self._check_experience(target)
        if not (np.isfinite(time) and time > 0):
            raise SpecError(f"a link time must be a positive number of frames, got {time!r}")
        if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
            raise SpecError(f"a link count must be an integer >= 1, got {count!r}")
        return self._new_link(source, target, self.motor.encode(motor), float(time), int(count))

    def extend(
        self,
        flags: NDArray[np.bool_],
        values: NDArray[np.float64],
        counts: NDArray[np.int64],
        links: tuple[
            NDArray[np.int64], NDArray[np.int64], NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]
        ],
    ) -> None:
        """Add many experiences, then many links, at once (a large file's load): what
        ``add_experience`` and ``add_link`` would build one by one, for arrays already validated
        (``expnet.io.network_file``): gated-off values NaN, counts ≥ 1, ids in range, times > 0."""
        n0 = self.n_experiences
        self._counts.extend(counts)
        self._flags.extend(flags)
        self._values.extend(values)
        slots = np.zeros(len(flags), dtype=np.int64)
        patterns, which = np.unique(flags, axis=0, return_inverse=True)
        for p, pattern in enumerate(patterns):
            key = tuple(bool(f) for f in pattern)
            group = self._groups.get(key)
            if group is None:
                on = np.array([g < 0 or key[g] for g in self._gate], dtype=bool)
                group = self._groups[key] = Group(
                    np.flatnonzero(on), self._variances, math.sqrt(self._max_d2)
                )
            members = np.flatnonzero(which.reshape(-1) == p)
            slots[members] = group.ids.extend(members + n0) + np.arange(len(members))
            group.add_many(values[members][:, group.active])
        self._slot.extend(slots)
        if self._separated is not None:
            for i in range(n0, self.n_experiences):
                self._goal_changed(i)
        source, target, motor, time, link_counts = links
        self._src.extend(source)
        self._dst.extend(target)
        self._motor.extend(motor)
        self._time.extend(time)
        self._link_counts.extend(link_counts)
        self._chains.stale()  # rebuilt when a link is next grounded (a load need not pay)
        self._link_version += 1
        for ref in self._readers:
            log = ref()
            if log is not None:
                log.reloaded = True

    # --- the equations, applied -------------------------------------------------------------------

    def recognised(self, features: Mapping[str, Any]) -> int | None:
        """The experience Eq. 1 recognises ``features`` as with a uniform prior (the best match, if
        it reaches E_t), or ``None``; nothing changes. Flags ``features`` does not name are false."""
        full = {name: False for name in self.sensor.flags} | dict(features)
        flags, values = self.sensor.encode(full)
        return self._recognise(flags, values, stay=False)

    def _recognise(
        self,
        flags: tuple[bool, ...],
        values: NDArray[np.float64],
        separate: GoalLike | None = None,
        sensation: Mapping[str, Any] | None = None,
        stay: bool = True,
    ) -> int | None:
        """Eq. 1 over the experiences with the same flags; the best if its score reaches E_t: the
        least d² = Σ_g ν_g (s_g − e_g)², matching when d² ≤ ln(prior / E_t). With the transition
        prior (and ``stay``), staying is weighed against moving (see the code)."""
        group = self._groups.get(flags)
        if group is None:
            return None
        if separate is not None:
            target = as_goal(separate)
            wanted = target(sensation) if sensation is not None else False
            allowed = self._goal_mask(target)[group.ids.view] == wanted
            if not allowed.any():
                return None
        else:
            allowed = None
        if group.active.size == 0:
            return int(group.ids.view[0 if allowed is None else int(np.argmax(allowed))])
        compared = values if group.everything else values[group.active]
        slots = group.candidates(compared)
        d2 = group.squared_distances(compared, slots)
        if allowed is not None:
            d2 = np.where(allowed if slots is None else allowed[slots], d2, np.inf)
        if d2.size == 0:
            return None  # nothing within one radius
        best = int(d2.argmin())
        if d2[best] > self._max_d2:
            return None  # E_t: no known experience matches
        best_slot = best if slots is None else int(slots[best])
        j = int(group.ids.view[best_slot])
        if j == self._current or not stay:
            return j  # the best match is where the robot is: it stays, whatever the prior
        if self._transition_prior and self._chained and self._current is not None:
            # Table 4's prior read as P(e_j,t | e_i,t−1): p to stay in the current experience, 1 − p
            # to move to another; among the matches the current wins while p·L_cur ≥ (1 − p)·L_best
            slot = int(self._slot.view[self._current])
            if slot < group.ids.size and group.ids.view[slot] == self._current:
                # the current's d² as compared above; not a candidate means beyond the radius
                at = slot if slots is None else int(np.searchsorted(slots, slot))
                if at < d2.size and (slots is None or slots[at] == slot) and d2[at] <= self._max_d2:
                    p = self.params.experience_prior
                    if p * math.exp(-d2[at]) >= (1.0 - p) * math.exp(-d2[best]):
                        self._held = True
                        return self._current
        return j

    def _goal_mask(self, target: Goal) -> NDArray[np.bool_]:
        """Which experiences satisfy ``target``: computed once per goal, then kept up to date as
        experiences are added and consolidated (one predicate call per change, not N per frame)."""
        if self._separated is None or self._separated.goal is not target:
            self._separated = KeptMask(target, self.columns())
        return self._separated.view

    def _goal_changed(self, i: int) -> None:
        if self._separated is not None:
            self._separated.update(i, self.features(i))

    def _add_experience(self, flags: tuple[bool, ...], values: NDArray[np.float64], count: int) -> int:
        group = self._groups.get(flags)
        if group is None:
            on = np.array([g < 0 or flags[g] for g in self._gate], dtype=bool)
            group = self._groups[flags] = Group(np.flatnonzero(on), self._variances, math.sqrt(self._max_d2))
        i = self._counts.append(count)
        self._chains.add_experience()
        self._flags.append(flags)
        self._values.append(values)
        self._slot.append(group.ids.append(i))
        group.add(values[group.active])
        self._goal_changed(i)
        if self._readers:
            self._logged("moved", i)
        return i

    def _consolidate(
        self, j: int, flags: tuple[bool, ...], values: NDArray[np.float64], move: bool = True
    ) -> None:
        """Eq. 2: n ← n + 1; e_g ← e_g + (s_g − e_g)/n (active elements; without ``move``, n only)."""
        counts = self._counts.view
        n = int(counts[j]) + 1
        counts[j] = n
        if not move:
            return
        group = self._groups[flags]
        slot = int(self._slot.view[j])
        centre, row = group.centres.view[slot], self._values.view[j]
        for g, a in enumerate(group.active_list):  # element by element: a few values, no arrays
            e = float(centre[g])
            centre[g] = row[a] = e + (float(values[a]) - e) / n
        group.moved(slot)
        self._goal_changed(j)
        if self._readers:
            self._logged("moved", j)

    def _ground_link(self, i: int, j: int, motor: NDArray[np.float64], frames: int) -> int:
        """Eq. 3–4: consolidate the most similar i→j link above L_t, else add a new one."""
        existing = self._links_between(i, j)
        if existing:
            motors = self._motor.view
            first = existing[0]
            rows = motors[first : first + 1] if len(existing) == 1 else motors[existing]
            sim = np.exp(-weighted_squared_distance(rows, motor, self._motor_weights))  # Eq. 3
            best = int(sim.argmax())
            if sim[best] >= self.params.link_threshold:
                k = existing[best]
                counts = self._link_counts.view
                n = int(counts[k]) + 1
                counts[k] = n
                row = motors[k]
                for e, m in enumerate(motor.tolist()):
                    mean = float(row[e])
                    row[e] = mean + (m - mean) / n
                t = float(self._time.view[k])
                self._time.view[k] = t + (frames - t) / n
                self._link_version += 1
                if self._readers:
                    self._logged("touched", i)
                return k
        return self._new_link(i, j, motor, float(frames), 1)

    def _new_link(self, i: int, j: int, motor: NDArray[np.float64], time: float, count: int) -> int:
        self._chains.ensure(self._src.view, self.n_experiences)  # the links so far, before this one
        k = self._src.append(i)
        self._dst.append(j)
        self._motor.append(motor)
        self._time.append(time)
        self._link_counts.append(count)
        self._chains.add_link(k, i)
        self._link_version += 1
        if self._readers:
            self._logged("touched", i)
        return k

    def _links_between(self, i: int, j: int) -> list[int]:
        """The ids of the links from ``i`` to ``j``, ascending (Eq. 3's candidates)."""
        self._chains.ensure(self._src.view, self.n_experiences)
        return self._chains.between(i, j, self._dst.view)

    def _mean_motor(self) -> NDArray[np.float64]:
        """The mean motor over the frames since the current experience was entered (or restarted)."""
        return np.array([v / self._frames for v in self._motor_sum])

    def _enter(self, j: int) -> None:
        self._current = j
        self._frames = 0
        self._motor_sum = [0.0] * len(self._motor_sum)
