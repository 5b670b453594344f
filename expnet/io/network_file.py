"""Saving and loading networks as versioned JSON (``expnet/network-v1``), or ``.npz`` for big ones.

The file format ``expnet/network-v1`` holds the parameters, the specs, every experience and every link.
A file whose name ends in ``.npz`` holds the same as arrays (numpy's ``savez``, read with
``allow_pickle=False``): ``meta`` (the schema, parameters and specs as JSON text), ``flags``,
``values`` (NaN where gated off), ``counts``, ``source``, ``target``, ``motor``, ``time`` and
``link_counts``. Loading validates everything and raises ``NetworkFileError`` naming the first fault;
nothing in a file is ever executed (no pickle, no eval).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from expnet.core.errors import ExpnetError
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params, ParamsError
from expnet.core.spec import Continuous, MotorSpec, SensorSpec, SpecError
from expnet.core.validate import Fields, json_number, strict_json
from expnet.io.files import write_atomic

SCHEMA = "expnet/network-v1"


class NetworkFileError(ExpnetError, ValueError):
    """A network file is missing, unreadable, truncated or invalid."""


def network_to_dict(net: ExperienceNetwork) -> dict[str, Any]:
    """The network as plain JSON-able data (gated-off continuous values become ``null``)."""
    a = net.arrays()
    flags, cont = net.sensor.flags, [c.name for c in net.sensor.continuous]
    experiences = []
    for i in range(net.n_experiences):
        features: dict[str, Any] = {f: bool(a["flags"][i, k]) for k, f in enumerate(flags)}
        features.update({c: json_number(float(a["values"][i, k])) for k, c in enumerate(cont)})
        experiences.append({"id": i, "count": int(a["counts"][i]), "features": features})
    links = [
        {
            "id": k,
            "source": int(a["source"][k]),
            "target": int(a["target"][k]),
            "motor": [float(m) for m in a["motor"][k]],
            "time": float(a["time"][k]),
            "count": int(a["link_counts"][k]),
        }
        for k in range(net.n_links)
    ]
    return {
        "schema": SCHEMA,
        "params": net.params.to_dict(),
        "sensor": net.sensor.to_dict(),
        "motor": net.motor.to_dict(),
        "experiences": experiences,
        "links": links,
    }


def save(net: ExperienceNetwork, path: str | Path) -> None:
    """Save ``net`` to ``path`` atomically: ``expnet/network-v1`` JSON, or arrays if the name ends
    in ``.npz``."""
    if Path(path).suffix == ".npz":
        save_npz(net, Path(path))
        return
    write_atomic(path, json.dumps(network_to_dict(net), indent=1, allow_nan=False))


NPZ_KEYS = ("meta", "flags", "values", "counts", "source", "target", "motor", "time", "link_counts")


def save_npz(net: ExperienceNetwork, path: Path) -> None:
    a = net.arrays()
    meta = {"schema": SCHEMA, "params": net.params.to_dict(), "sensor": net.sensor.to_dict(),
            "motor": net.motor.to_dict()}  # fmt: skip
    arrays: dict[str, Any] = {"meta": np.array(json.dumps(meta)), "flags": a["flags"], "values": a["values"], "counts": a["counts"],
              "source": a["source"], "target": a["target"], "motor": a["motor"], "time": a["time"],
              "link_counts": a["link_counts"]}  # fmt: skip
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    except OSError as err:
        raise ExpnetError(f"cannot write {path}: {err.strerror or err}") from None
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, allow_pickle=False, **arrays)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def load_npz(path: Path, params: Params | None = None) -> ExperienceNetwork:
    """Load a ``.npz`` network, validating every array (shapes, types, ranges, gating) at once;
    ``params`` as in ``load``."""
    try:
        with np.load(path, allow_pickle=False) as z:
            keys = sorted(z.files)
            if keys != sorted(NPZ_KEYS):
                raise NetworkFileError(f"{path}: arrays {keys}, expected {sorted(NPZ_KEYS)}")
            arrays = {k: z[k] for k in NPZ_KEYS}
    except FileNotFoundError:
        raise NetworkFileError(f"{path}: no such network file") from None
    except NetworkFileError:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as err:
        raise NetworkFileError(f"{path}: not a readable .npz network ({err})") from None
    where = str(path)
    try:
        meta = strict_json(str(arrays["meta"]))
    except ValueError as err:
        raise NetworkFileError(f"{where}: meta is not JSON ({err})") from None
    params, sensor, motor = _header(meta, where, params)
    flags, values, counts = arrays["flags"], arrays["values"], arrays["counts"]
    n, nf, nc, nm = len(counts), len(sensor.flags), len(sensor.continuous), len(motor.elements)

    def check(name: str, array: Any, kind: str, shape: tuple[int, ...]) -> None:
        if array.dtype.kind != kind or array.shape != shape:
            raise NetworkFileError(
                f"{where}: {name} must be {kind}-typed of shape {shape}, got {array.dtype} {array.shape}"
            )

    check("counts", counts, "i", (n,))
    check("flags", flags, "b", (n, nf))
    check("values", values, "f", (n, nc))
    if n and counts.min() < 1:
        raise NetworkFileError(
            f"{where}: counts: experience {int(np.argmin(counts))} has count {counts.min()} (must be >= 1)"
        )
    gate = sensor.gate_index
    on = np.ones((n, nc), dtype=bool) if n else np.zeros((0, nc), dtype=bool)
    for g, index in enumerate(gate):
        if index >= 0:
            on[:, g] = flags[:, index]
    bad = np.argwhere(on & ~np.isfinite(values))
    if bad.size:
        i, g = bad[0]
        raise NetworkFileError(
            f"{where}: values[{i}] {sensor.continuous[g].name}: must be finite while its gate is on"
        )
    bad = np.argwhere(~on & ~np.isnan(values))
    if bad.size:
        i, g = bad[0]
        raise NetworkFileError(
            f"{where}: values[{i}] {sensor.continuous[g].name}: must be NaN while its gate is off"
        )
    source, target, m, time, link_counts = (
        arrays[k] for k in ("source", "target", "motor", "time", "link_counts")
    )
    links = len(source)
    for name, array, kind, shape in (("source", source, "i", (links,)), ("target", target, "i", (links,)),
                                     ("motor", m, "f", (links, nm)), ("time", time, "f", (links,)),
                                     ("link_counts", link_counts, "i", (links,))):  # fmt: skip
        check(name, array, kind, shape)
    for name, array in (("source", source), ("target", target)):
        out = np.flatnonzero((array < 0) | (array >= n))
        if out.size:
            raise NetworkFileError(
                f"{where}: {name}[{out[0]}]: no experience {array[out[0]]} (there are {n})"
            )
    if links and not np.isfinite(m).all():
        raise NetworkFileError(f"{where}: motor[{int(np.argwhere(~np.isfinite(m))[0][0])}]: must be finite")
    if links and not (np.isfinite(time) & (time > 0)).all():
        raise NetworkFileError(
            f"{where}: time[{int(np.flatnonzero(~(np.isfinite(time) & (time > 0)))[0])}]: must be > 0"
        )
    if links and link_counts.min() < 1:
        raise NetworkFileError(f"{where}: link_counts[{int(np.argmin(link_counts))}]: must be >= 1")
    net = ExperienceNetwork(sensor, motor, params)
    net.extend(flags.astype(bool), values.astype(np.float64), counts.astype(np.int64),
               (source.astype(np.int64), target.astype(np.int64), m.astype(np.float64), time.astype(np.float64),
                link_counts.astype(np.int64)))  # fmt: skip
    return net


_F = Fields(NetworkFileError)
_get, _integer, _number, _list = _F.get, _F.integer, _F.number, _F.list


def _element(c: Any, at: str, gated: bool) -> Continuous:
    name = _get(c, "name", at)
    if not isinstance(name, str):
        raise NetworkFileError(f"{at}.name: must be a string, got {name!r}")
    gate = _get(c, "gate", at) if gated else None
    if gate is not None and not isinstance(gate, str):
        raise NetworkFileError(f"{at}.gate: must be a flag's name or null, got {gate!r}")
    try:
        return Continuous(name, _number(_get(c, "variance", at), f"{at}.variance"), gate)
    except SpecError as err:
        raise NetworkFileError(f"{at}: {err}") from None


def _specs(data: Any, where: str) -> tuple[SensorSpec, MotorSpec]:
    """The sensor and motor specs of a network file, validated field by field."""
    sensor, motor = _get(data, "sensor", where), _get(data, "motor", where)
    flags = _list(_get(sensor, "flags", f"{where}: sensor"), f"{where}: sensor.flags")
    if not all(isinstance(f, str) for f in flags):
        raise NetworkFileError(f"{where}: sensor.flags: must be a list of names, got {flags!r}")
    at = f"{where}: sensor.continuous"
    continuous = [
        _element(c, f"{at}[{k}]", True)
        for k, c in enumerate(_list(_get(sensor, "continuous", f"{where}: sensor"), at))
    ]
    at = f"{where}: motor.elements"
    elements = [
        _element(c, f"{at}[{k}]", False)
        for k, c in enumerate(_list(_get(motor, "elements", f"{where}: motor"), at))
    ]
    try:
        return SensorSpec(tuple(flags), tuple(continuous)), MotorSpec(tuple(elements))
    except SpecError as err:
        raise NetworkFileError(f"{where}: {err}") from None


def _header(data: Any, where: str, run: Params | None = None) -> tuple[Params, SensorSpec, MotorSpec]:
    """The schema (checked), parameters and specs that both formats carry; ``run``, the run's own
    parameters, replaces the saved ones (``load``)."""
    schema = _get(data, "schema", where)
    if schema != SCHEMA:
        raise NetworkFileError(f"{where}: unknown schema {schema!r}, expected {SCHEMA!r}")
    try:
        params = Params.from_dict(_get(data, "params", where), where=f"{where}: params")
    except ParamsError as err:
        raise NetworkFileError(str(err)) from None
    sensor, motor = _specs(data, where)
    if run is not None:
        _check_variances(sensor, motor, run, where)
        params = run
    return params, sensor, motor


VARIANCES = {"x": "position_variance", "y": "position_variance", "v": "v_variance", "w": "w_variance"}
"""The Pioneer specs' elements whose variances come from ``Params`` (``pioneer_specs``)."""


def _check_variances(sensor: SensorSpec, motor: MotorSpec, run: Params, where: str) -> None:
    """Refuse a run's parameters whose variances differ from those the network's specs were grown
    with: Eq. 1 and Eq. 3 use the specs' variances, so the same network cannot take others."""
    for element in (*sensor.continuous, *motor.elements):
        field = VARIANCES.get(element.name)
        if field is not None and getattr(run, field) != element.variance:
            raise NetworkFileError(
                f"{where}: grown with {element.name}'s variance {element.variance:g}, but the run's "
                f"parameters give {field} = {getattr(run, field):g}; a network keeps its variances"
            )


def network_from_dict(data: Any, where: str = "network", params: Params | None = None) -> ExperienceNetwork:
    """Rebuild a network from ``network_to_dict`` output, validating every field; ``params`` as in
    ``load``."""
    params, sensor, motor = _header(data, where, params)
    net = ExperienceNetwork(sensor, motor, params)
    for i, e in enumerate(_list(_get(data, "experiences", where), f"{where}: experiences")):
        at = f"{where}: experiences[{i}]"
        if _integer(_get(e, "id", at), f"{at}.id", 0) != i:
            raise NetworkFileError(f"{at}.id: must be {i} (ids are dense and in order), got {e['id']}")
        count = _integer(_get(e, "count", at), f"{at}.count", 1)
        features = dict(_get(e, "features", at)) if isinstance(e.get("features"), dict) else None
        if features is None:
            raise NetworkFileError(f"{at}.features: must be an object")
        extra = sorted(set(features) - set(sensor.names))
        if extra:
            raise NetworkFileError(f"{at}.features: unknown element {extra[0]!r}")
        for f in sensor.flags:
            if not isinstance(features.get(f), bool):
                raise NetworkFileError(f"{at}.features.{f}: must be true or false, got {features.get(f)!r}")
        for c in sensor.continuous:  # null means gated off, and only then
            gate_on = c.gate is None or features.get(c.gate) is True
            value = features.get(c.name, 0.0)
            if value is None and gate_on:
                raise NetworkFileError(f"{at}.features.{c.name}: null while {c.gate!r} is on")
            if value is not None and not gate_on:
                raise NetworkFileError(f"{at}.features.{c.name}: must be null while {c.gate!r} is off")
            if value is None:
                features[c.name] = math.nan
        try:
            net.add_experience(features, count)
        except SpecError as err:
            raise NetworkFileError(f"{at}.features: {err}") from None
    for k, link in enumerate(_list(_get(data, "links", where), f"{where}: links")):
        at = f"{where}: links[{k}]"
        if _integer(_get(link, "id", at), f"{at}.id", 0) != k:
            raise NetworkFileError(f"{at}.id: must be {k} (ids are dense and in order)")
        src = _integer(_get(link, "source", at), f"{at}.source", 0)
        dst = _integer(_get(link, "target", at), f"{at}.target", 0)
        for name, v in (("source", src), ("target", dst)):
            if v >= net.n_experiences:
                raise NetworkFileError(f"{at}.{name}: no experience {v} (there are {net.n_experiences})")
        m = _list(_get(link, "motor", at), f"{at}.motor")
        if len(m) != len(motor.elements):
            raise NetworkFileError(f"{at}.motor: must have {len(motor.elements)} numbers, got {len(m)}")
        values = [_number(v, f"{at}.motor[{j}]") for j, v in enumerate(m)]
        time = _number(_get(link, "time", at), f"{at}.time")
        count = _integer(_get(link, "count", at), f"{at}.count", 1)
        try:
            net.add_link(src, dst, values, time, count)
        except SpecError as err:
            raise NetworkFileError(f"{at}: {err}") from None
    return net


def load(path: str | Path, params: Params | None = None) -> ExperienceNetwork:
    """Load a network saved by ``save`` (JSON, or ``.npz`` by name); raises ``NetworkFileError``
    naming the first fault.

    ``params``, a run's own parameters, replace those saved with the network, so that one run
    plans, recognises and behaves with one set (docs/design.md, "One run, one set of parameters").
    The variances of the Pioneer's specs are part of the network: parameters that give others are
    refused.
    """
    path = Path(path)
    if path.suffix == ".npz":
        return load_npz(path, params)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise NetworkFileError(f"{path}: no such network file") from None
    except IsADirectoryError:
        raise NetworkFileError(f"{path}: is a folder, not a network file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise NetworkFileError(f"{path}: cannot read network file ({err})") from None
    try:
        data = strict_json(text)
    except json.JSONDecodeError as err:
        hint = " (truncated?)" if err.pos >= len(text.rstrip()) else ""
        raise NetworkFileError(f"{path}: not valid JSON{hint}: {err.msg} at line {err.lineno}") from None
    except ValueError as err:
        raise NetworkFileError(f"{path}: {err}") from None
    return network_from_dict(data, where=str(path), params=params)
