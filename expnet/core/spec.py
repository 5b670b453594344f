"""Element specifications: what an experience and a link are made of.

An experience (the paper's e_i = ⟨p, h, n⟩) is a set of *flags* (boolean elements that must be equal for
two experiences to be the same) and *continuous* elements compared by Gaussian similarity (Eq. 1).
A continuous element may be *gated* by a flag: it is compared, consolidated and stored only while that
flag is true (the blob's x and y mean nothing when no blob is detected). A link (l_i = ⟨m, t, n⟩) holds
continuous motor elements compared by Eq. 3.

The network is generic over these specs, so other sensors fit without code changes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from expnet.core.errors import ExpnetError
from expnet.core.params import Params
from expnet.core.validate import is_finite, shorten


class SpecError(ExpnetError, ValueError):
    """A spec is malformed, or a sensation or motor does not fit its spec."""


@dataclass(frozen=True)
class Continuous:
    """A continuous element compared with exp(−(a − b)² / variance).

    Attributes:
        name: the element's key in a sensation or motor mapping.
        variance: σ² of Table 4; Eq. 1's ν is 1/σ².
        gate: the name of a flag that must be true for this element to count, or ``None``.
    """

    name: str
    variance: float
    gate: str | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.variance) and self.variance > 0):
            raise SpecError(f"element {self.name!r}: variance must be > 0, got {self.variance!r}")


@dataclass(frozen=True)
class SensorSpec:
    """The elements of an experience: flags first, then continuous elements."""

    flags: tuple[str, ...]
    continuous: tuple[Continuous, ...]
    _gates: tuple[int, ...] = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        names = list(self.flags) + [c.name for c in self.continuous]
        if len(set(names)) != len(names):
            raise SpecError(f"element names must be unique, got {names}")
        for c in self.continuous:
            if c.gate is not None and c.gate not in self.flags:
                raise SpecError(f"element {c.name!r} is gated by {c.gate!r}, which is not a flag")
        gates = tuple(-1 if c.gate is None else self.flags.index(c.gate) for c in self.continuous)
        object.__setattr__(self, "_gates", gates)

    @property
    def names(self) -> tuple[str, ...]:
        return self.flags + tuple(c.name for c in self.continuous)

    @property
    def variances(self) -> NDArray[np.float64]:
        return np.array([c.variance for c in self.continuous], dtype=np.float64)

    @property
    def gate_index(self) -> NDArray[np.intp]:
        """For each continuous element, the index of its gating flag, or −1 when ungated."""
        return np.array(self._gates, dtype=np.intp)

    def encode(self, sensation: Mapping[str, Any]) -> tuple[tuple[bool, ...], NDArray[np.float64]]:
        """Split a sensation mapping into its flags and its continuous values.

        Continuous values whose gate is false become NaN (they carry no information). Refuses missing
        elements, non-boolean flags and non-finite values of active elements.
        """
        if type(sensation) is not dict and not isinstance(sensation, Mapping):
            raise SpecError(f"a sensation must be a mapping of {list(self.names)}, got {sensation!r}")
        try:
            raw_flags = [sensation[f] for f in self.flags]
            raw_values = [sensation[c.name] for c in self.continuous]
        except KeyError as err:
            raise SpecError(f"sensation lacks element {err.args[0]!r}") from None
        checked = []
        for name, value in zip(self.flags, raw_flags, strict=True):
            if value is True or value is np.True_:
                checked.append(True)
            elif value is False or value is np.False_:
                checked.append(False)
            else:
                raise SpecError(f"sensation element {name!r} must be a bool, got {value!r}")
        flags = tuple(checked)
        values = []
        for c, gate, value in zip(self.continuous, self._gates, raw_values, strict=True):
            if gate >= 0 and not flags[gate]:
                values.append(math.nan)
            elif type(value) is float and math.isfinite(value):
                values.append(value)  # the common case, checked without the general tests below
            else:
                if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)):
                    raise SpecError(f"sensation element {c.name!r} must be a number, got {value!r}")
                if not is_finite(value):
                    raise SpecError(f"sensation element {c.name!r} must be finite, got {shorten(value)}")
                values.append(float(value))
        return flags, np.array(values, dtype=np.float64)

    def to_dict(self) -> dict[str, Any]:
        return {
            "flags": list(self.flags),
            "continuous": [{"name": c.name, "variance": c.variance, "gate": c.gate} for c in self.continuous],
        }


@dataclass(frozen=True)
class MotorSpec:
    """The continuous elements of a link's motor command (compared by Eq. 3)."""

    elements: tuple[Continuous, ...]

    def __post_init__(self) -> None:
        if not self.elements:
            raise SpecError("a motor spec needs at least one element")
        if any(c.gate is not None for c in self.elements):
            raise SpecError("motor elements cannot be gated")

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.elements)

    @property
    def variances(self) -> NDArray[np.float64]:
        return np.array([c.variance for c in self.elements], dtype=np.float64)

    def encode(self, motor: Any) -> NDArray[np.float64]:
        """A motor sequence (one number per element) as a float array; refuses wrong size or NaN."""
        return np.array(self.floats(motor), dtype=np.float64)

    def floats(self, motor: Any) -> tuple[float, ...]:
        """``encode`` as a tuple of Python floats (what ``observe`` sums every frame)."""
        if type(motor) is tuple and len(motor) == len(self.elements):
            for v in motor:
                if type(v) is not float or not math.isfinite(v):
                    break
            else:
                return motor  # the common case: already a tuple of finite floats
        try:
            values = np.asarray(motor, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            raise SpecError(f"motor must be {len(self.elements)} numbers, got {motor!r}") from None
        if values.shape != (len(self.elements),):
            raise SpecError(f"motor must be {len(self.elements)} numbers {list(self.names)}, got {motor!r}")
        if not np.isfinite(values).all():
            raise SpecError(f"motor values must be finite, got {motor!r}")
        return tuple(values.tolist())

    def to_dict(self) -> dict[str, Any]:
        return {"elements": [{"name": c.name, "variance": c.variance} for c in self.elements]}


def pioneer_specs(params: Params | None = None) -> tuple[SensorSpec, MotorSpec]:
    """The paper's Pioneer 3-DX specs: Table 1 (experience) and Table 2 (link), Table 4's variances."""
    p = params or Params()
    sensor = SensorSpec(
        flags=("detected", "haptic"),
        continuous=(
            Continuous("x", p.position_variance, gate="detected"),
            Continuous("y", p.position_variance, gate="detected"),
        ),
    )
    motor = MotorSpec((Continuous("v", p.v_variance), Continuous("w", p.w_variance)))
    return sensor, motor
