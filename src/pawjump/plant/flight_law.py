"""A feedback law for the flight and landing phases (issue 12 build item 1), switched on by the takeoff.

From the step at which the rear wheels have been off the ground for the stop machine's minimum flight
(`pawjump.plant.stoprule`: its ``rear_start`` / ``takeoff`` state, followed inside the kernel) plus a delay,
each leg whose profile has the law on (column ``law_on``) stops following its desired profile: its hip
is commanded to

    delta_des = clip(a_leg + k_p * pitch + k_d * pitch_rate, lower, upper)

(pitch nose up positive, rad; its rate, rad/s; ``law_angle_rad``, ``law_kp``, ``law_kd_s``,
``law_min_rad``, ``law_max_rad``: `pawjump.plant.control.flight_hip_angle`), at zero desired rate, and, where
``law_wheel_per_m`` is not zero, its wheel is commanded to the body's forward speed times it (1 / r:
wheel speed matching, the tyres touching down at the ground speed) until the landing; after it the wheel
speed ramps from there to ``law_roll_rad_s`` at ``law_roll_accel_rad_s2`` (rolling on; 0: held), and
the law's angle and gains become ``law_ground_blend`` of the way to the ground ones (``law_ground_angle_rad``,
``law_ground_kp``, ``law_ground_kd_s``; blend 0: the flight law throughout). The
desired wheel angle restarts from the actual one on the law's first step and integrates the speed. Once on, the law stays on for the rest of the run.

The law writes the rows it commands into the packed profile in place (the kernel reads them next, the log
shows them), and marks them ``law_on`` = 2 (``APPLIED``). Rows with ``law_on`` = 3 (``REARM``, a later
jump's flight: the stop machine follows only the first takeoff) arm on the rear wheels' own airborne time
(the stop machine's last touch of each) instead. Profiles without the law (every behaviour but
``flight-law-jump``) are untouched, so their runs are as before.
"""

from __future__ import annotations

import math
from collections import namedtuple

from pawjump.plant.control import PROFILE_BLOCKS, flight_hip_angle
from pawjump.plant.jit import njit
from pawjump.parameters import ACCELERATION_TIME_S
from pawjump.plant.stoprule import CONTACT_FORCE_N, MIN_FLIGHT_S, SC, SS, tracking_constants

# the packed profile's columns (as kernel.P): prof[k, FP.name + leg]
FP = namedtuple("FlightProfileIndex", PROFILE_BLOCKS)(*range(0, 4 * len(PROFILE_BLOCKS), 4))
APPLIED = 2.0   # law_on of a row the law has commanded
REARM = 3.0     # law_on of a row whose law arms on the rear wheels' own airborne time (a second jump)


@njit(cache=True, nogil=True)
def law_armed(k, sc, ss, delay_s, dt):
    """True once the rear wheels have been airborne for the stop machine's minimum flight (or have landed
    after a takeoff) and ``delay_s`` (s) has passed since they left the ground (state of rows < k)."""
    start = ss[SS.takeoff] if ss[SS.takeoff] >= 0.0 else ss[SS.rear_start]
    if start < 0.0:
        return False
    since = (k - start) * dt
    return (ss[SS.landing] >= 0.0 or since >= sc[SC.min_flight_s]) and since >= delay_s


@njit(cache=True, nogil=True)
def rear_airborne_armed(k, sc, ss, delay_s, dt):
    """True once both rear wheels have been off the ground (the stop machine's last touch of each) for the
    minimum flight and ``delay_s`` (s): the arming of a law re-armed for a later jump (``REARM``)."""
    last = -1e18
    for j in range(4):
        if sc[SC.front_0 + j] < 0.5:
            last = max(last, ss[SS.last_touch_0 + j])
    since = (k - 1 - last) * dt
    return since >= sc[SC.min_flight_s] and since >= delay_s


@njit(cache=True, nogil=True)
def apply_flight_law(k, prof, qvel, xmat, root, sc, ss, dt):
    """Overwrite row ``k`` of the packed profile with the law's commands for every leg whose law is on
    and armed (`law_armed`) or was applied on the previous row (module docstring)."""
    if max(prof[k, FP.law_on], prof[k, FP.law_on + 1], prof[k, FP.law_on + 2], prof[k, FP.law_on + 3]) < 0.5:
        return   # every step of every run without the law
    pitch = math.atan2(xmat[root, 6], xmat[root, 0])   # as the log's body_pitch: nose up positive
    rate = -qvel[4]                                      # body-frame y rate; nose up positive
    for j in range(4):
        mode = prof[k, FP.law_on + j]
        if mode < 0.5:
            continue
        was = k > 0 and abs(prof[k - 1, FP.law_on + j] - APPLIED) < 0.25
        delay = prof[k, FP.law_delay_s + j]
        armed = rear_airborne_armed(k, sc, ss, delay, dt) if mode > 2.5 else law_armed(k, sc, ss, delay, dt)
        if not (was or armed):
            continue
        prof[k, FP.law_on + j] = APPLIED
        down = was and (ss[SS.landing] >= 0.0 if mode < 2.5 else not rear_airborne_armed(k, sc, ss, 0.0, dt))
        b = prof[k, FP.law_ground_blend + j] if down else 0.0   # on the ground: blended to the ground gains
        prof[k, FP.hip_angle_rad + j] = flight_hip_angle(
            pitch, rate, (1 - b) * prof[k, FP.law_angle_rad + j] + b * prof[k, FP.law_ground_angle_rad + j],
            (1 - b) * prof[k, FP.law_kp + j] + b * prof[k, FP.law_ground_kp + j],
            (1 - b) * prof[k, FP.law_kd_s + j] + b * prof[k, FP.law_ground_kd_s + j],
            prof[k, FP.law_min_rad + j], prof[k, FP.law_max_rad + j])
        prof[k, FP.hip_rate_rad_s + j] = 0.0
        per_m = prof[k, FP.law_wheel_per_m + j]
        if per_m != 0.0:
            # matched until the landing (matching on the ground would feed the wheels' own push back), then
            # ramped to the roll-on speed
            if down:
                last = prof[k - 1, FP.wheel_speed_rad_s + j]
                step = prof[k, FP.law_roll_accel_rad_s2 + j] * dt
                speed = last + min(max(prof[k, FP.law_roll_rad_s + j] - last, -step), step)
            else:
                speed = qvel[0] * per_m
            prof[k, FP.wheel_enabled + j] = 1.0
            if was:
                prof[k, FP.wheel_angle_rad + j] = (prof[k - 1, FP.wheel_angle_rad + j]
                                                   + 0.5 * (speed + prof[k - 1, FP.wheel_speed_rad_s + j]) * dt)
            else:
                prof[k, FP.wheel_angle_rad + j] = 0.0
                prof[k, FP.wheel_reanchor + j] = 1.0
            prof[k, FP.wheel_speed_rad_s + j] = speed


def tracking_stop_constants():
    """Stop-machine constants that follow the takeoff and landing as the jump metrics define them (after
    the acceleration phase, `pawjump.metrics.flight` contact force and minimum flight) and never stop the run:
    what a run of a profile with the law needs (`pawjump.runs.scene`)."""
    return tracking_constants(ACCELERATION_TIME_S, CONTACT_FORCE_N, MIN_FLIGHT_S)
