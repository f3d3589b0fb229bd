"""One line per cosmic-ray session: mutants in the module (after the operator filter), in the sample,
run, killed (timeouts apart), survived, incompetent, the score (killed / (killed + survived)) with its
95 % binomial interval, then every survivor with its diff.

Usage: python scripts/mutation_summary.py SESSION.sqlite [--name LABEL]
"""

import argparse
import math

from cosmic_ray.work_db import WorkDB, use_db
from cosmic_ray.work_item import TestOutcome, WorkerOutcome


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("session")
    parser.add_argument("--name", default=None)
    args = parser.parse_args()
    with use_db(args.session, WorkDB.Mode.open) as db:
        total = db.num_work_items
        done = list(db.completed_work_items)
        pending = sum(1 for _ in db.pending_work_items)
    skipped = {}
    killed = timeouts = incompetent = 0
    survivors = []
    for item, result in done:
        if result.worker_outcome == WorkerOutcome.SKIPPED:
            reason = result.output or "operator filter"
            skipped[reason] = skipped.get(reason, 0) + 1
        elif result.test_outcome == TestOutcome.SURVIVED:
            survivors.append((item, result))
        elif result.test_outcome == TestOutcome.KILLED:
            killed += 1
            timeouts += result.output == "timeout"
        else:
            incompetent += 1
    filtered = sum(n for reason, n in skipped.items() if reason not in ("not in the random sample",
                                                                          "outside the tested section"))
    in_module = total - filtered - skipped.get("outside the tested section", 0)
    sample = in_module - skipped.get("not in the random sample", 0)
    scored = killed + len(survivors)
    score = killed / scored if scored else float("nan")
    half = 1.96 * math.sqrt(score * (1 - score) / scored) if scored else float("nan")
    print(f"== {args.name or args.session}: {in_module} mutants, sample {sample}, run {scored + incompetent} "
          f"({pending} pending), killed {killed} (of which {timeouts} timeouts), survived {len(survivors)}, "
          f"incompetent {incompetent}: score {100 * score:.1f} % (95 % CI +-{100 * half:.0f} %)")
    for item, result in survivors:
        m = item.mutations[0]
        print(f"-- survivor {item.job_id[:8]} line {m.start_pos[0]} {m.operator_name} #{m.occurrence}")
        print("\n".join(line for line in (result.diff or "").splitlines() if line[:1] in "+-" and line[:3] not in ("+++", "---")))


if __name__ == "__main__":
    main()
