"""pycma's surrogate-assisted lq-CMA-ES (``cma.fmin_lq_surr2``) behind the ask/tell interface.

lq-CMA-ES (Hansen 2019) fits a linear-quadratic model of the fitness to the evaluated points and, each
generation, evaluates only as many of the population as the model needs to rank them (Kendall tau at
least 0.85); the rest are ranked on the model. pycma runs that loop itself and calls the objective one
point at a time (``cma.fitness_models.SurrogatePopulation``), so this wrapper inverts it: pycma's
``fmin_lq_surr2`` runs on a thread of its own, each call of its objective hands one point to the driver
(``ask`` returns a batch of one) and waits for its height (``tell``). The two threads run in lockstep,
so the run is a deterministic function of the seed and the heights told, and the driver stores and
replays every evaluation as for any other optimizer.

Coordinates are the unit cube (pycma's bounds [0, 1]); the start is the seed individual clipped into
the box, step size ``sigma0``; IPOP restarts (``restarts``, population x2) from uniformly random points.
pycma draws from NumPy's global random state: the wrapper keeps a state of its own and swaps it in only
while pycma's thread runs (the caller's thread is then blocked), so nothing outside sees or disturbs it.
"""

from __future__ import annotations

import contextlib
import queue
import threading
import weakref
from typing import Any, Mapping, Sequence

import numpy as np

from pawjump.optimize.base import BestTracker, StopRules, TrackedOptimizer, clean_heights, start_vector
from pawjump.optimize.space import OptimizeError, SearchSpace


class _Closed(Exception):
    """Raised inside pycma's thread to end it when the optimizer is dropped."""


class _Inverted:
    """pycma's ``fmin_lq_surr2`` on a thread, one objective call at a time through two queues.

    The thread draws from NumPy's global random state with ``random_state`` swapped in (by :meth:`step`,
    on the caller's thread, before it hands control over); it holds no reference to the optimizer, so the
    optimizer can be collected (which ends the thread)."""

    def __init__(self, run, random_state) -> None:
        self._points: queue.Queue = queue.Queue(maxsize=1)   # pycma -> driver: ("point", x) | ("done", r) | ("error", e)
        self._values: queue.Queue = queue.Queue(maxsize=1)   # driver -> pycma: a value, or _Closed
        self._run = run
        self._random_state = random_state
        self._thread = threading.Thread(target=self._main, name="lq-cmaes", daemon=True)

    def objective(self, x) -> float:
        """What pycma calls (on its thread): hand ``x`` over, block until the driver tells its value."""
        self._random_state = np.random.get_state()
        self._points.put(("point", np.asarray(x, dtype=float).copy()))
        value = self._values.get()
        if value is _Closed:
            raise _Closed
        return value

    def _main(self) -> None:
        try:
            self._points.put(("done", self._run(self.objective)))
        except _Closed:
            pass
        except BaseException as exc:  # handed to the driver's thread, raised there
            self._points.put(("error", exc))

    def step(self, value: float | None) -> tuple[str, Any]:
        """Start pycma (``value`` None) or resume it with ``value``; the next message it sends. The
        caller's global random state is restored before this returns."""
        caller = np.random.get_state()
        np.random.set_state(self._random_state)
        try:
            if value is None:
                self._thread.start()
            else:
                self._values.put(value)
            kind, payload = self._points.get()
        finally:
            np.random.set_state(caller)
        if kind == "error":
            raise payload
        return kind, payload

    def close(self) -> None:
        if self._thread.is_alive():
            with contextlib.suppress(queue.Full):
                self._values.put_nowait(_Closed)


class LQCMAES(TrackedOptimizer):
    name = "lq-cmaes"

    def __init__(
        self,
        space: SearchSpace,
        *,
        seed: int = 0,
        start: Mapping[str, float] | None = None,
        sigma0: float = 0.15,
        population: int | None = None,
        restarts: int = 9,
        stop_rules: StopRules = StopRules(),
    ) -> None:
        if not (0 < sigma0 <= 1):
            raise OptimizeError(f"sigma0: must be in (0, 1] (unit-cube step size), got {sigma0}")
        if int(restarts) != restarts or restarts < 0:
            raise OptimizeError(f"restarts: must be a non-negative integer, got {restarts}")
        self.space = space
        self.population = 1          # pycma asks for one true evaluation at a time
        self._rules = stop_rules
        self._tracker = BestTracker()
        self._asked: list[dict[str, float]] | None = None
        self.done: dict[str, Any] = {}
        x0 = start_vector(space, start, clip=True)
        first = np.full(len(space), 0.5) if x0 is None else space.to_unit(x0)
        pending_first = [first]

        def x0_for_run() -> np.ndarray:
            """The seed individual for pycma's first run, then uniformly random points (on pycma's thread,
            from its random state)."""
            return pending_first.pop() if pending_first else np.random.uniform(0.0, 1.0, len(space))

        # pycma treats seed 0 as "from the clock": shift so every integer seed is reproducible
        cma_seed = int(seed) % (2**31 - 2) + 1
        options = {"seed": cma_seed, "bounds": [0.0, 1.0], "verbose": -9, "verb_disp": 0, "verb_log": 0,
                   # whole generations of failed (zero-height) jumps happen: don't stop on flat fitness
                   "tolfun": 0.0, "tolfunhist": 0.0, "tolflatfitness": 10**9}
        if population is not None:
            options["popsize"] = int(population)

        def run(objective):
            import cma

            # (no redirect_stdout here: it is process-wide and would swallow the driver's output while
            # this thread waits; verbose -9 keeps pycma quiet)
            _, es = cma.fmin_lq_surr2(objective, x0_for_run, float(sigma0), options,
                                      restarts=int(restarts), incpopsize=2)
            return {f"cma_{k}": (v.item() if isinstance(v, np.generic) else v) for k, v in dict(es.stop()).items()}

        self._inverted = _Inverted(run, np.random.RandomState(cma_seed).get_state())
        weakref.finalize(self, self._inverted.close)
        self._receive(self._inverted.step(None))

    def _receive(self, message: tuple[str, Any]) -> None:
        kind, payload = message
        if kind == "done":
            self._next, self.done = None, payload or {"cma_restarts_done": True}
        else:
            self._next = self.space.mapping(self.space.from_unit(np.clip(payload, 0.0, 1.0)))

    def ask(self) -> list[dict[str, float]]:
        self._check_can_ask()
        if self._next is None:
            raise OptimizeError("ask: lq-CMA-ES has finished (see stop())")
        self._asked = [dict(self._next)]
        return [dict(self._next)]

    def tell(self, param_sets: Sequence[Mapping[str, float]], heights: Sequence[float]) -> None:
        self._check_can_tell()
        values = clean_heights(heights, len(self._asked))
        self._tracker.update(list(param_sets), values)
        self._asked = None
        self._receive(self._inverted.step(-float(values[0])))   # pycma minimizes

    def stop(self) -> dict[str, Any]:
        return {**self._rules.reasons(self._tracker.history), **self.done}

    def close(self) -> None:
        """End pycma's thread now (it also ends when the optimizer is collected)."""
        self._inverted.close()

