"""Keep a seeded uniform random sample of a cosmic-ray session's pending mutants; skip the rest.

Usage: python scripts/mutation_sample.py SESSION.sqlite N|all [SEED] [--lines FIRST:LAST]. ``--lines``
first skips every mutant outside the module's lines FIRST..LAST (either end may be left out: ``120:`` is
from line 120 to the end), with the output "outside the tested section"; the sample is then drawn from
the rest (``all`` keeps every one). The sampled-out ones are marked "not in the random sample", so a
report can tell them from the operator filter's skips.
"""

import argparse
import random

from cosmic_ray.work_db import WorkDB, use_db
from cosmic_ray.work_item import WorkerOutcome, WorkResult


def _line_range(text: str) -> tuple[int, float]:
    first, _, last = text.partition(":")
    return int(first) if first else 1, int(last) if last else float("inf")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("session")
    parser.add_argument("size", help="mutants to keep, or 'all'")
    parser.add_argument("seed", nargs="?", type=int, default=0)
    parser.add_argument("--lines", type=_line_range, default=None, help="FIRST:LAST, 1-based, inclusive")
    args = parser.parse_args()
    with use_db(args.session, WorkDB.Mode.open) as db:
        pending = {item.job_id: item for item in db.pending_work_items}
        outside = []
        if args.lines is not None:
            first, last = args.lines
            outside = [job for job, item in pending.items()
                       if not all(first <= m.start_pos[0] <= last for m in item.mutations)]
            for job_id in outside:
                db.set_result(job_id, WorkResult(worker_outcome=WorkerOutcome.SKIPPED,
                                                 output="outside the tested section"))
        inside = sorted(set(pending) - set(outside))
        size = len(inside) if args.size == "all" else min(int(args.size), len(inside))
        keep = set(random.Random(args.seed).sample(inside, size))
        for job_id in inside:
            if job_id not in keep:
                db.set_result(job_id, WorkResult(worker_outcome=WorkerOutcome.SKIPPED,
                                                 output="not in the random sample"))
    section = f", {len(inside)} in lines {args.lines[0]}-{args.lines[1]}" if args.lines else ""
    print(f"{args.session}: kept {len(keep)} of {len(pending)} pending mutants{section} (seed {args.seed})")


if __name__ == "__main__":
    main()
