"""``expnet study N``: one of the paper's studies on its own, or the two-object study."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from expnet.cli.app import app, console
from expnet.cli.options import (
    ParamsFile,
    PartBars,
    Seed,
    load_params,
    observers,
    out_dir,
    record_path,
    refuse,
    resumable,
    video_path,
    warn_unlocked,
)
from expnet.cli.sweep import two_object_peers
from expnet.core.errors import ExpnetError

if TYPE_CHECKING:
    from expnet.core.params import Params


_Network = Annotated[
    Path | None, typer.Option(help="Start from this saved network (needed by studies 2 and 3).")
]
_Runs = Annotated[
    int | None,
    typer.Option(min=1, help="Runs to the goal (studies 1 and 2; each part of two-objects) \\[default: 20]."),
]
_Trials = Annotated[
    int | None,
    typer.Option(min=1, help="Trials per condition (study 1's random control, study 3) \\[default: 3]."),
]
_Duration = Annotated[float | None, typer.Option(min=1.0, help="Seconds per study-3 trial \\[default: 300].")]
_TimeLimit = Annotated[
    float | None,
    typer.Option(min=1.0, help="Seconds of robot time before a run gives up \\[default: 600]."),
]
_Goal = Annotated[
    str | None,
    typer.Option(
        help="Study 2's goal, as in run and show: box:X,Y,HALF in pixels \\[default: box:50,80,15]."
    ),
]
_Record = Annotated[
    Path | None,
    typer.Option(help="Record the study's runs (in study 3 the wander's too) to this Rerun .rrd file."),
]
_Video = Annotated[
    Path | None,
    typer.Option(help="Write the study's runs (in study 3 the wander's too) as an MP4 video."),
]
_Speed = Annotated[
    float | None, typer.Option(min=0.1, help="--video: playback speed (× robot time) \\[default: 1].")
]
_Peers = Annotated[
    str | None,
    typer.Option(help="two-objects: also run the goal-conditioned DQN on its goals (gcdqn)."),
]


_Number = Annotated[str, typer.Argument(help="Which study: 1, 2 or 3, or two-objects (beyond the paper).")]
_SaveNetwork = Annotated[Path | None, typer.Option(help="Save the network after the study here.")]
_Out = Annotated[Path, typer.Option(help="Folder for the study's results.json and figures.")]


@app.command()
def study(
    number: _Number,
    network: _Network = None,
    save_network: _SaveNetwork = None,
    runs: _Runs = None,
    trials: _Trials = None,
    duration: _Duration = None,
    time_limit: _TimeLimit = None,
    seed: Seed = None,
    out: _Out = Path("results"),
    goal: _Goal = None,
    params: ParamsFile = None,
    record: _Record = None,
    video: _Video = None,
    speed: _Speed = None,
    peers: _Peers = None,
) -> None:
    """Run one study on its own (studies 2 and 3 from a saved network).

    The study runs the parts of expnet reproduce that make it; a checkpoint in --out after every
    run lets the same command continue a study that was stopped. two-objects at its full budget
    (20 runs a part) takes about an hour and a half of one core, with --peers gcdqn (one robot
    hour of DQN learning more); --runs 2 --time-limit 40 makes a smoke test of it.
    """
    from expnet.studies.setup import Budget

    seed = 0 if seed is None else seed
    p, full = load_params(params), Budget()
    budget = Budget(
        runs=runs or full.runs, random_trials=trials or full.random_trials, trials=trials or full.trials,
        duration_s=duration or full.duration_s, run_limit_s=time_limit or full.run_limit_s,
    )  # fmt: skip
    if number == "two-objects":
        refuse({"--network": network, "--goal": goal, "--trials": trials, "--duration": duration,
                "--record": record, "--video": video, "--speed": speed}, "is not an option of the two-object study")  # fmt: skip
        study_two_objects(seed, p, budget, out, save_network, two_object_peers(peers))
        return
    if peers is not None:
        raise ExpnetError("--peers is an option of the two-object study only")
    if number not in ("1", "2", "3"):
        raise ExpnetError(f"unknown study {number}; expected 1, 2, 3 or two-objects")
    which = int(number)
    if which != 2 and goal is not None:
        raise ExpnetError(
            f"--goal is study 2's; study {which}'s goal is fixed ({'haptic' if which == 1 else 'undetected'})"
        )
    from expnet.core.goals import parse_box
    from expnet.studies.parts import Paper

    box = parse_box(goal or "box:50,80,15")  # a bad box is refused first
    if which in (2, 3) and network is None:
        raise ExpnetError(
            f"study {which} starts from a grounded network: give --network FILE (e.g. from study 1)"
        )
    paper = Paper(budget, only=which, box=box, start=network is not None)
    watch = observers(record_path(record), video_path(video), speed or 1.0, f"study{which}")
    run_study(paper, seed, p, network, out_dir(out, "expnet study"), save_network, watch)


def run_study(
    paper: Any,
    seed: int,
    p: Params,
    network: Path | None,
    out: Path,
    save_network: Path | None,
    watch: list[Any],
) -> None:
    """``expnet study N``: its parts through the engine, then results.json and its figures."""
    import contextlib
    import hashlib
    import json

    from expnet.io.network_file import load, network_from_dict, network_to_dict, save
    from expnet.report.figures import study_figures
    from expnet.studies.engine import Call, Checkpoint
    from expnet.studies.results import assemble_study, write_results
    from expnet.studies.workers import run_parts
    from expnet.viz.watch import watching

    start = load(network, p) if network is not None else None
    given = {} if start is None else {"start": {"network": network_to_dict(start)}}
    digest = hashlib.sha256(json.dumps(given, sort_keys=True).encode()).hexdigest()[:16]
    settings = {"seed": seed, "params": p.to_dict(), "budget": paper.budget.to_dict(), "box": list(paper.box),
                "network": digest}  # fmt: skip
    ck = Checkpoint.open(out / "checkpoint.json", f"expnet study {paper.only}", settings)
    warn_unlocked()
    resumable(f"the same command: expnet {' '.join(sys.argv[1:])}")
    with PartBars() as bars, watching(watch) as observer:
        see = lambda study: contextlib.nullcontext(observer)  # noqa: E731  (one observer, every study)
        outputs = run_parts(paper, Call(seed, p, paper.budget), ck, progress=bars, watch=see, given=given)  # type: ignore[arg-type]
    (_, section), *_ = paper.sections(outputs, start=start).items()
    write_results(assemble_study(seed, p, paper.only, section), out / "results.json")
    study_figures(paper.only, section, out)
    ck.remove()
    last = {1: "study 1", 2: "study 2, pre-grounded", 3: f"study 3, EN {paper.budget.trials}"}[paper.only]
    if save_network is not None:
        save(network_from_dict(outputs[last]["network"]), save_network)
    console.print(f"wrote {out / 'results.json'}")


def study_two_objects(
    seed: int, p: Params, budget: Any, out: Path, save_network: Path | None, peers: Any = None
) -> None:
    """``expnet study two-objects``: the study, its results.json, figures and report.md; resumed from
    the checkpoint a stopped run left in --out."""
    from expnet.io.network_file import save
    from expnet.report.two_objects import write_report
    from expnet.studies import two_objects
    from expnet.studies.results import TWO_OBJECTS, assemble_study, write_results

    out = out_dir(out, "expnet study")
    warn_unlocked()
    resumable(f"the same command: expnet {' '.join(sys.argv[1:])}")
    with PartBars() as bars:
        section, net = two_objects.run_two_objects(out, seed, p, budget, peers=peers, progress=bars)
    results = assemble_study(seed, p, TWO_OBJECTS, section)
    write_results(results, out / "results.json")
    write_report(results, out)
    if save_network is not None:
        save(net, save_network)
    console.print(f"wrote {out / 'results.json'} and {out / 'report.md'}")
