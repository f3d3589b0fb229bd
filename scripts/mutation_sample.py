"""Keep a seeded uniform random sample of a cosmic-ray session's pending mutants; skip the rest.

Usage: python scripts/mutation_sample.py SESSION.sqlite N [SEED]. The skipped ones are marked with the
output "not in the random sample", so a report can tell them from the operator filter's skips.
"""

import random
import sys

from cosmic_ray.work_db import WorkDB, use_db
from cosmic_ray.work_item import WorkerOutcome, WorkResult


def main() -> None:
    session, size = sys.argv[1], int(sys.argv[2])
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 0
    with use_db(session, WorkDB.Mode.open) as db:
        pending = sorted(item.job_id for item in db.pending_work_items)
        keep = set(random.Random(seed).sample(pending, min(size, len(pending))))
        for job_id in pending:
            if job_id not in keep:
                db.set_result(job_id, WorkResult(worker_outcome=WorkerOutcome.SKIPPED,
                                                 output="not in the random sample"))
    print(f"{session}: kept {len(keep)} of {len(pending)} pending mutants (seed {seed})")


if __name__ == "__main__":
    main()
