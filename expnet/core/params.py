"""Every parameter of a run in one frozen object: the EN's, perception's, the simulated robot's,
the protocols' and the baseline's.

Table 4 of the paper, Table 3's speeds (the translational one corrected, docs/design.md), the
parameters the paper leaves open (failure time, planning tolerance), and every number of our own
that changes a result. Loadable from TOML; written into every result file.
"""

from __future__ import annotations

import dataclasses
import sys
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from expnet.core.errors import ExpnetError
from expnet.core.validate import is_finite, shorten

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib


class ParamsError(ExpnetError, ValueError):
    """A parameter file or value is invalid."""


CHOICES = {
    "motor_source": ("commanded", "measured"),
    "recognition_prior": ("uniform", "transition"),
    "unseen_share": ("prior", "good-turing"),
    "p_goal_unseen": ("every step", "first step", "none"),
    "avoid_handover": ("hold", "steer"),
    "avoid_turn_until": ("clear", "slow"),
    "collision_count": ("head-on", "front"),
}
POSITIVE = {
    "position_variance", "v_variance", "w_variance", "experience_prior", "experience_timeout_s",
    "frame_rate_hz", "forward_speed", "turn_speed", "failure_time", "plan_tolerance", "plan_max_sweeps",
    "hue_tolerance", "max_speed_mm_s", "max_turn_deg_s", "place_min_m", "arena_start_half_m",
    "collision_merge_s", "carry_min_s", "wander_min_frames", "avoid_sector_deg", "avoid_stop_m", "avoid_turn_deg_s",
    "avoid_clear_sector_deg", "avoid_clear_m", "q_cell_px",
}  # fmt: skip
NON_NEGATIVE = {"unseen_outcomes"}
RANGES = {
    "experience_prior": (0.0, 1.0),
    "experience_threshold": (0.0, 1.0),
    "link_threshold": (0.0, 1.0),
    "min_feature_size": (1, 2**31),
    "hue_tolerance": (0.0, 180.0),
    "min_saturation": (0, 255),
    "min_value": (0, 255),
    "max_held_frames": (0, 2**31),
    "camera_noise": (0.0, 255.0),
    "laser_noise_m": (0.0, 10.0),
    "encoder_noise_v": (0.0, 1e4),
    "encoder_noise_w": (0.0, 1e4),
    "arena_start_min_m": (0.0, 100.0),
    "avoid_hold_frames": (0, 2**31),
    "q_epsilon": (0.0, 1.0),
    "q_alpha": (0.0, 1.0),
}
ADDED = {
    "avoid_handover": "hold",
    "avoid_turn_until": "clear",
    "object_anchored": False,
    "collision_count": "front",
}
"""Parameters added in 0.15, with what a file written before them meant (its collisions counted
every front contact): a results file without them is read with these."""
ORDERED: tuple[tuple[str, str], ...] = (("place_min_m", "place_max_m"), ("wander_min_frames", "wander_max_frames"),
           ("avoid_stop_m", "avoid_slow_m"), ("arena_start_min_m", "arena_start_half_m"))  # fmt: skip


@dataclass(frozen=True)
class Params:
    """Every number and choice that changes a result, in one frozen object (printed into every result).

    **The EN** (Table 4 of the paper, Table 3's speeds):

    Attributes:
        position_variance: Table 4's experience positional variance σ_p, px². Eq. 1 uses ν = 1/σ_p.
        v_variance: Table 4's link translational-velocity variance σ_t, (mm/s)².
        w_variance: Table 4's link rotational-velocity variance σ_r, (deg/s)².
        feature_hue: Table 4's feature detection hue F_hue, degrees on a 0–360 wheel.
        min_feature_size: Table 4's minimum feature size F_min, pixels.
        experience_prior: Table 4's prior P(e_j, t | e_i, t−1); how Eq. 1 reads it is
            ``recognition_prior`` (by default, P to stay in the current experience).
        experience_threshold: Table 4's experience similarity threshold E_t.
        link_threshold: Table 4's link similarity threshold L_t.
        experience_timeout_s: Table 4's experience timeout E_timeout, seconds.
        frame_rate_hz: the constant update rate assumed for link times (§3.2.2).
        forward_speed: Table 3's translational speed, mm/s. The paper prints 10; we take 100
            (docs/design.md, "Table 3's speed").
        turn_speed: Table 3's rotational speed, deg/s.
        failure_time: cost in frames of an outcome with no path to the goal (ours; the paper is silent).
        plan_tolerance: value iteration stops when no time to goal changes by more than this, frames.
        plan_max_sweeps: upper bound on value-iteration sweeps, on policy-iteration steps (past
            it, value iteration takes over) and on Eq. 8's sweeps where its solve fails.
        motor_source: what links ground: ``"commanded"`` (v, w) or ``"measured"`` (encoders). Ours.
        restart_links: restart a link's timing when E_timeout brings another action. Ours.
        separate_goal: keep the behaviour's goal apart in recognition (small goal boxes). Ours.
        explore_after_stall: explore after a followed action stalls for E_timeout. Ours; off by
            default since 0.3: the stall and unseen outcomes below make it unnecessary (docs/paper.md).
        recognition_prior: how Eq. 1's prior is read. ``"uniform"``: the same P for every candidate.
            ``"transition"``: Table 4 writes it P(e_i,t | e_i,t−1): P to stay in the current
            experience, 1 − P to move to another. E_t still decides whether any experience matches;
            among the matches the current one wins while P · L_current ≥ (1 − P) · L_best (with
            P = 0.9, whenever it still matches), so noise at a boundary no longer flickers.
        unseen_outcomes: a weight, in traversals, that Eq. 6 keeps for outcomes of an action not
            seen yet; such an outcome reaches no goal and costs ``failure_time``. 0: the paper's
            Eq. 6, whose P(goal) counts no failure (it is 1 wherever every loop reaches the goal).
        unseen_share: how Eq. 6's share for unseen outcomes is estimated. ``"prior"``: the weight
            ``unseen_outcomes`` (traversals) against each action's traversals, a share of 1/(n + 1)
            after n traversals that repeated. ``"good-turing"``: the Good–Turing missing mass, the
            share of the action's traversals whose outcome was seen only once (0 once every
            outcome repeated; ``unseen_outcomes`` is then unused).
        p_goal_unseen: where Eq. 8's P(goal) counts the unseen share as a failure. ``"every
            step"``: at every step of the path (0.4), so the shares multiply along it; ``"first
            step"``: only for the action about to be taken, Eq. 8's sum from its outcomes on being
            over the outcomes seen (the behaviour draws again at every experience on the way, so a
            share counted at every step would count each later draw twice); ``"none"``: Eq. 8 with
            the paper's Eq. 6 throughout. Eq. 5's time keeps the unseen share's cost F in all three.
        consolidate_held: whether Eq. 2 also consolidates the current experience when the
            transition prior holds it against a nearer match (0.3–0.4: true). ``False``: such a
            frame counts as a visit (n + 1) but does not move the centre, which the sensation does
            not resemble best; with ``True`` the centres of held experiences drift towards their
            neighbours (3–7 pairs of experiences within 10 px in a study-1 network, none with the
            uniform prior). Ours.
        unseen_in_time: whether Eq. 5's time counts the unseen share (at F each). ``False``: Eq. 5
            over the outcomes seen (the paper's Eq. 6), the unseen share left to P(goal).
        goal_centre: a goal with a centre (a box) also counts the experience that Eq. 1 would
            recognise its centre as among its goal experiences, so that a network grounded for
            another goal plans towards the new one at once; the run still ends only inside the
            goal. Ours.
        stall_outcomes: an E_timeout without a change of experience is an outcome of the action
            that ran: a link from the experience to itself, its time the frames it ran (Eq. 3–4
            ground it like any other), so that an action that stalls costs what it costs.

    These are our choices where the paper is silent or its literal reading fails (docs/paper.md,
    "Where we differ"); ``examples/literal.toml`` gives the literal reading. The recognition prior's default,
    ``"transition"``, is Table 4's own P(e_i,t | e_i,t−1).

    **Perception** (the colour blob, §3.2.1):

    Attributes:
        hue_tolerance: accepted distance from ``feature_hue``, degrees (either side).
        min_saturation: least saturation of a feature pixel, 0–255 (grey floor pixels never count).
        min_value: least value (brightness) of a feature pixel, 0–255.

    **The agent's fault handling** (frames from a real robot):

    Attributes:
        max_held_frames: dropped camera frames in a row that hold the last view; one more is refused.
        max_speed_mm_s, max_turn_deg_s: an encoder reading beyond these is a glitch (the Pioneer 3-DX
            tops out at 1.2 m/s and 300 deg/s).

    **The simulated sensors' noise**:

    Attributes:
        camera_noise: per-pixel σ of the camera image, 8-bit levels.
        laser_noise_m: σ of each laser range, m.
        encoder_noise_v, encoder_noise_w: σ of the encoders' v (mm/s) and w (deg/s).

    **The experimenter and the arena** (§3.3):

    Attributes:
        place_min_m, place_max_m: the object is placed this far ahead of the axle, m.
        arena_start_half_m: study 3's robot starts at x, y drawn from ±this, m.
        arena_start_min_m: ... and at least this far from the object at the centre, m.
        collision_merge_s: front-on contacts less than this apart are one collision, s.
        carry_min_s: study 3 counts a carry when the break-beam stays on (gaps shorter than
            ``collision_merge_s`` bridged) for at least this long, s. An object crossing the beam
            without being held breaks it for ~0.8 s at ``forward_speed`` (0.08 m from the beam's
            reach to the gripper's back plate); 2 s is held against the back plate, pushed along.

    **Study 3's wander and laser wall avoidance** (§3.3.3; the paper gives no numbers):

    Attributes:
        wander_turn: the wander's turn rate, deg/s (it drives at ``forward_speed``).
        wander_min_frames, wander_max_frames: frames between its changes of direction, drawn
            from [min, max).
        avoid_sector_deg: the laser looks for walls over ± this ahead, degrees.
        avoid_slow_m, avoid_stop_m: the speed falls from full at ``slow`` to 0 at ``stop``, m; a
            wall nearer than ``slow`` starts a turn away.
        avoid_turn_deg_s: the turn away from a wall, deg/s.
        avoid_clear_sector_deg, avoid_clear_m: the turn lasts until ± this sector is free out to
            this range.
        avoid_hold_frames: after a turn away from a wall, the wander drives on this long before
            the EN may steer again.
        avoid_handover: who steers after and during a turn away from a wall, the paper silent:
            ``"hold"``, the wander for ``avoid_hold_frames``; ``"steer"``, the EN at once, the laser
            keeping priority only over a turn of the EN's towards the nearer wall.
        avoid_turn_until: when a turn away from a wall ends: ``"clear"``, once ±
            ``avoid_clear_sector_deg`` ahead is free to ``avoid_clear_m``; ``"slow"``, once the
            nearest wall within ± ``avoid_sector_deg`` is beyond ``avoid_slow_m``.
        object_anchored: study 3's object held where it stands (too heavy to push), a reading
            the factorial of study 3 measures; the paper's object could be pushed.
        collision_count: what study 3 counts as a collision: ``"head-on"``, a contact met face to
            face (its normal within 45° of the heading; Fig. 10 counts "front on" collisions), or
            ``"front"``, any contact of the robot's front, the paddles' outer faces too (before 0.15).

    **The Q-learning baseline**:

    Attributes:
        q_epsilon: its exploration rate ε.
        q_alpha: its learning rate α.
        q_cell_px: the grid cell of its state discretisation, px.
    """

    position_variance: float = 2000.0
    v_variance: float = 750.0
    w_variance: float = 1.5
    feature_hue: float = 214.0
    min_feature_size: int = 500
    experience_prior: float = 0.9
    experience_threshold: float = 0.5
    link_threshold: float = 0.5
    experience_timeout_s: float = 5.0
    frame_rate_hz: float = 10.0
    forward_speed: float = 100.0
    turn_speed: float = 5.0
    failure_time: float = 600.0
    plan_tolerance: float = 1e-6
    plan_max_sweeps: int = 100_000
    motor_source: str = "commanded"
    restart_links: bool = True
    separate_goal: bool = True
    explore_after_stall: bool = False
    recognition_prior: str = "transition"
    unseen_outcomes: float = 1.0
    unseen_share: str = "prior"
    p_goal_unseen: str = "first step"
    goal_centre: bool = True
    unseen_in_time: bool = False
    consolidate_held: bool = False
    stall_outcomes: bool = True
    # perception
    hue_tolerance: float = 14.0
    min_saturation: int = 90
    min_value: int = 40
    # the agent's fault handling
    max_held_frames: int = 10
    max_speed_mm_s: float = 1500.0
    max_turn_deg_s: float = 400.0
    # sensor noise (simulation)
    camera_noise: float = 4.0
    laser_noise_m: float = 0.01
    encoder_noise_v: float = 2.0
    encoder_noise_w: float = 0.2
    # the experimenter and the arena
    place_min_m: float = 0.4
    place_max_m: float = 1.6
    arena_start_half_m: float = 0.9
    arena_start_min_m: float = 0.6
    collision_merge_s: float = 1.0
    carry_min_s: float = 2.0
    # study 3's wander and wall avoidance
    wander_turn: float = 5.0
    wander_min_frames: int = 20
    wander_max_frames: int = 60
    avoid_sector_deg: float = 70.0
    avoid_slow_m: float = 0.6
    avoid_stop_m: float = 0.3
    avoid_turn_deg_s: float = 25.0
    avoid_clear_sector_deg: float = 15.0
    avoid_clear_m: float = 1.5
    avoid_hold_frames: int = 20
    avoid_handover: str = "hold"
    avoid_turn_until: str = "clear"
    object_anchored: bool = False
    collision_count: str = "head-on"
    # the Q-learning baseline
    q_epsilon: float = 0.1
    q_alpha: float = 0.3
    q_cell_px: int = 40

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.type in ("bool", bool):
                if not isinstance(value, bool):
                    raise ParamsError(f"parameter {f.name!r} must be true or false, got {value!r}")
                continue
            if f.type in ("str", str):
                if value not in CHOICES[f.name]:
                    raise ParamsError(f"parameter {f.name!r} must be one of {CHOICES[f.name]}, got {value!r}")
                continue
            kind = int if f.type in ("int", int) else float
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParamsError(f"parameter {f.name!r} must be a number, got {shorten(value)}")
            if not is_finite(value):
                raise ParamsError(f"parameter {f.name!r} must be finite, got {shorten(value)}")
            if kind is int and not float(value).is_integer():
                raise ParamsError(f"parameter {f.name!r} must be an integer, got {value!r}")
            object.__setattr__(self, f.name, kind(value))
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in POSITIVE and value <= 0:
                raise ParamsError(f"parameter {f.name!r} must be > 0, got {value!r}")
            if f.name in NON_NEGATIVE and value < 0:
                raise ParamsError(f"parameter {f.name!r} must be >= 0, got {value!r}")
            if f.name in RANGES:
                lo, hi = RANGES[f.name]
                if not lo <= value <= hi:
                    raise ParamsError(f"parameter {f.name!r} must lie in [{lo:g}, {hi:g}], got {value}")
        if not 0.0 <= self.feature_hue < 360.0:
            raise ParamsError(f"parameter 'feature_hue' must lie in [0, 360), got {self.feature_hue}")
        for low, high in ORDERED:
            a, b = getattr(self, low), getattr(self, high)
            if a >= b:
                raise ParamsError(f"parameter {low!r} must be less than {high!r}, got {a} and {b}")

    @property
    def timeout_frames(self) -> int:
        """E_timeout in frames (50 at 5 s and 10 Hz)."""
        return round(self.experience_timeout_s * self.frame_rate_hz)

    @property
    def actions(self) -> tuple[tuple[float, float], ...]:
        """Table 3's exploration actions as (v mm/s, w deg/s): forward, backward, left, right."""
        v, w = self.forward_speed, self.turn_speed
        return ((v, 0.0), (-v, 0.0), (0.0, w), (0.0, -w))

    def to_dict(self) -> dict[str, float | int | bool | str]:
        """The parameters as a plain mapping, the form written into every result file."""
        return dataclasses.asdict(self)

    def replace(self, **changes: Any) -> Params:
        """A copy with some parameters changed (validated like any other).

        Examples:
            >>> Params().replace(forward_speed=50.0).forward_speed
            50.0
            >>> Params().replace(forward_speed=-1.0)
            Traceback (most recent call last):
            ...
            expnet.core.params.ParamsError: parameter 'forward_speed' must be > 0, got -1.0
        """
        unknown = sorted(set(changes) - {f.name for f in fields(self)})
        if unknown:
            raise ParamsError(f"unknown parameter {unknown[0]!r}")
        return dataclasses.replace(self, **changes)

    @classmethod
    def from_dict(cls, data: Any, *, where: str = "parameters") -> Params:
        """Parameters from a mapping; missing keys take their defaults, unknown keys are refused."""
        if not isinstance(data, dict):
            raise ParamsError(f"{where}: expected a table of parameters, got {type(data).__name__}")
        try:
            return cls().replace(**data)
        except ParamsError as err:
            raise ParamsError(f"{where}: {err}") from None
        except TypeError as err:  # non-string keys
            raise ParamsError(f"{where}: {err}") from None

    def with_settings(self, settings: list[str]) -> Params:
        """These parameters with ``KEY=VALUE`` settings applied in order (``--set``): a value is read
        as TOML (``0.5``, ``20``, ``true``, ``"hold"``), else as a string (``steer``)."""
        changed: dict[str, Any] = {}
        for text in settings:
            key, sep, value = text.partition("=")
            key = key.strip()
            if not sep or not key:
                raise ParamsError(f"--set {text!r}: expected KEY=VALUE, e.g. avoid_handover=steer")
            try:
                changed[key] = tomllib.loads(f"v = {value.strip()}")["v"]
            except tomllib.TOMLDecodeError:
                changed[key] = value.strip()
        try:
            return self.replace(**changed)
        except ParamsError as err:
            raise ParamsError(f"--set: {err}") from None

    @classmethod
    def from_toml(cls, path: str | Path) -> Params:
        """Parameters from a TOML file of ``name = value`` lines (optionally under ``[params]``)."""
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise ParamsError(f"{path}: no such parameter file") from None
        except (OSError, UnicodeDecodeError) as err:
            raise ParamsError(f"{path}: cannot read parameter file ({err})") from None
        except tomllib.TOMLDecodeError as err:
            raise ParamsError(f"{path}: not valid TOML ({err})") from None
        if set(data) == {"params"}:
            data = data["params"]
        return cls.from_dict(data, where=str(path))
