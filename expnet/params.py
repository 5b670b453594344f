"""All parameters of the EN and the Pioneer behaviours in one frozen object.

Table 4 of the paper, Table 3's speeds (with the translational speed corrected, see DESIGN §3), and the
parameters the paper leaves open (failure time, planning tolerance). Loadable from TOML.
"""

from __future__ import annotations

import dataclasses
import sys
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from expnet.errors import ExpnetError
from expnet.validate import is_finite, shorten

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib


class ParamsError(ExpnetError, ValueError):
    """A parameter file or value is invalid."""


CHOICES = {"motor_source": ("commanded", "measured")}


@dataclass(frozen=True)
class Params:
    """Parameters of the Experience Network and the Pioneer's behaviours.

    Attributes:
        position_variance: Table 4's experience positional variance σ_p, px². Eq. 1 uses ν = 1/σ_p.
        v_variance: Table 4's link translational-velocity variance σ_t, (mm/s)².
        w_variance: Table 4's link rotational-velocity variance σ_r, (deg/s)².
        feature_hue: Table 4's feature detection hue F_hue, degrees on a 0–360 wheel.
        min_feature_size: Table 4's minimum feature size F_min, pixels.
        experience_prior: Table 4's prior P(e_j, t | e_i, t−1), the same for every candidate.
        experience_threshold: Table 4's experience similarity threshold E_t.
        link_threshold: Table 4's link similarity threshold L_t.
        experience_timeout_s: Table 4's experience timeout E_timeout, seconds.
        frame_rate_hz: the constant update rate assumed for link times (§3.2.2).
        forward_speed: Table 3's translational speed, mm/s. The paper prints 10; we take 100 (DESIGN §3).
        turn_speed: Table 3's rotational speed, deg/s.
        failure_time: cost in frames of an outcome with no path to the goal (our assumption, §3).
        plan_tolerance: value iteration stops when no time to goal changes by more than this, frames.
        plan_max_sweeps: upper bound on value-iteration sweeps.
        motor_source: what links ground: ``"commanded"`` (v, w) or ``"measured"`` (encoders). Ours.
        restart_links: restart a link's timing when E_timeout brings another action. Ours.
        separate_goal: keep the behaviour's goal apart in recognition (small goal boxes). Ours.
        explore_after_stall: explore after a followed action stalls for E_timeout. Ours.

    The last four are our choices where the paper is silent or its literal reading fails (README,
    "Where we differ"); ``False`` / ``"measured"`` give the literal reading.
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
    explore_after_stall: bool = True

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
        positive = (
            "position_variance",
            "v_variance",
            "w_variance",
            "experience_prior",
            "experience_timeout_s",
            "frame_rate_hz",
            "forward_speed",
            "turn_speed",
            "failure_time",
            "plan_tolerance",
            "plan_max_sweeps",
        )
        for name in positive:
            if getattr(self, name) <= 0:
                raise ParamsError(f"parameter {name!r} must be > 0, got {getattr(self, name)!r}")
        for name in ("experience_prior", "experience_threshold", "link_threshold"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ParamsError(f"parameter {name!r} must lie in [0, 1], got {getattr(self, name)}")
        if not 0.0 <= self.feature_hue < 360.0:
            raise ParamsError(f"parameter 'feature_hue' must lie in [0, 360), got {self.feature_hue}")
        if self.min_feature_size < 1:
            raise ParamsError(f"parameter 'min_feature_size' must be >= 1, got {self.min_feature_size}")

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
        """A copy with some parameters changed (validated like any other)."""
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
