"""Every figure of README.md and docs/, made from committed data, and the check that none is stale.

    python tools/figures.py            # make every figure again
    python tools/figures.py home gif   # make these
    python tools/figures.py --check    # exit 1 naming each figure whose data or image changed

Each figure is made by one function below from files committed under ``docs/data/`` (the GIF by
running the simulated robot with a committed network). ``docs/img/figures.json`` records, per
figure, the SHA-256 of each input file and of the image made, and the simulator that made its data
(``environment.simulator`` of its results files, or the one the GIF ran on). ``--check`` fails when
an input or an image no longer has its recorded hash (the figure is stale, or was edited by hand),
when an image under docs/ is not made here, and when a page shows an image that does not exist or an
image is shown by no page. tests/test_figures.py runs the check in CI.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import subprocess
import sys
import tempfile
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
DATA = DOCS / "data"
NETWORKS = DATA / "networks"  # seed 0's study-1 networks and the results.json of the run that made them
MANIFEST = DOCS / "img" / "figures.json"
IMAGES = (".png", ".gif", ".svg", ".jpg")
GIF_WIDTH = 880  # the video's own width (camera | floor | network): its text is legible at 1:1


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _simulators(paths: list[Path]) -> list[str]:
    """The simulators recorded in results files among ``paths`` (JSON with ``environment``)."""
    found = set()
    for path in paths:
        try:
            env = json.loads(path.read_text(encoding="utf-8")).get("environment") or {}
        except (ValueError, AttributeError):
            continue
        if isinstance(env, dict) and "python" in env:
            found.add(env.get("simulator") or "not recorded")
    return sorted(found)


def home(out: Path) -> tuple[list[Path], list[str]]:
    """Figure 5 of seed 0's study-1 networks after runs 1, 5 and 20, without per-experience labels."""
    from expnet.core.goals import goal
    from expnet.io.network_file import load
    from expnet.report.figures import figure5

    inputs = [NETWORKS / f"study1_run{k:02d}.json" for k in (1, 5, 20)]
    networks = [(f"after run {k}", load(p)) for k, p in zip((1, 5, 20), inputs, strict=True)]
    figure5(networks, goal(haptic=True), out, labels=False)
    return [*inputs, SWEEP_SEED0], _simulators([SWEEP_SEED0])


def gif(out: Path) -> tuple[list[Path], list[str]]:
    """A grounded run: ``expnet run`` with seed 0's network after study 1, to the beam, as the
    video's three panels (camera and blob | the floor from above | the network) at full size."""
    from imageio_ffmpeg import get_ffmpeg_exe

    from expnet.io.fingerprint import simulator_fingerprint

    network = NETWORKS / "study1.json"
    with tempfile.TemporaryDirectory() as tmp:
        video = Path(tmp) / "run.mp4"
        subprocess.run(
            [sys.executable, "-m", "expnet.cli", "run", "--network", str(network), "--seed", "0",
             "--duration", "60", "--video", str(video)],
            check=True, stdout=subprocess.DEVNULL,
        )  # fmt: skip
        palette = f"fps=4,scale={GIF_WIDTH}:-1:flags=lanczos"
        subprocess.run(
            [get_ffmpeg_exe(), "-loglevel", "error", "-y", "-i", str(video), "-filter_complex",
             f"[0:v]{palette},split[a][b];[a]palettegen=max_colors=32[p];[b][p]paletteuse=dither=none",
             str(out)],
            check=True,
        )  # fmt: skip
    return [network, SWEEP_SEED0], [simulator_fingerprint()]


def peers(out: Path) -> tuple[list[Path], list[str]]:
    """The peers' learning curves over the committed seeds (``docs/data/peers``)."""
    from expnet.studies.peer_runs import read_peers
    from expnet.sweep.peers import learning_curves

    inputs = sorted((DATA / "peers").glob("seed*.json"))
    learning_curves([read_peers(p) for p in inputs], out)
    return inputs, _simulators(inputs)


def two_objects(out: Path) -> tuple[list[Path], list[str]]:
    """The two-object study over its committed seeds (``docs/data/two-objects``)."""
    from expnet.core.params import Params
    from expnet.studies.results import read_results
    from expnet.sweep.two_objects import figure, summarise_two_objects

    inputs = sorted((DATA / "two-objects").glob("seed-*.json"))
    docs = [read_results(p) for p in inputs]
    summary = summarise_two_objects([{"seed": d["seed"], "results": d} for d in docs], False, Params())
    figure(summary, out)
    return inputs, _simulators(inputs)


@cache
def _sweep_summary() -> tuple[list[Path], dict[str, Any]]:
    """The 30-seed sweep's files (``docs/data/sweep``) and ``expnet sweep``'s summary of them, read
    once for the three figures made from them."""
    from expnet.core.params import Params
    from expnet.studies.results import read_results
    from expnet.sweep.run import aggregate

    inputs = sorted((DATA / "sweep").glob("seed-*.json"))
    docs = [read_results(p) for p in inputs]
    summary = aggregate([{"seed": d["seed"], "results": d} for d in docs], False, Params())
    return inputs, summary


def sweep_study1(out: Path) -> tuple[list[Path], list[str]]:
    """Figure 6 over seeds: study 1's time per run, mean and 95% band, random exploration's beside."""
    from expnet.sweep.figures import study_bands

    inputs, summary = _sweep_summary()
    reference = summary["headlines"].get("study1_random_s")
    study_bands(summary, ["en_study1"], "Study 1: the beam", out, reference=reference)
    return inputs, _simulators(inputs)


def sweep_study2(out: Path) -> tuple[list[Path], list[str]]:
    """Figures 7–8 over seeds: study 2's time per run, the network from study 1 against an empty one."""
    from expnet.sweep.figures import study_bands

    inputs, summary = _sweep_summary()
    study_bands(summary, ["en_study2_pregrounded", "en_study2_fresh"], "Study 2: the box", out)
    return inputs, _simulators(inputs)


def sweep_headlines(out: Path) -> tuple[list[Path], list[str]]:
    """Every headline's mean and 95% interval over seeds, Figures 9–10's (study 3) among them."""
    from expnet.sweep.figures import headline_intervals

    inputs, summary = _sweep_summary()
    headline_intervals(summary, out)
    return inputs, _simulators(inputs)


SWEEP_SEED0 = NETWORKS / "results.json"  # the run the networks came from: its simulator
FIGURES: dict[str, tuple[Path, Callable[[Path], tuple[list[Path], list[str]]]]] = {
    "home": (DOCS / "img" / "fig5_networks.png", home),
    "gif": (DOCS / "grounded_run.gif", gif),
    "peers": (DOCS / "img" / "peers.png", peers),
    "two-objects": (DOCS / "img" / "two-objects.png", two_objects),
    "sweep-study1": (DOCS / "img" / "sweep_study1.png", sweep_study1),
    "sweep-study2": (DOCS / "img" / "sweep_study2.png", sweep_study2),
    "sweep-headlines": (DOCS / "img" / "sweep_headlines.png", sweep_headlines),
}


def _manifest() -> dict[str, Any]:
    if not MANIFEST.exists():
        return {}
    data = json.loads(MANIFEST.read_text(encoding="utf-8"))
    if not isinstance(data, dict):
        raise SystemExit(f"{MANIFEST.relative_to(ROOT)}: not a JSON object")
    return data


def make(names: list[str]) -> None:
    from expnet.io.files import write_atomic

    manifest = _manifest()
    for name in names:
        path, maker = FIGURES[name]
        inputs, sims = maker(path)
        rel = path.relative_to(ROOT).as_posix()
        manifest[rel] = {
            "made_by": f"python tools/figures.py {name}",
            "inputs": {p.relative_to(ROOT).as_posix(): _sha(p) for p in inputs},
            "image": _sha(path),
            "simulators": sims,
        }
        print(f"wrote {rel} from {len(inputs)} file{'s' * (len(inputs) != 1)}", flush=True)
    write_atomic(MANIFEST, json.dumps(dict(sorted(manifest.items())), indent=1) + "\n")


def problems() -> list[str]:
    """What ``--check`` fails on, one line each (nothing when every figure is current)."""
    manifest, found = _manifest(), []
    made = {path.relative_to(ROOT).as_posix(): name for name, (path, _) in FIGURES.items()}
    images = sorted(p for p in DOCS.rglob("*") if p.suffix in IMAGES and "data" not in p.parts)
    for image in images:
        rel = image.relative_to(ROOT).as_posix()
        entry = manifest.get(rel)
        if rel not in made:
            found.append(f"{rel}: no function of tools/figures.py makes it")
        elif entry is None:
            found.append(f"{rel}: not made yet (python tools/figures.py {made[rel]})")
        elif _sha(image) != entry["image"]:
            found.append(f"{rel}: not the image tools/figures.py made (edited by hand?)")
        else:
            for source, sha in entry["inputs"].items():
                if not (ROOT / source).exists() or _sha(ROOT / source) != sha:
                    found.append(
                        f"{rel}: {source} changed since it was made (python tools/figures.py {made[rel]})"
                    )
    pages = [ROOT / "README.md", *sorted(DOCS.rglob("*.md"))]
    shown: set[str] = set()
    for page in pages:
        for target in re.findall(r"!\[[^\]]*\]\(([^)\s]+)", page.read_text(encoding="utf-8")):
            where = (page.parent / target).resolve()
            if not where.exists():
                found.append(f"{page.relative_to(ROOT)}: shows {target}, which does not exist")
            elif where.is_relative_to(ROOT):
                shown.add(where.relative_to(ROOT).as_posix())
    found += [f"{rel}: shown by no page" for rel in made if rel not in shown]
    return found


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help=f"figures to make: {', '.join(FIGURES)} (default: all)")
    parser.add_argument("--check", action="store_true", help="fail on a stale, hand-made or unshown figure")
    args = parser.parse_args()
    unknown = [n for n in args.names if n not in FIGURES]
    if unknown:
        parser.error(f"no figure {', '.join(unknown)}: one of {', '.join(FIGURES)}")
    if args.check:
        found = problems()
        for line in found:
            print(line)
        print(f"{len(FIGURES)} figures: {'all current' if not found else f'{len(found)} problems'}")
        return 1 if found else 0
    make(args.names or list(FIGURES))
    return 0


if __name__ == "__main__":
    sys.exit(main())
