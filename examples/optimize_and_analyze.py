"""Optimize the running jump with CMA-ES on a small budget, store it, then fit a response surface.

    python examples/optimize_and_analyze.py --evaluations 60 --out out/examples

The study is an ordinary Optuna study (``optuna-dashboard sqlite:///out/examples/example.db``).

It runs on the comparison robot ``paw-light-drive`` by default: since the issue-9 centre-of-mass fix the
physical PAW (``--robot paw``) clears 0 mm on nearly every jump of a small budget, and a response surface
of all-equal heights is undefined. PAW-light-drive keeps the old, non-physical light hip drive and high
centre of mass, and still jumps.
"""

import argparse
from pathlib import Path

import pawjump.analysis
import pawjump.optimize

ANALYSED = ["omega2", "t_w"]   # a quadratic in two parameters needs only 7 successful trials


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--evaluations", type=int, default=60, help="simulations to run")
    parser.add_argument("--population", type=int, default=10, help="CMA-ES population")
    parser.add_argument("--workers", type=int, default=0, help="0: in this process; N: N local threads")
    parser.add_argument("--robot", default="paw-light-drive",
                        help="bundled robot or TOML file (default paw-light-drive: the physical PAW does not jump)")
    parser.add_argument("--out", type=Path, default=Path("out/examples"), help="folder for the study database")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    url = f"sqlite:///{(args.out / 'example.db').resolve()}"
    study = f"cmaes-example-{args.evaluations}"

    try:
        best = pawjump.optimize.optimize_jump(optimizer="cmaes", evaluations=args.evaluations,
                                              population=args.population, seed=1, robot=args.robot,
                                              storage=url, study=study, workers=args.workers)
    except pawjump.optimize.StoreError as exc:   # the study is already in the file
        raise SystemExit(f"{exc} (delete {args.out / 'example.db'} or change --evaluations)") from None
    print(f"best of {best.evaluations} jumps on {best.robot}: {best.best_height_m * 1000:.1f} mm")
    for name, value in (best.best_params or {}).items():
        print(f"  {name:9s} {value:8.4f}")
    for warning in best.warnings:
        print(f"warning: {warning}")

    try:
        data, rsm = pawjump.analysis.study_response_surface(url, study, ANALYSED)
    except pawjump.analysis.AnalysisError as exc:   # too few successful trials, or all heights equal (--robot paw)
        print(f"response surface skipped: {exc}")
        return
    print(f"response surface on {', '.join(ANALYSED)} over {rsm.n} successful trials: "
          f"R^2 = {rsm.r2:.3f}, cross-validated R^2 = {rsm.r2_cv:.3f}")
    for warning in pawjump.analysis.fit_warnings(rsm):
        print(f"warning: {warning}")
    print(rsm.parameter_t_ranking().to_string())


if __name__ == "__main__":
    main()
