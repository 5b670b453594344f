"""``expnet reproduce``: studies 1–3 and their controls, then the figures and the report.

Study 2 starts from study 1's network, study 3 from the network after studies 1 and 2; everything
else is independent (``expnet.studies.parts``), and with ``workers`` above one the parts run side
by side (``expnet.studies.workers``), with the same results. Everything is written under one folder:
``results.json``, ``networks/*.json``, the figures and ``report.md``, with ``checkpoint.json``
rewritten after every run, from which ``--resume`` continues a killed run.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from expnet.core.errors import ExpnetError
from expnet.core.params import Params, ParamsError
from expnet.io.files import remove_partial_writes
from expnet.io.network_file import network_from_dict, save
from expnet.studies.engine import Call, Checkpoint, CheckpointError
from expnet.studies.parts import PRE, STUDY1, Paper
from expnet.studies.results import assemble, write_results
from expnet.studies.setup import Budget
from expnet.studies.study1 import GOAL as HAPTIC
from expnet.studies.workers import Pool, Progress, Watch, map_calls, pool, run_parts

COMMAND, FILE = "expnet reproduce", "checkpoint.json"


def settings(seed: int, quick: bool, params: Params, budget: Budget) -> dict[str, Any]:
    """A reproduce run's settings, as its checkpoint holds them."""
    return {"seed": seed, "quick": quick, "params": params.to_dict(), "budget": budget.to_dict()}


def load_checkpoint(out: Path) -> tuple[Checkpoint, int, bool, Params, Budget]:
    """The checkpoint of the reproduce run in ``out`` and its seed, mode, parameters and budget;
    refused in one line (``CheckpointError``) when it is missing, damaged or not one."""
    path = out / FILE
    ck = Checkpoint.load(path, COMMAND)
    where = f"{path}: settings"
    from expnet.core.validate import Fields

    F = Fields(CheckpointError)
    F.keys(ck.settings, {"seed", "quick", "params", "budget"}, where)
    try:
        params = Params.from_dict(ck.settings["params"], where=f"{where}.params")
        budget = Budget.from_dict(ck.settings["budget"], where=f"{where}.budget")
    except (ParamsError, ExpnetError) as err:
        raise CheckpointError(str(err)) from None
    names = {p.name for p in Paper(budget).parts()}
    if unknown := sorted(set(ck.parts) - names):
        raise CheckpointError(f"{path}: parts: unknown field {unknown[0]!r}")
    seed, quick = (
        F.integer(ck.settings["seed"], f"{where}.seed"),
        F.boolean(ck.settings["quick"], f"{where}.quick"),
    )
    return ck, seed, quick, params, budget


def reproduce(
    out: Path,
    *,
    seed: int = 0,
    quick: bool = False,
    params: Params | None = None,
    budget: Budget | None = None,
    progress: Progress | None = None,
    resume: bool = False,
    figures: bool = True,
    watch: Watch | None = None,
    workers: int = 1,
) -> dict[str, Any]:
    """Run everything and write it under ``out``; returns the results document.

    ``budget`` overrides the runs and durations that ``quick`` selects (for tests and sweeps).
    ``figures=False`` writes no figures and no report (a sweep draws its own over all seeds).
    ``workers`` processes run the parts (1: all in this process); the results are the same for
    any number. ``watch`` gives the observers of the EN's runs: ``watch(study)`` for
    ``"study1"``, ``"study2"`` and ``"study3"`` (entered before the study's parts and left after
    them) when one process runs everything, ``watch.part(study, label)`` in each worker otherwise.
    ``out/checkpoint.json`` is rewritten after every run; with ``resume``, the run saved there
    continues (its seed, mode, parameters and budget are the checkpoint's; the arguments are unused)
    and ends with the same results as if it had never stopped.
    """
    out.mkdir(parents=True, exist_ok=True)
    if resume:
        ck, seed, quick, params, budget = load_checkpoint(out)
        remove_partial_writes(out, out / "networks")  # what the killed run was writing when it stopped
    else:
        params = params or Params()
        budget = budget or (Budget.quick() if quick else Budget())
        ck = Checkpoint.start(out / FILE, COMMAND, settings(seed, quick, params, budget))
    assert params is not None and budget is not None
    (out / "networks").mkdir(exist_ok=True)
    start = time.perf_counter()
    paper = Paper(budget)
    with pool(min(workers, len(paper.parts()))) as processes:
        call = Call(seed, params, budget)
        outputs = run_parts(paper, call, ck, workers=processes, progress=progress, watch=watch)
        sections = paper.sections(outputs)
        snapshots = outputs[STUDY1]["snapshots"]
        for run, data in snapshots.items():
            save(network_from_dict(data), out / "networks" / f"study1_run{run:02d}.json")
        save(network_from_dict(outputs[STUDY1]["network"]), out / "networks" / "study1.json")
        save(network_from_dict(outputs[PRE]["network"]), out / "networks" / "study2.json")
        results = assemble(seed, quick, params, **sections)
        write_results(results, out / "results.json")
        if figures:
            from expnet.report.report import write_report

            names = draw_figures(results, snapshots, out, processes)
            write_report(results, names, out / "report.md", elapsed_s=time.perf_counter() - start)
    ck.finish()
    return results


def draw_figures(
    results: dict[str, Any], snapshots: dict[int, dict[str, Any]], out: Path, workers: Pool | None = None
) -> dict[str, str]:
    """The paper's figures from the results (drawn in ``workers`` when given); returns caption →
    file name."""
    from expnet.report import figures as fig
    from expnet.report.paper import PAPER, paper_value

    s1, s2, s3 = results["study1"], results["study2"], results["study3"]
    ratio = paper_value("study3_in_view_ratio")
    runs = sorted(snapshots)
    after = ", ".join(map(str, runs[:-1])) + f" and {runs[-1]}" if len(runs) > 1 else str(runs[0])
    en, wa = s3["en"]["trials"], s3["wander"]["trials"]
    box = tuple(s2["goal_box"])
    bounds = results.get("bounds") or {}

    def bound(study: str) -> list[tuple[float, str]]:
        if study not in bounds:
            return []
        return [(bounds[study]["mean_time_s"], "the hand-written controller (the bound), mean")]

    calls: dict[str, tuple[Callable[..., Path], tuple[Any, ...]]] = {
        f"Figure 5: the study-1 network after run{'s' if len(runs) > 1 else ''} {after}": (
            _figure5, (snapshots, out / "fig5_networks.png")
        ),
        "Figure 6: study 1, time to the goal per run": (
            fig.time_per_run, (s1["runs"], "Study 1: bring the object into the gripper", out / "fig6_study1.png",
                               [(paper_value("study1_grounded_s"), f"the paper's grounded EN, {PAPER['study1_grounded_s']}"),
                                *bound("study1")])
        ),
        "Figure 7: study 2, the pre-grounded EN": (
            fig.time_per_run,
            (s2["pregrounded"]["runs"], f"Study 2: bring the object to the box {box}, with study 1's network",
             out / "fig7_study2_pregrounded.png", bound("study2")),
        ),
        "Figure 8: study 2, a fresh EN": (
            fig.time_per_run, (s2["fresh"]["runs"], f"Study 2: the box {box}, from an empty network",
                               out / "fig8_study2_fresh.png", bound("study2"))
        ),
        "Figure 9: study 3, time with the object in view": (
            fig.trials,
            ([t["time_in_view_s"] for t in en], [t["time_in_view_s"] for t in wa], "time in view (s)",
             f"Study 3: keep the object out of view ({s3['duration_s']:.0f} s trials)", out / "fig9_time_in_view.png",
             ([t["carried_in_view_s"] for t in en], [t["carried_in_view_s"] for t in wa]), False,
             (ratio * sum(t["time_in_view_s"] for t in wa) / len(wa),
              f"the paper's {PAPER['study3_in_view_ratio']} of the wander's mean")),
        ),
        "Figure 10: study 3, collisions with the object": (
            fig.trials,
            ([t["collisions"] for t in en], [t["collisions"] for t in wa], "collisions",
             "Study 3: front-on collisions with the object", out / "fig10_collisions.png", None, True),
        ),
    }  # fmt: skip
    paths = map_calls(workers, list(calls.values()))
    return {caption: path.name for caption, path in zip(calls, paths, strict=True)}


def _figure5(snapshots: dict[int, dict[str, Any]], path: Path) -> Path:
    from expnet.report import figures as fig

    nets = [(f"after run {run}", network_from_dict(data)) for run, data in sorted(snapshots.items())]
    return fig.figure5(nets, HAPTIC, path)
