"""Failure mode of a jump read from its trace (thesis section 6.2.2, Figures 6.6-6.8), not from parameters.

Read from the simulation's ``Trace`` by its named columns (the rear quantities are the mean of the two
rear legs, ``pawjump.plant.legs.FRONT``): ``time_s``; ``body_pitch_rad`` (nose up positive; the pitch rate is
its time derivative); ``leg_compression_m`` (rear spring compression, positive compressed);
``hip_angle_rad`` (rear hip angle relative to the body, Figure 5.3); ``cg_z_m`` (the CG's vertical
velocity is its derivative); ``wheel_speed_rad_s`` (rear wheel speed). Half the robot's body length
(``RobotSpec.body_length_m``) turns the pitch rate into the body tips' speed.

Events, inside the jump window from the end of acceleration (0.5 s, Table 5.2) to takeoff (the
``takeoff_time_s`` metric when finite) or else ``FailureCriteria.window_end_s``:

- brake onset ``t_b``: time of the highest measured rear wheel speed in the window; after it the wheels
  slow towards omega3 and the braking compresses the rear springs (phase c of Figure 5.2);
- peak compression: time ``t_c`` of the largest rear compression between ``t_b`` and the window end
  (compression from the front legs' thrust before the brake does not count);
- rotation onset ``t_rot``: first time the rear hip angle has moved ``rotation_fraction`` of the total
  rotation seen in the window away from its value at the window start (never, when the total is below
  ``min_rotation_rad``); ``rotation_lead_s = t_c - t_rot`` (positive: rotation began before the peak);
- release ``t_rel``: first time after ``t_c`` the compression falls below ``release_fraction`` of its peak;
- ``pitch_share`` at ``t_rel``: with v_rot = |pitch rate| * half the body length (the body tips' speed from
  pitching) and v_up = max(CG vertical velocity, 0), ``v_rot^2 / (v_rot^2 + v_up^2)``, the share of the
  body's speed that is pitch rather than lift, in [0, 1]; 0 when v_rot < 0.05 m/s (not pitching).

Modes, first match wins (the order is the order in which the causes act during the jump):

1. ``premature_compression``: body pitch at peak compression below ``pitch_ready_rad``: the rear legs
   were compressed before the body was pitched (Figure 6.6, t_w early);
2. ``late_rotation``: ``rotation_lead_s < min_rotation_lead_s``: the rear legs began to rotate after the
   springs had started releasing, so the energy went backwards (Figure 6.7, t_r1 late);
3. ``early_rotation``: ``rotation_lead_s > max_rotation_lead_s`` (the legs rotated long before the
   springs were loaded) or ``pitch_share > max_pitch_share`` (the energy went into pitch rather than
   lift) (Figure 6.8, t_r1 early);
4. ``unclassified`` otherwise; ``simulation_error`` when the simulation diverged or went non-finite;
   ``trace_incomplete`` when the result carries no trace or the window holds too few samples.

Absolute thresholds are defaults only; :func:`criteria_from_reference` derives them from a successful
reference jump (the sweep's base), which is what :func:`pawjump.analysis.one_at_a_time` uses.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from pawjump.plant.legs import FRONT
from pawjump.parameters import ACCELERATION_TIME_S
from pawjump.robot.spec import RobotSpec
from pawjump.plant.trace import Trace

MODES = ("premature_compression", "late_rotation", "early_rotation", "unclassified", "simulation_error",
         "trace_incomplete")


@dataclass(frozen=True)
class FailureCriteria:
    """Thresholds of the classifier (SI units)."""

    pitch_ready_rad: float = 0.10
    min_rotation_lead_s: float = 0.0
    max_rotation_lead_s: float = 0.10
    max_pitch_share: float = 0.5
    min_pitch_speed_m_s: float = 0.05
    rotation_fraction: float = 0.2
    min_rotation_rad: float = 0.05
    release_fraction: float = 0.5
    window_start_s: float = ACCELERATION_TIME_S
    window_end_s: float = 0.85


@dataclass(frozen=True)
class TraceEvents:
    """The measured events of one jump (NaN where undefined); see the module docstring."""

    brake_onset_s: float
    peak_compression_m: float
    peak_compression_time_s: float
    pitch_at_peak_compression_rad: float
    rotation_onset_s: float
    rotation_lead_s: float
    release_time_s: float
    pitch_share: float

    def as_dict(self) -> dict[str, float]:
        return {k: float(v) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class Diagnosis:
    mode: str
    detail: str
    events: TraceEvents | None


class TraceIncomplete(KeyError):
    pass


def measure_events(trace: Trace, robot: RobotSpec, criteria: FailureCriteria = FailureCriteria(), *,
                   takeoff_time_s: float | None = None) -> TraceEvents:
    """Events of the jump window of ``trace`` (a run of ``robot``); raises :class:`TraceIncomplete` when
    the window holds fewer than 3 samples."""
    t = trace.time_s
    pitch = trace["body_pitch_rad"]
    rate = np.gradient(pitch, t)
    comp = _rear(trace, "leg_compression_m")
    hip = _rear(trace, "hip_angle_rad")
    vz = np.gradient(trace["cg_z_m"], t)
    wheel = _rear(trace, "wheel_speed_rad_s")
    end = criteria.window_end_s
    if takeoff_time_s is not None and np.isfinite(takeoff_time_s) and takeoff_time_s > criteria.window_start_s:
        end = takeoff_time_s
    w = np.flatnonzero((t >= criteria.window_start_s) & (t <= end))
    if len(w) < 3:
        raise TraceIncomplete(f"time_s: fewer than 3 samples between {criteria.window_start_s} and {end} s")
    ib = w[np.argmax(wheel[w])]
    braked = w[w >= ib]
    ic = braked[np.argmax(comp[braked])]
    t_rot = _rotation_onset(t[w], hip[w], criteria)
    after = w[w >= ic]
    released = after[comp[after] < criteria.release_fraction * comp[ic]]
    irel = released[0] if len(released) else w[-1]
    share = _pitch_share(rate[irel], vz[irel], 0.5 * robot.body_length_m, criteria)
    return TraceEvents(
        brake_onset_s=float(t[ib]), peak_compression_m=float(comp[ic]), peak_compression_time_s=float(t[ic]),
        pitch_at_peak_compression_rad=float(pitch[ic]), rotation_onset_s=t_rot,
        rotation_lead_s=float(t[ic] - t_rot), release_time_s=float(t[irel]), pitch_share=share,
    )


def _rear(trace: Trace, block: str) -> np.ndarray:
    """The mean of the two rear legs' columns of a four-leg block."""
    return trace[block][:, ~FRONT].mean(axis=1)


def classify_events(events: TraceEvents, criteria: FailureCriteria = FailureCriteria()) -> Diagnosis:
    e, c = events, criteria
    if e.pitch_at_peak_compression_rad < c.pitch_ready_rad:
        return Diagnosis("premature_compression", f"pitch {e.pitch_at_peak_compression_rad:.3f} rad at peak "
                         f"compression < {c.pitch_ready_rad:.3f} rad", e)
    if not e.rotation_lead_s >= c.min_rotation_lead_s:  # NaN/-inf (never rotated) counts as late
        return Diagnosis("late_rotation", f"rotation lead {e.rotation_lead_s:.3f} s < "
                         f"{c.min_rotation_lead_s:.3f} s", e)
    if e.rotation_lead_s > c.max_rotation_lead_s:
        return Diagnosis("early_rotation", f"rotation lead {e.rotation_lead_s:.3f} s > "
                         f"{c.max_rotation_lead_s:.3f} s", e)
    if e.pitch_share > c.max_pitch_share:
        return Diagnosis("early_rotation", f"pitch share {e.pitch_share:.3f} > {c.max_pitch_share:.3f}", e)
    return Diagnosis("unclassified", "no criterion met", e)


def classify_failure(result: Any, robot: RobotSpec, criteria: FailureCriteria = FailureCriteria()) -> Diagnosis:
    """Failure mode of a ``JumpResult`` of ``robot`` (its ``trace``, ``failure_reason`` and ``metrics``)."""
    reason = str(result.failure_reason or "")
    if "diverg" in reason.lower() or "finite" in reason.lower():
        return Diagnosis("simulation_error", reason, None)
    try:
        events = measure_events(_trace(result), robot, criteria, takeoff_time_s=_takeoff(result))
    except TraceIncomplete as exc:
        return Diagnosis("trace_incomplete", str(exc.args[0]), None)
    return classify_events(events, criteria)


def criteria_from_reference(result: Any, robot: RobotSpec, base: FailureCriteria = FailureCriteria()) -> FailureCriteria:
    """Thresholds relative to a successful reference jump: half its pitch at peak compression; its
    rotation lead L allowed down to L - |L|/2 and up to L + |L| (L/2 to 2L for a positive lead); pitch
    share up to halfway from its own to 1 (at least ``base.max_pitch_share``). Returns ``base`` unchanged
    when the trace is incomplete."""
    try:
        ref = measure_events(_trace(result), robot, base, takeoff_time_s=_takeoff(result))
    except TraceIncomplete:
        return base
    lead = ref.rotation_lead_s
    leads = (lead - 0.5 * abs(lead), lead + abs(lead)) if np.isfinite(lead) else (
        base.min_rotation_lead_s, base.max_rotation_lead_s)
    return replace(base, pitch_ready_rad=0.5 * ref.pitch_at_peak_compression_rad,
                   min_rotation_lead_s=leads[0], max_rotation_lead_s=leads[1],
                   max_pitch_share=max(base.max_pitch_share, 0.5 * (1.0 + ref.pitch_share)))


def _trace(result: Any) -> Trace:
    if result.trace is None:
        raise TraceIncomplete("trace: the result carries no trace (simulate it with keep_trace=True)")
    return result.trace


def _pitch_share(rate: float, vz: float, half_length_m: float, c: FailureCriteria) -> float:
    v_rot = abs(rate) * half_length_m
    if v_rot < c.min_pitch_speed_m_s:
        return 0.0
    return float(v_rot ** 2 / (v_rot ** 2 + max(vz, 0.0) ** 2))


def _rotation_onset(t: np.ndarray, hip: np.ndarray, c: FailureCriteria) -> float:
    moved = np.abs(hip - hip[0])
    total = moved.max()
    if total < c.min_rotation_rad:
        return float("inf")
    return float(t[np.argmax(moved >= c.rotation_fraction * total)])


def _takeoff(result: Any) -> float | None:
    value = (result.metrics or {}).get("takeoff_time_s")
    return float(value) if isinstance(value, (int, float)) else None
