"""Control: PID with a clamped integral (eqs. 2.3 and 2.6) and piecewise-linear desired trajectories."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from pawjump.plant.jit import njit


FLIGHT_LAW_BLOCKS: tuple[str, ...] = ("law_on", "law_delay_s", "law_angle_rad", "law_kp", "law_kd_s", "law_min_rad",
                                      "law_max_rad", "law_wheel_per_m", "law_roll_rad_s", "law_roll_accel_rad_s2",
                                      "law_ground_blend", "law_ground_angle_rad", "law_ground_kp", "law_ground_kd_s")
"""The flight law's columns of a `Profile` (four per name, LEGS order; `pawjump.plant.flight_law`)."""


@njit(cache=True)
def pid_torque(angle: float, rate: float, desired_angle: float, desired_rate: float, integral: float,
               kp: float, kd: float, ki: float, integral_limit: float, dt_s: float):
    """Desired torque from a PID on angle error, the error integral clamped to +-integral_limit.

    Returns (torque, new integral). Errors are desired minus actual, so positive gains restore.
    """
    error = desired_angle - angle
    integral = min(max(integral + error * dt_s, -integral_limit), integral_limit)
    torque = kp * error + kd * (desired_rate - rate) + ki * integral
    return torque, integral


def piecewise_linear(times_s: np.ndarray, knot_times_s, knot_values) -> tuple[np.ndarray, np.ndarray]:
    """Value and slope of a piecewise-linear profile through the knots (held flat outside them).

    Knots may repeat a time to make a step. Returns (value, slope) on ``times_s``; the slope at a
    knot is that of the segment starting there.
    """
    kt = np.asarray(knot_times_s, dtype=float)
    kv = np.asarray(knot_values, dtype=float)
    if np.any(np.diff(kt) < 0):
        raise ValueError(f"knot times must be non-decreasing, got {kt.tolist()}")
    times_s = np.asarray(times_s)
    if times_s.ndim == 1 and times_s.dtype == np.float64 and _ascending(times_s):
        return _piecewise_linear_sorted(times_s, kt, kv)
    idx = np.searchsorted(kt, times_s, side="right") - 1
    idx = np.clip(idx, 0, len(kt) - 1)
    nxt = np.minimum(idx + 1, len(kt) - 1)
    span = kt[nxt] - kt[idx]
    slope_seg = np.where(span > 0, (kv[nxt] - kv[idx]) / np.where(span > 0, span, 1.0), 0.0)
    inside = (times_s >= kt[0]) & (times_s < kt[-1])
    slope = np.where(inside, slope_seg, 0.0)
    value = kv[idx] + slope * (times_s - kt[idx])
    value = np.where(times_s < kt[0], kv[0], value)
    value = np.where(times_s >= kt[-1], kv[-1], value)
    return value, slope


def _ascending(times_s: np.ndarray) -> bool:
    """True if ``times_s`` (1-D) is non-decreasing and free of NaN (a simulation time grid)."""
    return bool(times_s.size < 2 or (times_s[1:] >= times_s[:-1]).all())


def _piecewise_linear_sorted(times_s: np.ndarray, kt: np.ndarray, kv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`piecewise_linear` on an ascending time grid, one slice per knot segment: the samples in
    [kt[j], kt[j+1]) get kv[j] + slope_j * (t - kt[j]), element for element the general path's
    arithmetic (so bit-identical to it), without its per-sample index arrays."""
    value = np.empty_like(times_s)
    slope = np.zeros_like(times_s)
    # first sample at or after each knot: samples [at[j], at[j+1]) lie in segment j
    at = np.searchsorted(times_s, kt, side="left")
    value[:at[0]] = kv[0]
    for j in range(len(kt) - 1):
        lo, hi = at[j], at[j + 1]
        if hi <= lo:
            continue
        span = kt[j + 1] - kt[j]
        seg = (kv[j + 1] - kv[j]) / span if span > 0 else 0.0
        slope[lo:hi] = seg
        part = value[lo:hi]   # kv[j] + seg * (t - kt[j]), in place
        np.subtract(times_s[lo:hi], kt[j], out=part)
        np.multiply(seg, part, out=part)
        np.add(kv[j], part, out=part)
    value[at[-1]:] = kv[-1]
    return value, slope


def cumulative_angle(speed_rad_s: np.ndarray, dt_s: float) -> np.ndarray:
    """Desired angle as the trapezoidal integral of a desired speed sampled every dt (starts at 0)."""
    out = np.zeros_like(speed_rad_s)
    if speed_rad_s.dtype != np.float64:
        out[1:] = np.cumsum(0.5 * (speed_rad_s[1:] + speed_rad_s[:-1]) * dt_s, axis=0)
        return out
    if len(out) < 2:
        return out
    step = np.add(speed_rad_s[1:], speed_rad_s[:-1])   # 0.5 (v[k+1] + v[k]) dt, in place, in this order
    np.multiply(0.5, step, out=step)
    np.multiply(step, dt_s, out=step)
    np.cumsum(step, axis=0, out=out[1:])
    return out


@dataclass(frozen=True)
class Profile:
    """Desired trajectories on the simulation time grid; arrays are (n_steps, 4) in LEGS order.

    ``wheel_enabled`` is 0 where a wheel's amplifier is off (the wheel spins freely).
    ``wheel_reanchor`` is 1 on the steps where a new wheel-speed segment starts: there the desired
    wheel angle restarts from the wheel's actual angle, so an unreachable speed in one segment does not
    carry an angle error into the next.
    """

    time_s: np.ndarray
    hip_angle_rad: np.ndarray
    hip_rate_rad_s: np.ndarray
    wheel_angle_rad: np.ndarray
    wheel_speed_rad_s: np.ndarray
    wheel_enabled: np.ndarray
    wheel_reanchor: np.ndarray
    # the flight and landing feedback law (`pawjump.plant.flight_law`); None: off (zeros)
    law_on: np.ndarray | None = None
    law_delay_s: np.ndarray | None = None
    law_angle_rad: np.ndarray | None = None
    law_kp: np.ndarray | None = None
    law_kd_s: np.ndarray | None = None
    law_min_rad: np.ndarray | None = None
    law_max_rad: np.ndarray | None = None
    law_wheel_per_m: np.ndarray | None = None
    law_roll_rad_s: np.ndarray | None = None
    law_roll_accel_rad_s2: np.ndarray | None = None
    law_ground_blend: np.ndarray | None = None
    law_ground_angle_rad: np.ndarray | None = None
    law_ground_kp: np.ndarray | None = None
    law_ground_kd_s: np.ndarray | None = None

    @property
    def uses_flight_law(self) -> bool:
        """True where some leg has the feedback law switched on at some step."""
        return self.law_on is not None and bool(np.any(self.law_on > 0.5))

    def packed(self) -> np.ndarray:
        """(n_steps, 4 x len(PROFILE_BLOCKS)): the four-leg blocks of PROFILE_BLOCKS side by side, as floats, for
        the kernel (the flight law's blocks zero where not given)."""
        out, fill = self.packed_lazily()
        fill(out.shape[0])
        return out

    def packed_lazily(self) -> tuple[np.ndarray, Callable[[int], None]]:
        """(out, fill): `packed`'s array allocated but not written, and ``fill(k)``, which packs its rows
        up to k (each row once). A run that ends early (most jumps stop at a third of the duration cap)
        packs only the rows it steps through; the rows are those of `packed`."""
        shape = np.shape(self.hip_angle_rad)
        absent = np.zeros(shape)   # one array for every block not given (read, never written, by the packing)
        blocks = tuple(absent if getattr(self, name) is None else
                       _packed_block(getattr(self, name), shape, name.startswith("law_")) for name in PROFILE_BLOCKS)
        if any(b.shape != blocks[0].shape or b.ndim != 2 for b in blocks):
            whole = np.ascontiguousarray(np.hstack(blocks))   # unusual shapes: numpy's own rules and errors
            return whole, lambda k: None
        out = np.empty((blocks[0].shape[0], sum(b.shape[1] for b in blocks)))
        packed_rows = [0]

        def fill(k: int) -> None:
            k = min(int(k), out.shape[0])
            if k > packed_rows[0]:
                _interleave(out, blocks, packed_rows[0], k)
                packed_rows[0] = k

        return out, fill


def _packed_block(value, shape: tuple, optional: bool) -> np.ndarray:
    """One given block for ``Profile.packed`` as contiguous writable floats; an optional block (the flight
    law's) may also be given per leg and is broadcast over the steps."""
    if optional and np.shape(value) != shape:
        return np.array(np.broadcast_to(value, shape), dtype=np.float64)   # a writable copy: one numba type
    block = np.ascontiguousarray(value, dtype=np.float64)
    return block if block.flags.writeable else block.copy()   # numba types read-only arrays apart


@njit(cache=True, nogil=True)
def _interleave(out, blocks, k0, k1):
    """out[k] = the k-th rows of ``blocks`` (equal-shape 2-D float arrays) side by side, for k0 <= k < k1,
    row by row: numpy's column-block assignment of (n, 4) blocks costs ~10x more (a short inner loop per
    row)."""
    width = blocks[0].shape[1]
    for k in range(k0, k1):
        at = 0
        for b in blocks:
            for j in range(width):
                out[k, at + j] = b[k, j]
            at += width


PROFILE_BLOCKS: tuple[str, ...] = ("hip_angle_rad", "hip_rate_rad_s", "wheel_angle_rad", "wheel_speed_rad_s",
                                   "wheel_enabled", "wheel_reanchor", *FLIGHT_LAW_BLOCKS)
"""The column order of ``Profile.packed``: four columns (LEGS order) per name."""


@njit(cache=True)
def flight_hip_angle(pitch_rad: float, pitch_rate_rad_s: float, angle_rad: float, kp: float, kd_s: float,
                     lower_rad: float, upper_rad: float) -> float:
    """The flight law's desired hip angle (rad): angle + kp pitch + kd pitch rate, clipped to
    [lower, upper] (pitch nose up positive, rad; its rate rad/s; kd in s)."""
    return min(max(angle_rad + kp * pitch_rad + kd_s * pitch_rate_rad_s, lower_rad), upper_rad)


def segment_starts(time_s: np.ndarray, switch_times_s) -> np.ndarray:
    """Boolean mask, True at the first sample at or after each switch time."""
    mask = np.zeros(len(time_s), dtype=bool)
    idx = np.searchsorted(time_s, np.asarray(switch_times_s, dtype=float), side="left")
    mask[idx[idx < len(time_s)]] = True
    return mask
