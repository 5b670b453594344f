"""Study 3's wander with laser wall avoidance (§3.3.3): a controller that owns its state.

The wander drives forward at ``forward_speed`` while turning left and right at random intervals.
While the object is in view it may hand the steering to another controller (the EN, the
Q-learner); the laser's wall avoidance overrides both near a wall. The paper gives no numbers for
either behaviour: they are ``Params`` (``wander_*``, ``avoid_*``).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from expnet.core.params import Params
from expnet.robot.control import Command, Controller

if TYPE_CHECKING:
    from expnet.robot.agent import Perceived


def sectors(
    angles: NDArray[np.float64], p: Params
) -> tuple[NDArray[np.bool_], NDArray[np.bool_], NDArray[np.bool_]]:
    """The rays of the sector ahead (±``avoid_sector_deg``), and of its left and right halves."""
    front = np.abs(angles) <= math.radians(p.avoid_sector_deg)
    return front, front & (angles > 0), front & (angles < 0)


def avoid_walls(
    scan: NDArray[np.float64],
    angles: NDArray[np.float64],
    p: Params,
    masks: tuple[NDArray[np.bool_], NDArray[np.bool_], NDArray[np.bool_]] | None = None,
) -> tuple[float, float]:
    """(speed factor in [0, 1], turn in deg/s) away from the nearest wall ahead; (1, 0) when clear.

    The nearest range within ±``avoid_sector_deg`` sets the speed: 1 beyond ``avoid_slow_m``, 0 at
    ``avoid_stop_m``. The turn goes towards the side (left: angle > 0) whose half-sector has more room.
    ``masks`` are ``sectors(angles, p)``, made once by a caller that reads many scans.
    """
    front, left, right = masks if masks is not None else sectors(angles, p)
    nearest = float(scan[front].min())
    if nearest >= p.avoid_slow_m:
        return 1.0, 0.0
    factor = min(1.0, max(0.0, (nearest - p.avoid_stop_m) / (p.avoid_slow_m - p.avoid_stop_m)))
    left_room = float(scan[left].mean())
    right_room = float(scan[right].mean())
    return factor, p.avoid_turn_deg_s if left_room >= right_room else -p.avoid_turn_deg_s


class Wander:
    """Wander with wall avoidance, steered by ``steer`` while the object is in view.

    Args:
        rng: draws the wander's changes of direction.
        params: speeds and the ``wander_*`` and ``avoid_*`` numbers.
        angles: the laser's ray angles, radians (left positive), matching each frame's scan.
        steer: the controller that steers while the object is seen, or ``None`` (wander only).

    A turn away from a wall lasts until the way ahead is clear (``avoid_turn_until``); with the
    ``"hold"`` hand-over the wander then drives on for ``avoid_hold_frames`` before ``steer`` may
    steer again (or it would steer straight back); with ``"steer"``, ``steer`` steers throughout,
    but never towards the nearer wall while one is within ``avoid_slow_m`` ahead: there the
    laser's turn stands. A turn from ``steer`` or the laser sets the wander's own direction (a
    smooth hand-over).
    """

    def __init__(
        self,
        rng: np.random.Generator,
        params: Params,
        angles: NDArray[np.float64],
        steer: Controller | None = None,
    ) -> None:
        self.rng = rng
        self.params = params
        self.angles = angles
        self.steer = steer
        self.direction = 0  # the wander's turn: −1 right, 0 straight (before the first draw), 1 left
        self.avoiding = 0  # the direction of a wall-avoiding turn in progress, or 0
        self.hold = 0  # frames left in which ``steer`` may not steer (just turned away from a wall)
        self._left = 0  # frames until the wander's next change of direction
        self._was_seen = False
        self._ahead = np.abs(angles) <= math.radians(params.avoid_clear_sector_deg)
        self._sectors = sectors(angles, params)

    def begin(self) -> None:
        self._was_seen = False

    def reached(self, seen: Perceived) -> bool:
        return False  # a trial runs for its duration

    def end(self, reached: bool | None) -> None:
        pass

    def _influence(self, w: float) -> None:
        if w != 0.0:
            self.direction = 1 if w > 0 else -1

    def _wander(self) -> tuple[float, float]:
        if self._left <= 0:
            self.direction = -self.direction if self.direction else int(self.rng.choice((-1, 1)))
            self._left = int(self.rng.integers(self.params.wander_min_frames, self.params.wander_max_frames))
        self._left -= 1
        return self.params.forward_speed, self.direction * self.params.wander_turn

    def command(self, seen: Perceived) -> Command:
        p, scan = self.params, seen.frame.scan
        detected = bool(seen.sensation["detected"])
        steered: Command | None = None
        if self.steer is not None:
            if detected:
                steered = self.steer.command(seen)
            elif self._was_seen:  # study 3's goal, the object out of view: the steering's episode ends
                self.steer.reached(seen)  # on this frame (a policy learns from where it ended)
                self.steer.end(True)
        self._was_seen = detected
        factor, away = avoid_walls(scan, self.angles, p, self._sectors)
        held = False
        if self.hold > 0:
            self.hold -= 1
            held, steered = steered is not None, None  # drive away from the wall first
        if steered is not None:
            (v, w), mode = steered.motor, steered.mode
            self._influence(w)
        else:
            (v, w), mode = self._wander(), "hold" if held else "wander"
        if self.avoiding:
            if self._clear(scan, away):
                self.avoiding = 0  # facing open floor again
                self.hold = p.avoid_hold_frames if p.avoid_handover == "hold" else 0
        elif away != 0.0:
            self.avoiding = 1 if away > 0 else -1
        if p.avoid_handover == "steer" and steered is not None and self._away_from_wall(w, away):
            v = v * factor if v > 0 else v  # the steering turns away from the wall, or none is near
        elif self.avoiding:
            self._influence(self.avoiding)
            w = self.avoiding * p.avoid_turn_deg_s
            v = v * factor if v > 0 else v
            mode = "avoid"
        return Command((float(v), float(w)), mode)

    def _clear(self, scan: NDArray[np.float64], away: float) -> bool:
        """Whether a turn away from a wall is over (``avoid_turn_until``)."""
        if self.params.avoid_turn_until == "slow":
            return away == 0.0  # nothing within avoid_slow_m of the sector ahead
        return float(scan[self._ahead].min()) >= self.params.avoid_clear_m

    def _away_from_wall(self, w: float, away: float) -> bool:
        """Whether a steering turn ``w`` may stand beside the laser (the ``"steer"`` hand-over): no
        wall is near ahead, or the turn goes the laser's way, away from the nearer wall."""
        if away == 0.0 and not self.avoiding:
            return True
        direction = self.avoiding or (1 if away > 0 else -1)
        return w * direction > 0
