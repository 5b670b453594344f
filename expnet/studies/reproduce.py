"""``expnet reproduce``: studies 1–3 and their controls in order, then the figures and the report.

Study 2 starts from study 1's network, study 3 from the network after studies 1 and 2. Everything is
written under one folder: ``results.json``, ``networks/*.json``, the figures and ``report.md``, with
``checkpoint.json`` rewritten after every run, from which ``--resume`` continues a killed run.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from contextlib import AbstractContextManager
from functools import partial
from pathlib import Path
from typing import Any, TypeVar

from expnet.core.params import Params
from expnet.core.state import FIELDS
from expnet.io.network_file import network_from_dict, save
from expnet.robot.observer import Observer
from expnet.studies.bounds import run_bounds
from expnet.studies.checkpoint import Checkpoints
from expnet.studies.controls import run_random_control
from expnet.studies.results import assemble, check_bounds, write_results
from expnet.studies.setup import Budget
from expnet.studies.study1 import GOAL as HAPTIC
from expnet.studies.study1 import run_study1
from expnet.studies.study2 import run_study2
from expnet.studies.study3 import run_study3

T = TypeVar("T")


def stages(budget: Budget) -> list[tuple[str, int]]:
    """(stage name, how many progress steps it reports), for a progress display."""
    return [
        ("study 1", budget.runs),
        ("random control", budget.random_trials),
        ("bounds", 2 * budget.runs),
        ("study 2", 2 * budget.runs),
        ("study 3", 2 * budget.trials),
    ]


def reproduce(
    out: Path,
    *,
    seed: int = 0,
    quick: bool = False,
    params: Params | None = None,
    budget: Budget | None = None,
    progress: Callable[[str, int], None] | None = None,
    resume: bool = False,
    figures: bool = True,
    watch: Callable[[str], AbstractContextManager[Observer | None]] | None = None,
) -> dict[str, Any]:
    """Run everything and write it under ``out``; returns the results document.

    ``budget`` overrides the runs and durations that ``quick`` selects (for tests and sweeps).
    ``figures=False`` writes no figures and no report (a sweep draws its own over all seeds).
    ``watch(study)`` gives the observer of the EN's runs in ``"study1"``, ``"study2"`` and
    ``"study3"`` (a recording), entered before the study and left after it.
    ``out/checkpoint.json`` is rewritten after every run; with ``resume``, the run saved there
    continues (its seed, mode, parameters and budget are the checkpoint's; the arguments are unused)
    and ends with the same results as if it had never stopped.
    """
    out.mkdir(parents=True, exist_ok=True)
    if resume:
        ck = Checkpoints.load(out)
    else:
        params = params or Params()
        budget = budget or (Budget.quick() if quick else Budget())
        ck = Checkpoints.start(out, seed, quick, params, budget)
    seed, quick, params, budget = ck.seed, ck.quick, ck.params, ck.budget
    (out / "networks").mkdir(exist_ok=True)
    start = time.perf_counter()

    def tick(stage: str) -> Callable[[int], None]:
        return lambda n: progress(stage, n) if progress else None

    def stage(name: str, run: Callable[..., T], study: str | None = None) -> T:
        if watch is None or study is None:
            return ck.stage(name, lambda state, save: run(progress=tick(name), state=state, checkpoint=save))
        with watch(study) as observer:
            return ck.stage(
                name,
                lambda state, save: run(progress=tick(name), state=state, checkpoint=save, observer=observer),
            )

    study1, net1, snapshots = stage("study 1", partial(run_study1, seed, params, budget), "study1")
    for run, data in snapshots.items():
        save(network_from_dict(data), out / "networks" / f"study1_run{run:02d}.json")
    save(net1, out / "networks" / "study1.json")
    study1["random"] = stage("random control", partial(run_random_control, seed, params, budget))
    bounds = stage("bounds", partial(_bounds, seed, params, budget))
    study2, net2 = stage("study 2", partial(run_study2, seed, params, budget, net1), "study2")
    save(net2, out / "networks" / "study2.json")
    study3 = stage("study 3", partial(run_study3, seed, params, budget, net2), "study3")
    results = assemble(seed, quick, params, study1=study1, study2=study2, study3=study3, bounds=bounds)
    write_results(results, out / "results.json")
    if figures:
        from expnet.report.report import write_report

        names = draw_figures(results, snapshots, out)
        write_report(results, names, out / "report.md", elapsed_s=time.perf_counter() - start)
    ck.finish()
    return results


def _bounds(
    seed: int,
    params: Params,
    budget: Budget,
    *,
    progress: Callable[[int], None] | None,
    state: dict[str, Any] | None,
    checkpoint: Callable[[dict[str, Any]], None],
) -> dict[str, Any]:
    """The bounds' stage: run once, then re-read from the checkpoint."""
    if state is not None:
        return check_bounds(FIELDS.get(state, "bounds", "state"), "bounds")
    bounds = run_bounds(seed, params, budget, progress=progress)
    checkpoint({"bounds": bounds})
    return bounds


def draw_figures(results: dict[str, Any], snapshots: dict[int, dict[str, Any]], out: Path) -> dict[str, str]:
    """The paper's figures from the results; returns caption → file name."""
    from expnet.report import figures as fig

    s1, s2, s3 = results["study1"], results["study2"], results["study3"]
    names = {}
    nets = [(f"after run {run}", network_from_dict(data)) for run, data in sorted(snapshots.items())]
    runs = sorted(snapshots)
    after = ", ".join(map(str, runs[:-1])) + f" and {runs[-1]}" if len(runs) > 1 else str(runs[0])
    names[f"Figure 5: the study-1 network after run{'s' if len(runs) > 1 else ''} {after}"] = fig.figure5(
        nets, HAPTIC, out / "fig5_networks.png"
    ).name
    names["Figure 6: study 1, time to the goal per run"] = fig.time_per_run(
        s1["runs"], "Study 1: goal haptic", out / "fig6_study1.png"
    ).name
    names["Figure 7: study 2, the pre-grounded EN"] = fig.time_per_run(
        s2["pregrounded"]["runs"],
        f"Study 2, pre-grounded EN: goal box {tuple(s2['goal_box'])}",
        out / "fig7_study2_pregrounded.png",
    ).name
    names["Figure 8: study 2, a fresh EN"] = fig.time_per_run(
        s2["fresh"]["runs"], "Study 2, fresh EN", out / "fig8_study2_fresh.png"
    ).name
    en, wa = s3["en"]["trials"], s3["wander"]["trials"]
    names["Figure 9: study 3, time with the object in view"] = fig.trials(
        [t["time_in_view_s"] for t in en],
        [t["time_in_view_s"] for t in wa],
        "time in view (s)",
        f"Study 3: {s3['duration_s']:.0f} s trials",
        out / "fig9_time_in_view.png",
    ).name
    names["Figure 10: study 3, collisions with the object"] = fig.trials(
        [t["collisions"] for t in en],
        [t["collisions"] for t in wa],
        "collisions",
        "Study 3: front-on collisions",
        out / "fig10_collisions.png",
    ).name
    return names
