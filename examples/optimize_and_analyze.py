"""Optimize the running jump with CMA-ES on a small budget, store it, then fit a response surface.

    python examples/optimize_and_analyze.py --evaluations 60 --out out/examples

The study is an ordinary Optuna study (``optuna-dashboard sqlite:///out/examples/example.db``).
"""

import argparse
from pathlib import Path

from pawjump import store
from pawjump.analysis import DegenerateResponseError, TooFewTrialsError, fit_response_surface, load_study
from pawjump.optimize import OptimizerSettings, default_space, make_optimizer
from pawjump.optimize.driver import run
from pawjump.optimize.evaluators import make_evaluator
from pawjump.optimize.objectives import SimulationObjective

ANALYSED = ["omega2", "t_w"]   # a quadratic in two parameters needs only 7 successful trials
# The bundled physical PAW does not take off (docs/calibration.md): every height would be 0 and there would
# be no surface to fit; PAW-light-drive, the comparison robot that jumps like the thesis's simulation, does.
ROBOT = "paw-light-drive"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--evaluations", type=int, default=60, help="simulations to run")
    parser.add_argument("--population", type=int, default=10, help="CMA-ES population")
    parser.add_argument("--workers", type=int, default=0, help="0: in this process; N: N local processes")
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
    evaluator = make_evaluator(SimulationObjective(robot=ROBOT), workers=args.workers)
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
    except (TooFewTrialsError, DegenerateResponseError) as exc:
        print(f"response surface skipped: {exc}")
        return
    print(f"response surface on {', '.join(ANALYSED)} over {rsm.n} successful trials: R^2 = {rsm.r2:.3f}")
    print(rsm.parameter_t_ranking().to_string())


if __name__ == "__main__":
    main()
