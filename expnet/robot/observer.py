"""``Observer``: what watches a run frame by frame (a recording, a video), without changing it.

The protocols' loops (``studies/protocol.py``, ``live.py``) call an observer, when they are given
one, at the start of each run or trial, at every frame after the command is chosen, and at the end.
An observer reads; it never draws from a generator or changes the agent, so the results are the
same with it and without it. With none (the default) a loop pays one ``is None`` test per frame.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from expnet.robot.agent import Agent, Perceived
    from expnet.robot.control import Command


class Observer(Protocol):
    def start(self, name: str, agent: Agent, world: Any | None) -> None:
        """A run or trial called ``name`` begins; ``world`` is the simulated world, if any."""
        ...

    def frame(self, seen: Perceived, command: Command) -> None:
        """One frame: what the agent perceived and the command chosen for it."""
        ...

    def end(self) -> None:
        """The run or trial is over."""
        ...
