"""The golden seed: ``expnet reproduce --seed 0`` (full protocol, two workers, no figures), compared
field by field with the committed tests/golden/results-seed0.json, or written over it (--write).

    python tools/golden.py            # compare; exit 1 and list the differences if any
    python tools/golden.py --write    # after a change that moves results on purpose

It is the same run as tests/studies/test_golden.py, which CI runs under the lock. A change that
moves a seed-0 number must update the committed file, so the move shows in its diff.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

from expnet.io.environment import lock_warning
from expnet.studies.reproduce import reproduce
from expnet.studies.results import differences, write_results

GOLDEN = Path(__file__).resolve().parents[1] / "tests" / "golden" / "results-seed0.json"


def run_seed0() -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        return reproduce(Path(tmp), seed=0, figures=False, workers=2)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="write the run over the committed file")
    args = parser.parse_args()
    if (line := lock_warning()) is not None:
        print(line, file=sys.stderr)
    results = run_seed0()
    if args.write:
        write_results(results, GOLDEN)
        print(f"wrote {GOLDEN}")
        return 0
    found = differences(json.loads(GOLDEN.read_text(encoding="utf-8")), results)
    for line in found:
        print(line)
    print(f"{len(found)} differences from {GOLDEN.name}")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
