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

from pawjump.study import store
from pawjump.analysis import AnalysisError, fit_response_surface, load_study
from pawjump.optimize import OptimizerSettings, default_space, make_optimizer
from pawjump.optimize.driver import run
from pawjump.optimize.evaluators import make_evaluator
from pawjump.optimize.objectives import SimulationObjective

ANALYSED = ["omega2", "t_w"]   # a quadratic in two parameters needs only 7 successful trials


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--evaluations", type=int, default=60, help="simulations to run")
    parser.add_argument("--population", type=int, default=10, help="CMA-ES population")
    parser.add_argument("--workers", type=int, default=0, help="0: in this process; N: N local processes")
    parser.add_argument("--robot", default="paw-light-drive",
                        help="bundled robot or TOML file (default paw-light-drive: the physical PAW does not jump)")
    parser.add_argument("--out", type=Path, default=Path("out/examples"), help="folder for the study database")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    url = f"sqlite:///{(args.out / 'example.db').resolve()}"

    space = default_space()
    settings = OptimizerSettings(optimizer="cmaes", population=args.population, seed=1)
    study_name = f"cmaes-example-{args.evaluations}"
    if store.study_exists(url, study_name):
        raise SystemExit(f"study {study_name!r} already exists in {url}; delete the file or change --evaluations")
    study = store.open_study(url, study_name, config=settings.resume_config(space), resume=False)
    evaluator = make_evaluator(SimulationObjective(robot=args.robot), workers=args.workers)
    try:
        result = run(make_optimizer(settings, space), evaluator, study, budget=args.evaluations)
    finally:
        evaluator.close()
    print(f"best of {result.evaluations} jumps: {result.best_height_m * 1000:.1f} mm")
    for name, value in (result.best_params or {}).items():
        print(f"  {name:9s} {value:8.4f}")

    data = load_study(url, study_name, ANALYSED)
    try:
        rsm = fit_response_surface(data.X, data.y, data.names)
    except AnalysisError as exc:   # too few successful trials, or all heights equal (e.g. --robot paw)
        print(f"response surface skipped: {exc}")
        return
    print(f"response surface on {', '.join(ANALYSED)} over {rsm.n} successful trials: R^2 = {rsm.r2:.3f}")
    print(rsm.parameter_t_ranking().to_string())


if __name__ == "__main__":
    main()
