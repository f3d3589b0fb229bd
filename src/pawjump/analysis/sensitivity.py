"""One-at-a-time sensitivity (thesis section 6.2.2, Table 6.2) and the battery-voltage sweep.

Both run their parameter sets through an *evaluator* ``evaluate(param_sets, *, robot, scenario) ->
results`` (same order; each result a ``JumpResult`` with its trace, from which the failure mode is
read). The default, :func:`simulate_with_traces`, is the co-simulation's ``simulate_many`` on all cores;
tests pass a stand-in with the same signature.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import pandas as pd

from pawjump.analysis.errors import AnalysisError
from pawjump.analysis.failure_modes import FailureCriteria, classify_failure, criteria_from_reference
from pawjump.behaviours.presets import BehaviourPreset, jump_preset
from pawjump.parameters import PARAMETERS_BY_NAME, JumpParams, ParameterError
from pawjump.robot.spec import RobotSpec, load_robot
from pawjump.runs.jump import JumpResult, simulate_many

Evaluate = Callable[..., Sequence[Any]]
BATTERY_FIELD = "battery_voltage_v"


def simulate_with_traces(param_sets: Sequence[JumpParams], *, robot: RobotSpec, scenario: Any = None) -> list[JumpResult]:
    """The default evaluator: every set on all cores, traces kept (the failure modes are read from them)."""
    return simulate_many(param_sets, robot=robot, scenario=scenario, keep_trace=True)


def resolve_base(base: str | JumpParams | Mapping[str, float]) -> JumpParams:
    """The eight jump parameters of ``base``: a JumpParams, a mapping of them, or the name of any preset
    (`pawjump.PRESETS`: a behaviour preset's are its jump preset with its own overrides)."""
    if isinstance(base, JumpParams):
        return base
    if isinstance(base, str):
        return jump_preset(base)
    return JumpParams.from_mapping(base)


def preset_evaluator(preset: BehaviourPreset | str, base: JumpParams | None = None, *,
                     workers: int | None = None) -> Evaluate:
    """An evaluator that runs each parameter set as behaviour preset ``preset`` in its scene
    (`pawjump.runs.scene.preset_run`), on ``workers`` threads, traces kept: the one-at-a-time study of a
    behaviour preset. ``base`` (default: the preset's own eight jump parameters) is timed to the preset's
    step as the preset is; every other set keeps the base's timing (its rolling before the jump, its
    approach), as it keeps the base's other parameters, so a variation that jumps early or late meets the
    step early or late instead of being timed again. (Approach-timed stairs are timed again per set: their
    run is assembled from the approach of each step.)"""
    import os
    from concurrent.futures import ThreadPoolExecutor

    from pawjump.behaviours.presets import behaviour_preset
    from pawjump.runs.scene import behaviour_run, preset_run, simulate_run

    preset = behaviour_preset(preset) if isinstance(preset, str) else preset
    base = jump_preset(preset.name) if base is None else base

    def evaluate(param_sets: Sequence[JumpParams], *, robot: RobotSpec, scenario: Any = None) -> list[JumpResult]:
        timed = preset_run(preset, values=base.as_dict(), robot=robot, scenario=scenario)
        retime = timed.scene.kind == "stairs" and preset.timing == "approach" or preset.behaviour == "stairs-jump"

        def one(p: JumpParams) -> JumpResult:
            if p == base:
                return simulate_run(timed)
            if retime:
                return simulate_run(preset_run(preset, values=p.as_dict(), robot=robot, scenario=scenario))
            s = timed.setting
            return simulate_run(behaviour_run(
                timed.behaviour.name, dict(s.values), jump=p, robot=timed.robot, scene=timed.scene,
                scenario=timed.scenario, start_speed_m_s=s.start_speed_m_s, allow_body_contact=timed.allow_body_contact,
                timing=s.timing, duration_s=preset.duration_s, approach_s=timed.approach_s))

        n = min((os.cpu_count() or 1) if workers is None else workers, len(param_sets))
        if n <= 1:
            return [one(p) for p in param_sets]
        with ThreadPoolExecutor(max_workers=n) as pool:
            return list(pool.map(one, param_sets))
    return evaluate


def is_failed(result: Any) -> bool:
    """A jump failed when the simulation says so or it cleared nothing (height 0)."""
    return bool(result.failed) or not float(result.jump_height_m) > 0.0


@dataclass(frozen=True)
class SweepPoint:
    parameter: str
    value: float
    is_base: bool
    jump_height_m: float
    failed: bool
    failure_reason: str | None
    failure_mode: str | None
    failure_detail: str | None
    events: dict[str, float] | None


@dataclass(frozen=True)
class OneAtATimeResult:
    """Heights of each one-at-a-time variation; ``base_height_m`` is the base jump's."""

    base: JumpParams
    base_height_m: float
    base_failed: bool
    points: tuple[SweepPoint, ...]

    def to_df(self) -> pd.DataFrame:
        rows = [{k: v for k, v in dataclasses.asdict(p).items() if k != "events"} | (p.events or {})
                for p in self.points]
        return pd.DataFrame(rows)

    def sweep(self, name: str) -> list[SweepPoint]:
        return [p for p in self.points if p.parameter == name]

    def peaks(self) -> pd.DataFrame:
        """Per parameter: the value of the highest jump, the base value, and whether they coincide."""
        rows = []
        for name in dict.fromkeys(p.parameter for p in self.points):
            pts = self.sweep(name)
            best = max(pts, key=lambda p: p.jump_height_m)
            base_value = getattr(self.base, name)
            rows.append({"parameter": name, "base_value": base_value, "peak_value": best.value,
                         "peak_height_m": best.jump_height_m, "peak_at_base": bool(np.isclose(best.value, base_value))})
        return pd.DataFrame(rows)

    def to_json_dict(self) -> dict:
        sweeps: dict[str, list[dict]] = {}
        for p in self.points:
            sweeps.setdefault(p.parameter, []).append({
                "value": p.value, "jump_height_m": p.jump_height_m, "failed": p.failed,
                "failure_mode": p.failure_mode, "failure_reason": p.failure_reason,
            })
        return {"base": self.base.as_dict(), "base_jump_height_m": self.base_height_m, "sweeps": sweeps}


def one_at_a_time(
    vary: Mapping[str, Sequence[float]], *, base: str | JumpParams | Mapping[str, float] = "optimized",
    evaluate: Evaluate = simulate_with_traces, robot: RobotSpec | str | None = None, scenario: Any = None,
    criteria: FailureCriteria | None = None,
) -> OneAtATimeResult:
    """Vary each named parameter over its values with the others at ``base``; classify failed jumps.

    Every parameter set is built (and so validated) before anything is simulated. The base value is added
    to each sweep when missing, so each sweep shows the base point. Failure thresholds come from the base
    jump (:func:`criteria_from_reference`) when it succeeds, else from ``criteria`` / the defaults.
    """
    base_params = resolve_base(base)
    grid = _grid(vary, base_params)
    spec = load_robot(robot)
    variations = [base_params.replace(**{name: value}) for name, value in grid]
    sets = list(dict.fromkeys([base_params, *variations]))  # the base point of each sweep runs once
    by_params = dict(zip(sets, evaluate(sets, robot=spec, scenario=scenario), strict=True))
    base_result, rest = by_params[base_params], [by_params[v] for v in variations]
    crit = criteria or FailureCriteria()
    if criteria is None and not is_failed(base_result):
        crit = criteria_from_reference(base_result, spec, crit)
    points = tuple(_point(name, value, getattr(base_params, name), r, spec, crit)
                   for (name, value), r in zip(grid, rest))
    return OneAtATimeResult(base=base_params, base_height_m=float(base_result.jump_height_m),
                            base_failed=is_failed(base_result), points=points)


def _grid(vary: Mapping[str, Sequence[float]], base: JumpParams) -> list[tuple[str, float]]:
    if not vary:
        raise AnalysisError("vary: give at least one parameter to vary (NAME=v1,v2,...)")
    grid = []
    for name, values in vary.items():
        if name not in PARAMETERS_BY_NAME:
            raise ParameterError(f"vary: unknown parameter {name!r}; allowed: {', '.join(PARAMETERS_BY_NAME)}")
        vals = [float(v) for v in values]
        if not vals:
            raise AnalysisError(f"vary: {name} has no values")
        base_value = getattr(base, name)
        if not any(np.isclose(v, base_value) for v in vals):
            vals.append(base_value)
        for v in sorted(vals):
            base.replace(**{name: v})  # validates: raises ParameterError naming the field
            grid.append((name, v))
    return grid


def _point(name: str, value: float, base_value: float, result: Any, robot: RobotSpec,
           crit: FailureCriteria) -> SweepPoint:
    failed = is_failed(result)
    diagnosis = classify_failure(result, robot, crit) if failed else None
    return SweepPoint(
        parameter=name, value=value, is_base=bool(np.isclose(value, base_value)),
        jump_height_m=float(result.jump_height_m), failed=failed,
        failure_reason=result.failure_reason,
        failure_mode=diagnosis.mode if diagnosis else None,
        failure_detail=diagnosis.detail if diagnosis else None,
        events=diagnosis.events.as_dict() if diagnosis and diagnosis.events else None,
    )


# ---------------------------------------------------------------- battery voltage (section 6.2.2)

BATTERY_DEFAULT_V = (36.0, 36.5, 37.0, 37.2, 37.5, 38.0, 38.5, 39.0)


@dataclass(frozen=True)
class BatterySweepResult:
    """The height of one parameter set at each battery voltage (``pawjump analyze battery``): heights in m,
    0 for a failed jump, with its reason."""

    params: JumpParams
    voltages_v: tuple[float, ...]
    heights_m: tuple[float, ...]
    failed: tuple[bool, ...]
    failure_reasons: tuple[str | None, ...]

    def to_df(self) -> pd.DataFrame:
        return pd.DataFrame({"battery_voltage_v": self.voltages_v, "jump_height_m": self.heights_m,
                             "failed": self.failed, "failure_reason": self.failure_reasons})

    def to_json_dict(self) -> dict:
        return {"params": self.params.as_dict(),
                "points": self.to_df().replace({np.nan: None}).to_dict(orient="records")}


def battery_sweep(
    voltages_v: Sequence[float] = BATTERY_DEFAULT_V, *, params: str | JumpParams | Mapping[str, float] = "optimized",
    robot: RobotSpec | str | None = None, evaluate: Evaluate = simulate_with_traces, scenario: Any = None,
) -> BatterySweepResult:
    """Height of ``params`` (default the optimized preset) for each battery voltage (thesis: 36-39 V)."""
    volts = tuple(float(v) for v in voltages_v)
    if not volts:
        raise AnalysisError("voltages: give at least one battery voltage")
    for v in volts:
        if not (np.isfinite(v) and 0.0 < v <= 100.0):
            raise AnalysisError(f"{BATTERY_FIELD}: must be in (0, 100] V, got {v}")
    if getattr(scenario, BATTERY_FIELD, None) is not None:
        raise AnalysisError(f"scenario: its {BATTERY_FIELD} ({getattr(scenario, BATTERY_FIELD)} V) would override "
                            "the swept robot voltage; pass a scenario without it")
    jp = resolve_base(params)
    spec = load_robot(robot)
    results = [evaluate([jp], robot=spec.replace(**{BATTERY_FIELD: v}), scenario=scenario)[0] for v in volts]
    return BatterySweepResult(
        params=jp, voltages_v=volts, heights_m=tuple(float(r.jump_height_m) for r in results),
        failed=tuple(is_failed(r) for r in results), failure_reasons=tuple(r.failure_reason for r in results))
