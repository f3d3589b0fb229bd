"""Failure modes read from synthetic traces whose cause is known by construction."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from pawjump.analysis import FailureCriteria, classify_failure, criteria_from_reference, measure_events
from pawjump.robot.spec import default_robot
from pawjump.plant.trace import COL, LOG_COLUMNS, Trace

T = np.arange(0.0, 1.0, 0.001)
PAW = default_robot()   # half its body length, 0.247 m, turns the pitch rate into the body tips' speed


def trace(*, t_c=0.72, t_rot=0.66, pitch_final=0.30, t_pitch=0.60, rate_at_release=2.0, vz_at_release=1.5,
          thrust_compression=0.02, rear_split=0.0, landing_after_s=None):
    """A simulation Trace with known events. Rear compression: a 30 mm bump peaking at ``t_c`` after the
    brake (rear wheels at their fastest 30 ms before ``t_c``), and a ``thrust_compression`` bump at 0.53 s
    from the front legs' thrust (the two rear legs differ by +-``rear_split`` of it; their mean is the
    bump); pitch: ramp to ``pitch_final`` from 0.55 s reached at ``t_pitch``, then turning at
    ``rate_at_release`` from 10 ms after ``t_c``; rear hip: 0.536 rad until ``t_rot``, then down to
    0.087 rad in 0.1 s; CG height: rising at ``vz_at_release`` from 10 ms after ``t_c``; with
    ``landing_after_s`` a 50 mm landing compression after that time."""
    t_b = t_c - 0.03
    comp = 0.03 * np.exp(-0.5 * ((T - t_c) / 0.012) ** 2)
    comp += thrust_compression * np.exp(-0.5 * ((T - 0.53) / 0.01) ** 2)
    if landing_after_s is not None:
        comp = comp + 0.05 * (T > landing_after_s)
    wheel = np.where(T < t_b, 40.0 + 40.0 * np.clip((T - 0.5) / (t_b - 0.5), 0.0, 1.0),
                     80.0 - 100.0 * np.clip((T - t_b) / 0.05, 0.0, 1.0))
    after = T >= t_c + 0.01
    pitch = np.clip((T - 0.55) / (t_pitch - 0.55), 0.0, 1.0) * pitch_final
    pitch = pitch + np.cumsum(np.where(after, rate_at_release, 0.0)) * 0.001
    hip = 0.536 - np.clip((T - t_rot) / 0.1, 0.0, 1.0) * (0.536 - 0.087)
    data = np.zeros((len(T), len(LOG_COLUMNS)))
    data[:, COL["time_s"]] = T
    data[:, COL["body_pitch_rad"]] = pitch
    data[:, COL["cg_z_m"]] = 0.2 + np.cumsum(np.where(after, vz_at_release, 0.0)) * 0.001
    for leg, sign in (("rl", -1.0), ("rr", 1.0)):
        data[:, COL[f"leg_compression_m_{leg}"]] = comp * (1.0 + sign * rear_split)
        data[:, COL[f"hip_angle_rad_{leg}"]] = hip
        data[:, COL[f"wheel_speed_rad_s_{leg}"]] = wheel
    for leg in ("fl", "fr"):   # the front legs' columns must not count
        data[:, COL[f"leg_compression_m_{leg}"]] = 0.08
        data[:, COL[f"wheel_speed_rad_s_{leg}"]] = 200.0 * T
    return Trace(data)


def failed(tr, reason="flipped"):
    return SimpleNamespace(trace=tr, failed=True, failure_reason=reason, jump_height_m=0.0,
                           metrics={"takeoff_time_s": None})


def test_events_of_a_good_jump():
    e = measure_events(trace(), PAW)
    assert e.brake_onset_s == pytest.approx(0.69, abs=1e-3)
    assert e.peak_compression_time_s == pytest.approx(0.72, abs=1e-3)
    assert e.peak_compression_m == pytest.approx(0.03, rel=1e-3)
    assert e.pitch_at_peak_compression_rad == pytest.approx(0.30)
    assert e.rotation_onset_s == pytest.approx(0.66 + 0.2 * 0.1, abs=1.5e-3)  # 20 % of the sweep
    assert e.rotation_lead_s == pytest.approx(0.04, abs=1.5e-3)
    assert e.release_time_s == pytest.approx(0.72 + 0.012 * np.sqrt(2 * np.log(2)), abs=1.5e-3)
    v_rot = 2.0 * 0.247
    assert e.pitch_share == pytest.approx(v_rot ** 2 / (v_rot ** 2 + 1.5 ** 2), rel=1e-6)
    assert classify_failure(failed(trace()), PAW).mode == "unclassified"


@pytest.mark.parametrize("kwargs, mode", [
    (dict(t_c=0.565), "premature_compression"),         # legs compressed at pitch 0.09 rad < 0.10
    (dict(t_rot=0.76), "late_rotation"),                # rotation starts after the spring released
    (dict(t_rot=0.58), "early_rotation"),                               # lead 0.12 s > 0.10 s
    (dict(rate_at_release=12.0, vz_at_release=0.6), "early_rotation"),  # pitch share 0.98 > 0.5
])
def test_each_thesis_failure_mode_is_recognized(kwargs, mode):
    d = classify_failure(failed(trace(**kwargs)), PAW)
    assert d.mode == mode, d.detail


def test_thresholds_relative_to_a_reference_jump():
    ref = SimpleNamespace(trace=trace(), failed=False, failure_reason=None, metrics={})
    crit = criteria_from_reference(ref, PAW)
    assert crit.pitch_ready_rad == pytest.approx(0.15)
    assert (crit.min_rotation_lead_s, crit.max_rotation_lead_s) == pytest.approx((0.02, 0.08), abs=2e-3)
    share = 0.494 ** 2 / (0.494 ** 2 + 1.5 ** 2)
    assert crit.max_pitch_share == pytest.approx(0.5 * (1 + share))
    # pitched to 0.12 rad at compression: fine by the absolute default, premature against this reference
    tr = trace(pitch_final=0.12)
    assert classify_failure(failed(tr), PAW).mode == "unclassified"
    assert classify_failure(failed(tr), PAW, crit).mode == "premature_compression"
    # rotation 50 ms earlier than the reference: within the absolute 0.10 s, early against the reference
    tr = trace(t_rot=0.61)
    assert classify_failure(failed(tr), PAW).mode == "unclassified"
    assert classify_failure(failed(tr), PAW, crit).mode == "early_rotation"


def test_simulation_error_and_incomplete_trace():
    assert classify_failure(failed(trace(), "simulation diverged at t=0.61 s"), PAW).mode == "simulation_error"
    d = classify_failure(failed(None), PAW)
    assert d.mode == "trace_incomplete" and "keep_trace=True" in d.detail
    short = Trace(trace().data[:502])   # ends two samples into the window
    assert classify_failure(failed(short), PAW).mode == "trace_incomplete"


def test_reads_the_rear_legs_and_the_robots_body_length():
    """The rear legs' compressions are averaged (the front legs' ignored); the pitch share scales with the
    robot's own body length."""
    split = measure_events(trace(rear_split=0.1), PAW)
    ref = measure_events(trace(), PAW)
    assert split.peak_compression_time_s == ref.peak_compression_time_s
    assert split.peak_compression_m == pytest.approx(ref.peak_compression_m)
    assert split.rotation_onset_s == ref.rotation_onset_s
    long_body = PAW.replace(body_length_m=2 * PAW.body_length_m)
    v_rot = 2.0 * PAW.body_length_m   # twice the half length
    assert measure_events(trace(), long_body).pitch_share == pytest.approx(v_rot ** 2 / (v_rot ** 2 + 1.5 ** 2))


def test_front_thrust_compression_before_the_brake_is_ignored():
    tr = trace(thrust_compression=0.05)  # larger than the braking compression, but before the brake
    assert measure_events(tr, PAW).peak_compression_time_s == pytest.approx(0.72, abs=1e-3)


def test_window_ends_at_takeoff():
    tr = trace(landing_after_s=0.9)  # landing impact
    assert measure_events(tr, PAW).peak_compression_time_s == pytest.approx(0.72, abs=1e-3)
    crit = FailureCriteria(window_end_s=0.99)
    assert measure_events(tr, PAW, crit).peak_compression_time_s > 0.9
    assert measure_events(tr, PAW, crit, takeoff_time_s=0.8).peak_compression_time_s == pytest.approx(0.72, abs=1e-3)
