"""``expnet sweep --study FILE.py:NAME``: a study of your own over many seeds.

A study is any object with ``parts()`` (a list of ``expnet.studies.engine.Part``) and
``headlines(outputs)``, the numbers of one seed by name; ``NAME`` is its class (or any callable)
taking the budget. Each seed is one Dask task, as in ``expnet sweep``: it runs the study's parts
through the engine, checkpointed in ``DIR/seed-NNN/checkpoint.json`` (a killed sweep resumes each
seed from its finished parts), and writes ``DIR/seed-NNN/results.json``; then ``DIR/study.json``
and ``DIR/study.md`` give each headline's mean over seeds with its 95% bootstrap interval.
docs/tutorials/your-study.md builds one.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from expnet import __version__
from expnet.core.errors import ExpnetError
from expnet.core.params import Params
from expnet.io.files import write_atomic
from expnet.io.fingerprint import code_fingerprint
from expnet.studies.engine import Call, Checkpoint
from expnet.studies.setup import Budget
from expnet.sweep.stats import json_clean, summarise_rows

SCHEMA, SUMMARY_SCHEMA = "expnet/study-seed-v1", "expnet/study-sweep-v1"


def load_study(ref: str) -> Callable[[Budget], Any]:
    """``"path/to/file.py:Name"`` or ``"package.module:Name"`` → the study's factory, refused in one
    line when the file, the module or the name is not there."""
    where, sep, name = ref.rpartition(":")
    if not sep or not where or not name.isidentifier():
        raise ExpnetError(f"--study {ref!r}: expected FILE.py:NAME or MODULE:NAME")
    if where.endswith(".py"):
        path = Path(where)
        if not path.is_file():
            raise ExpnetError(f"--study {ref!r}: no such file {path}")
        module_name = f"expnet_study_{path.stem}"
        spec = importlib.util.spec_from_file_location(module_name, path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[module_name] = module  # so that its classes pickle by reference
        spec.loader.exec_module(module)
    else:
        try:
            module = importlib.import_module(where)
        except ImportError as err:
            raise ExpnetError(f"--study {ref!r}: {err}") from None
    factory = getattr(module, name, None)
    if not callable(factory):
        raise ExpnetError(f"--study {ref!r}: {where} has no study {name!r}")
    return factory


def run_study_seed(
    seed: int, out: str, ref: str, params: dict[str, Any], budget: dict[str, Any]
) -> dict[str, Any]:
    """One seed's task: the study's parts through the engine in ``out/seed-NNN``; its results."""
    from expnet.studies.workers import run_parts

    b, p = Budget(**budget), Params.from_dict(params)
    study = load_study(ref)(b)
    folder = Path(out) / f"seed-{seed:03d}"
    folder.mkdir(parents=True, exist_ok=True)
    settings = {"seed": seed, "study": ref, "params": params, "budget": budget}
    names = {part.name for part in study.parts()}
    ck = Checkpoint.open(folder / "checkpoint.json", f"expnet sweep --study {ref}", settings, names)
    outputs = run_parts(study, Call(seed, p, b), ck)
    headlines = {key: float(value) for key, value in study.headlines(outputs).items()}
    doc = {"schema": SCHEMA, "version": __version__, "code": code_fingerprint(), **settings,
           "headlines": headlines, "outputs": outputs}  # fmt: skip
    write_atomic(folder / "results.json", json.dumps(json_clean(doc), indent=1, allow_nan=False))
    ck.remove()
    return doc


def study_sweep(
    seeds: list[int],
    out: Path,
    ref: str,
    *,
    quick: bool = False,
    params: Params | None = None,
    budget: Budget | None = None,
    scheduler: str | None = None,
    workers: int = 2,
    progress: Callable[[int, str], None] | None = None,
    client: Any = None,
) -> dict[str, Any]:
    """The study ``ref`` on every seed (as ``sweep`` runs its seeds), under ``budget`` (by default
    the full one, or with ``quick`` the quick one); writes ``study.json`` and ``study.md`` and
    returns the summary."""
    from expnet.sweep.run import run_tasks

    if not seeds:
        raise ExpnetError("no seeds to run")
    load_study(ref)  # refused here, in one line, before any worker starts
    params = params or Params()
    budget = budget or (Budget.quick() if quick else Budget())
    out.mkdir(parents=True, exist_ok=True)
    args = (str(out), ref, params.to_dict(), budget.to_dict())
    done, failed, _ = run_tasks(run_study_seed, seeds, args, scheduler=scheduler, workers=workers,
                                progress=progress, client=client)  # fmt: skip
    rows = [done[s]["headlines"] for s in sorted(done)]
    summary = {
        "schema": SUMMARY_SCHEMA, "version": __version__, "study": ref, "seeds": sorted(done),
        "headlines": summarise_rows(rows, np.random.default_rng(0)),
        "failed": [{"seed": s, "error": failed[s]} for s in sorted(failed)],
    }  # fmt: skip
    summary = json_clean(summary)
    write_atomic(out / "study.json", json.dumps(summary, indent=1, allow_nan=False))
    write_atomic(out / "study.md", "\n".join(table_lines(summary)) + "\n")
    return summary


def table_lines(summary: dict[str, Any]) -> list[str]:
    """The headlines over seeds as a Markdown table: mean and 95% interval."""

    def number(x: float | None) -> str:
        return "–" if x is None else f"{x:.3g}"

    lines = [f"| {summary['study']} | n | mean | 95% CI |", "|---|---:|---:|---|"]
    for key, s in summary["headlines"].items():
        lines.append(
            f"| {key} | {s['n']} | {number(s['mean'])} | [{number(s['ci_low'])}, {number(s['ci_high'])}] |"
        )
    return lines
