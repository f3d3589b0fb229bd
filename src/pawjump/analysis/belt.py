"""Hip belt identification (thesis section 2.4.5, eqs. 2.31-2.33) from a stretch-and-release trace.

The trace is what the thesis recorded for each hip: time, the motor torque at the leg and the gearbox shaft
angle, while the motor ramps its torque against the clamped leg (the belt stretches) and is then switched
off (the shaft rings down). From it:

- K_belt: the absolute slope of torque against shaft angle over the steady stretch (eq. 2.31);
- zeta: the logarithmic decrement of the first two peaks A1, A2 of the ring-down, measured from the angle it
  settles at (eq. 2.32), zeta = ln(A1/A2) / sqrt(ln(A1/A2)^2 + 4 pi^2);
- C_belt = 2 zeta sqrt(K_belt I_belt) (eq. 2.33), with the equivalent inertia I_belt of the gearbox and the
  motor armature supplied by the caller, in the same coordinates as the shaft angle.

Pure NumPy on arrays; nothing here knows about MuJoCo or the robot.
"""

from __future__ import annotations

import csv
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from pawjump.files import atomic_path

STRETCH_WINDOW = (0.2, 1.0)   # fit eq. 2.31 where |torque| is in this fraction of its peak (before switch-off)
OFF_FRACTION = 0.05           # the motor counts as off once |torque| falls below this fraction of its peak
TAIL_FRACTION = 0.1           # the settled angle is the mean of this last share of the ring-down
NOISE_FACTOR = 3.0            # a second peak must stand this many tail standard deviations above the rest angle
MIN_STRETCH_SAMPLES = 5


class BeltFitError(ValueError):
    """The trace cannot be fitted (no switch-off, too short a stretch, no second peak)."""


@dataclass(frozen=True)
class BeltFit:
    """Belt constants identified from one hip's trace (SI; angles and torques at the leg)."""

    k_belt_nm_rad: float
    zeta: float
    c_belt_nm_s_rad: float
    i_belt_kg_m2: float
    a1_rad: float
    a2_rad: float
    t1_s: float
    t2_s: float
    period_s: float
    switch_off_s: float
    rest_angle_rad: float
    stretch_slope_nm_rad: float      # signed: the torque's sign follows the hip's stand-up direction
    stretch_intercept_nm: float
    stretch_r2: float
    stretch_samples: int
    i_belt_from_period_kg_m2: float   # I that the measured K, zeta and period imply: K (T / 2 pi)^2 (1 - zeta^2)

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def damping_ratio_from_decrement(a1: float, a2: float) -> float:
    """Eq. 2.32: zeta from two successive same-side peak amplitudes a1 > a2 > 0."""
    if not (a1 > a2 > 0.0):
        raise BeltFitError(f"peak amplitudes: need A1 > A2 > 0, got A1={a1:.4g}, A2={a2:.4g}")
    delta = math.log(a1 / a2)
    return delta / math.sqrt(delta * delta + 4.0 * math.pi ** 2)


def damping_from_ratio(zeta: float, k_nm_rad: float, i_kg_m2: float) -> float:
    """Eq. 2.33: C = 2 zeta sqrt(K I)."""
    return 2.0 * zeta * math.sqrt(k_nm_rad * i_kg_m2)


def damping_ratio(k_nm_rad: float, c_nm_s_rad: float, i_kg_m2: float) -> float:
    """Eq. 2.33 inverted: zeta = C / (2 sqrt(K I)) (above 1: overdamped, no second peak)."""
    return c_nm_s_rad / (2.0 * math.sqrt(k_nm_rad * i_kg_m2))


def switch_off_indices(torque_nm: np.ndarray) -> tuple[int, int]:
    """(index of the torque peak, first index after it where |torque| < OFF_FRACTION of the peak)."""
    mag = np.abs(torque_nm)
    k_peak = int(np.argmax(mag))
    peak = float(mag[k_peak])
    if not peak > 0.0:
        raise BeltFitError("torque_nm: the trace has no torque (all zero)")
    after = np.flatnonzero(mag[k_peak:] < OFF_FRACTION * peak)
    if after.size == 0:
        raise BeltFitError(f"torque_nm: never falls below {OFF_FRACTION:.0%} of its {peak:.3g} N m peak after it; "
                           "the trace has no switch-off")
    return k_peak, k_peak + int(after[0])


def fit_stretch(torque_nm: np.ndarray, angle_rad: np.ndarray, k_peak: int,
                window: tuple[float, float] = STRETCH_WINDOW) -> tuple[float, float, float, int]:
    """Eq. 2.31 over the steady stretch up to the torque peak: (slope, intercept, R^2, samples used);
    K_belt is the slope's absolute value."""
    mag = np.abs(torque_nm[: k_peak + 1])
    peak = mag.max()
    use = (mag >= window[0] * peak) & (mag <= window[1] * peak)
    n = int(use.sum())
    if n < MIN_STRETCH_SAMPLES:
        raise BeltFitError(f"stretch: only {n} samples with |torque| in {window[0]:.0%}-{window[1]:.0%} of the peak "
                           f"(need {MIN_STRETCH_SAMPLES}); record the torque ramp more finely")
    x, y = angle_rad[: k_peak + 1][use], torque_nm[: k_peak + 1][use]
    if np.ptp(x) <= 0.0:
        raise BeltFitError("shaft_angle_rad: does not change while the torque ramps; no stretch to fit")
    slope, intercept = np.polyfit(x, y, 1)
    resid = y - (slope * x + intercept)
    r2 = 1.0 - float(resid @ resid) / float(((y - y.mean()) ** 2).sum())
    return float(slope), float(intercept), r2, n


def _refine_peak(t: np.ndarray, z: np.ndarray, i: int, first_valid: int) -> tuple[float, float]:
    """Parabola through samples i-1, i, i+1 (when all are free ring-down samples); else the sample itself."""
    if i - 1 < first_valid or i + 1 >= len(z):
        return float(t[i]), float(z[i])
    y0, y1, y2 = z[i - 1], z[i], z[i + 1]
    denom = y0 - 2.0 * y1 + y2
    if denom >= 0.0:
        return float(t[i]), float(y1)
    s = 0.5 * (y0 - y2) / denom
    dt = 0.5 * (t[i + 1] - t[i - 1])
    return float(t[i] + s * dt), float(y1 - 0.25 * (y0 - y2) * s)


def _first(mask: np.ndarray, start: int) -> int | None:
    hits = np.flatnonzero(mask[start:])
    return start + int(hits[0]) if hits.size else None


def ring_down_peaks(time_s: np.ndarray, angle_rad: np.ndarray, k_peak: int, k_off: int):
    """Peaks 1 and 2 of the ring-down on the side of the stretch, measured from the settled angle.

    Peak 1 is the release (the largest stretch before the first return through the rest angle); peak 2 the
    largest excursion on the same side between the second and third crossings. Returns
    (t1, A1, t2, A2, rest angle). Raises BeltFitError, saying what was seen, when there is no second peak.
    """
    ring = angle_rad[k_off:]
    tail = ring[-max(int(len(ring) * TAIL_FRACTION), 3):]
    rest = float(tail.mean())
    side = math.copysign(1.0, angle_rad[k_peak] - rest)
    z = side * (angle_rad - rest)
    noise = NOISE_FACTOR * float(tail.std())
    below = z < 0.0
    c1 = _first(below, k_off)
    if c1 is None:
        raise BeltFitError("ring-down: the shaft never returns through its settled angle; record a longer ring-down")
    c2 = _first(~below, c1)
    c3 = _first(below, c2) if c2 is not None else None
    if c2 is None or c3 is None:
        raise BeltFitError("no second peak in the ring-down: the shaft returned through its settled angle "
                           f"{'once' if c2 is None else 'twice'} and did not swing back, i.e. it is overdamped or "
                           "nearly so (eq. 2.32 needs an underdamped shaft, zeta < 1, with two visible peaks)")
    i1 = k_peak + int(np.argmax(z[k_peak:c1]))
    i2 = c2 + int(np.argmax(z[c2:c3]))
    t1, a1 = _refine_peak(time_s, z, i1, k_off)
    t2, a2 = _refine_peak(time_s, z, i2, k_off)
    if a2 <= noise or not (0.0 < a2 < a1):
        raise BeltFitError(f"no second peak in the ring-down: after the release peak A1 = {a1:.3g} rad the largest "
                           f"same-side swing is {a2:.3g} rad, within the settled angle's noise ({noise:.3g} rad); "
                           "the shaft is overdamped or nearly so (eq. 2.32 needs zeta < 1 and two visible peaks)")
    return t1, a1, t2, a2, rest


def fit_belt_trace(time_s, torque_nm, shaft_angle_rad, inertia_kg_m2: float) -> BeltFit:
    """Identify K_belt, zeta and C_belt (eqs. 2.31-2.33) from one hip's stretch-and-release trace.

    ``time_s``, ``torque_nm`` (motor torque at the leg) and ``shaft_angle_rad`` are (n,) arrays;
    ``inertia_kg_m2`` is I_belt in the shaft angle's coordinates.
    """
    t = np.asarray(time_s, dtype=float)
    torque = np.asarray(torque_nm, dtype=float)
    angle = np.asarray(shaft_angle_rad, dtype=float)
    if not (t.ndim == torque.ndim == angle.ndim == 1 and len(t) == len(torque) == len(angle)):
        raise BeltFitError(f"trace: time_s, torque_nm and shaft_angle_rad must be 1-D of one length, got "
                           f"{t.shape}, {torque.shape}, {angle.shape}")
    if len(t) < 20 or not np.all(np.isfinite(np.column_stack([t, torque, angle]))):
        raise BeltFitError(f"trace: needs at least 20 finite samples, got {len(t)}")
    if np.any(np.diff(t) <= 0.0):
        raise BeltFitError("time_s: must increase strictly")
    if not (math.isfinite(inertia_kg_m2) and inertia_kg_m2 > 0.0):
        raise BeltFitError(f"inertia_kg_m2: must be positive, got {inertia_kg_m2}")
    k_peak, k_off = switch_off_indices(torque)
    slope, intercept, r2, n = fit_stretch(torque, angle, k_peak)
    k = abs(slope)
    t1, a1, t2, a2, rest = ring_down_peaks(t, angle, k_peak, k_off)
    zeta = damping_ratio_from_decrement(a1, a2)
    period = t2 - t1
    return BeltFit(k_belt_nm_rad=k, zeta=zeta, c_belt_nm_s_rad=damping_from_ratio(zeta, k, inertia_kg_m2),
                   i_belt_kg_m2=float(inertia_kg_m2), a1_rad=a1, a2_rad=a2, t1_s=t1, t2_s=t2, period_s=period,
                   switch_off_s=float(t[k_off]), rest_angle_rad=rest, stretch_slope_nm_rad=slope, stretch_intercept_nm=intercept,
                   stretch_r2=r2, stretch_samples=n,
                   i_belt_from_period_kg_m2=k * (period / (2.0 * math.pi)) ** 2 * (1.0 - zeta ** 2))


MEAN_KEYS = ("k_belt_nm_rad", "zeta", "c_belt_nm_s_rad", "i_belt_kg_m2", "a1_rad", "a2_rad", "period_s",
             "switch_off_s", "stretch_r2", "i_belt_from_period_kg_m2")


def mean_fit(fits: list[BeltFit]) -> dict[str, float]:
    """The thesis's average over the hips (its 215 N m/rad and 2.34 N m s/rad are four-hip means)."""
    return {key: float(np.mean([getattr(f, key) for f in fits])) for key in MEAN_KEYS}


TRACE_COLUMNS = ("time_s", "torque_nm", "shaft_angle_rad")


@dataclass(frozen=True)
class BeltIdentification:
    """Per-hip fits of one belt test and their mean (the thesis averages its four hips).

    Arrays are (n,) time and (n, hips) torque / shaft angle, the trace the fits were made on.
    """

    fits: tuple[BeltFit, ...]
    hips: tuple[str, ...]
    source: str
    time_s: np.ndarray
    torque_nm: np.ndarray
    shaft_angle_rad: np.ndarray
    robot_belt: dict[str, float] | None = None     # K, C and zeta the robot spec declares, for comparison
    threshold_nm: float | None = None
    clamped_leg_motion_rad: float | None = None

    def mean(self) -> dict[str, float]:
        return mean_fit(list(self.fits))

    def as_dict(self) -> dict:
        out: dict = {**self.mean(), "source": self.source,
                     "hips": [{"hip": h, **f.as_dict()} for h, f in zip(self.hips, self.fits)]}
        if self.robot_belt is not None:
            out["robot"] = self.robot_belt
        if self.threshold_nm is not None:
            out["threshold_nm"] = self.threshold_nm
        if self.clamped_leg_motion_rad is not None:
            out["clamped_leg_motion_rad"] = self.clamped_leg_motion_rad
        return out


def read_trace_csv(path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(time_s, torque_nm, shaft_angle_rad) from a CSV with those three named columns (others ignored)."""
    p = Path(path)
    if not p.is_file():
        raise BeltFitError(f"--trace: file {str(p)!r} does not exist")
    with p.open(newline="") as fh:
        reader = csv.DictReader(fh)
        missing = [c for c in TRACE_COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise BeltFitError(f"--trace {p.name}: missing column(s) {', '.join(missing)}; need {', '.join(TRACE_COLUMNS)}")
        rows = list(reader)
    try:
        data = np.array([[float(r[c]) for c in TRACE_COLUMNS] for r in rows], dtype=float)
    except ValueError as exc:
        raise BeltFitError(f"--trace {p.name}: a value is not a number ({exc})") from None
    if data.shape[0] == 0:
        raise BeltFitError(f"--trace {p.name}: no rows")
    return data[:, 0], data[:, 1], data[:, 2]


def write_trace_csv(path, time_s: np.ndarray, torque_nm: np.ndarray, shaft_angle_rad: np.ndarray) -> None:
    """Write one hip's trace in the format ``read_trace_csv`` reads (through a temporary file and a rename)."""
    with atomic_path(path) as tmp:
        np.savetxt(tmp, np.column_stack([time_s, torque_nm, shaft_angle_rad]), delimiter=",",
                   header=",".join(TRACE_COLUMNS), comments="", fmt="%.9g")


def identify_from_trace(time_s, torque_nm, shaft_angle_rad, inertia_kg_m2: float, *,
                        source: str = "trace") -> BeltIdentification:
    fit = fit_belt_trace(time_s, torque_nm, shaft_angle_rad, inertia_kg_m2)
    return BeltIdentification(fits=(fit,), hips=("trace",), source=source, time_s=np.asarray(time_s, dtype=float),
                              torque_nm=np.asarray(torque_nm, dtype=float)[:, None],
                              shaft_angle_rad=np.asarray(shaft_angle_rad, dtype=float)[:, None])
