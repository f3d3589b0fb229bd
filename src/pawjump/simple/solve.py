"""Stance of the simple PAW model, from the initial conditions to takeoff, with SciPy's solve_ivp.

The state is (gamma, gamma', d, d', W): body angle [rad], its rate [rad/s], leg length [m], its rate
[m/s] and the hip work done so far [J] (W' = tau theta'). The stance ends at the first directed event:

- ``leg_extended``: d reaches d_e while lengthening (takeoff);
- ``normal_force_zero``: the ground's normal force reaches zero while falling (takeoff);
- ``hip_strike`` / ``front_strike``: the body's rear (hip) or front end reaches the ground (no takeoff);
- ``time_limit``: none of these within ``t_max_s`` (no takeoff).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from pawjump.simple.dynamics import (
    body_heights_m,
    cg_position_m,
    cg_velocity_m_s,
    energies_j,
    stance_terms,
)
from pawjump.simple.params import (
    TABLE_4_2,
    TABLE_4_3,
    InitialConditions,
    SimpleModelError,
    SimpleParams,
    check_leg_length,
)

TAKEOFF_EVENTS = ("leg_extended", "normal_force_zero")
EVENT_NAMES = ("leg_extended", "normal_force_zero", "hip_strike", "front_strike")
DEFAULT_RTOL = 1e-6
DEFAULT_ATOL = 1e-9
DEFAULT_T_MAX_S = 1.0
DEFAULT_WALL_LIMIT_S = 20.0   # wall-clock seconds one stance may take (the thesis stance: ~10 ms)
# |Fx/N| grows without bound as N -> 0 at a normal-force takeoff; the peak is taken while the toe
# carries at least this fraction of the weight.
FRICTION_LOAD_FRACTION = 0.05
ALLOWED_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")


@dataclass(frozen=True)
class SolveOptions:
    """Integrator settings: method (a solve_ivp method), rtol, atol, t_max_s (stance time limit [s]),
    max_step_s (largest step [s]; events are found from sign changes between steps, so a smaller step
    catches an event function that dips below zero and back within one step), wall_limit_s (wall-clock
    seconds the solver may take before the stance is refused with a SimpleModelError)."""

    method: str = "RK45"
    rtol: float = DEFAULT_RTOL
    atol: float = DEFAULT_ATOL
    t_max_s: float = DEFAULT_T_MAX_S
    max_step_s: float = math.inf
    wall_limit_s: float = DEFAULT_WALL_LIMIT_S

    def __post_init__(self) -> None:
        if self.method not in ALLOWED_METHODS:
            raise SimpleModelError(f"method: must be one of {', '.join(ALLOWED_METHODS)}, got {self.method!r}")
        for name in ("rtol", "atol", "t_max_s", "wall_limit_s"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise SimpleModelError(f"{name}: must be a finite number > 0, got {value!r}")
        if not (isinstance(self.max_step_s, (int, float)) and self.max_step_s > 0.0):
            raise SimpleModelError(f"max_step_s: must be > 0 (inf for no limit), got {self.max_step_s!r}")


@dataclass(frozen=True)
class StanceResult:
    """Outcome of one stance. Takeoff quantities are NaN when ``took_off`` is False.

    takeoff_velocity_m_s: CG speed at the end of stance; takeoff_angle_rad: atan2(vy, vx), negative for a
    descending takeoff; min_normal_force_n and peak_friction_ratio (|Fx/N| the pinned toe needed, over
    the points where N is at least 5 % of the weight) and peak_hip_torque_nm (max |tau|) are taken over the solver's steps;
    hip_work_j is integrated with the state. Energies are in J.
    """

    params: SimpleParams
    initial: InitialConditions
    options: SolveOptions
    takeoff_event: str
    took_off: bool
    end_time_s: float
    takeoff_time_s: float
    takeoff_velocity_m_s: float
    takeoff_angle_rad: float
    takeoff_vx_m_s: float
    takeoff_vy_m_s: float
    end_state: dict[str, float]
    min_normal_force_n: float
    peak_friction_ratio: float
    peak_hip_torque_nm: float
    hip_work_j: float
    delta_kinetic_j: float
    delta_gravity_j: float
    delta_spring_j: float
    n_steps: int
    t_s: np.ndarray = field(repr=False, compare=False)
    states: np.ndarray = field(repr=False, compare=False)

    @property
    def upward(self) -> bool:
        """True for a takeoff with the CG velocity pointing above the horizontal."""
        return self.took_off and self.takeoff_angle_rad > 0.0

    @property
    def energy_balance_error_j(self) -> float:
        """(Delta T + Delta V_g + Delta V_s) - W_hip [J]; zero for an exact solution."""
        return self.delta_kinetic_j + self.delta_gravity_j + self.delta_spring_j - self.hip_work_j

    @property
    def energy_balance_relative(self) -> float:
        """|energy balance error| over the largest of |W|, |Delta T|, |Delta V_g|, |Delta V_s|."""
        scale = max(abs(self.hip_work_j), abs(self.delta_kinetic_j), abs(self.delta_gravity_j), abs(self.delta_spring_j))
        return abs(self.energy_balance_error_j) / scale if scale > 0.0 else 0.0

    def to_dict(self) -> dict[str, object]:
        """JSON-able summary: NaN becomes None."""

        def clean(value: float) -> float | None:
            return None if math.isnan(value) else float(value)

        return {
            "takeoff_time_s": clean(self.takeoff_time_s),
            "takeoff_velocity_m_s": clean(self.takeoff_velocity_m_s),
            "takeoff_angle_rad": clean(self.takeoff_angle_rad),
            "takeoff_event": self.takeoff_event,
            "took_off": self.took_off,
            "upward": self.upward,
            "end_time_s": self.end_time_s,
            "min_normal_force_n": clean(self.min_normal_force_n),
            "peak_friction_ratio": clean(self.peak_friction_ratio),
            "peak_hip_torque_nm": clean(self.peak_hip_torque_nm),
            "hip_work_j": self.hip_work_j,
            "energy_balance_error_j": self.energy_balance_error_j,
            "end_state": dict(self.end_state),
            "params": self.params.as_dict(),
            "initial": self.initial.as_dict(),
            "n_steps": self.n_steps,
        }


def _make_problem(params: SimpleParams, initial: InitialConditions):
    """Right-hand side and the four directed, terminal event functions, closed over the inputs."""
    theta0, thetadot0, d_e, l = initial.theta0, initial.thetadot0, params.d_e, params.l

    # y.tolist(): plain floats make the math-module closed forms about twice as fast as numpy scalars
    def rhs(t, y):
        gamma, gamma_dot, d, d_dot, _ = y.tolist()
        terms = stance_terms(t, gamma, gamma_dot, d, d_dot, theta0, thetadot0, params)
        return [gamma_dot, terms.gamma_ddot, d_dot, terms.d_ddot, terms.hip_torque_nm * thetadot0]

    def leg_extended(t, y):
        return y[2] - d_e

    def normal_force_zero(t, y):
        gamma, gamma_dot, d, d_dot, _ = y.tolist()
        return stance_terms(t, gamma, gamma_dot, d, d_dot, theta0, thetadot0, params).normal_force_n

    def hip_strike(t, y):
        gamma, d = float(y[0]), float(y[2])
        return d * math.sin(theta0 + thetadot0 * t - gamma)

    def front_strike(t, y):
        gamma, d = float(y[0]), float(y[2])
        return d * math.sin(theta0 + thetadot0 * t - gamma) + l * math.sin(gamma)

    events = (leg_extended, normal_force_zero, hip_strike, front_strike)
    for event, direction in zip(events, (1.0, -1.0, -1.0, -1.0)):
        event.terminal = True
        event.direction = direction
    return rhs, events


class _WallClockLimit(Exception):
    def __init__(self, t_s: float) -> None:
        super().__init__(t_s)
        self.t_s = t_s


_GUARD_EVERY = 256   # right-hand-side calls between two looks at the clock (a look costs ~50 ns)


def _guarded(rhs, limit_s: float):
    """``rhs`` that raises _WallClockLimit once ``limit_s`` of wall-clock time have passed: no input can
    hang the integrator (its step shrinking without end, or a stiff stance taking millions of steps)."""
    deadline = time.monotonic() + limit_s
    calls = [0]

    def guarded(t, y):
        calls[0] += 1
        if calls[0] % _GUARD_EVERY == 0 and time.monotonic() > deadline:
            raise _WallClockLimit(float(t))
        return rhs(t, y)

    return guarded


def _initial_event(params: SimpleParams, initial: InitialConditions, y0: np.ndarray) -> str | None:
    """The stance can be over at t = 0; body below ground is an input error."""
    hip, front = body_heights_m(0.0, initial.gamma0, initial.d0, initial.theta0, initial.thetadot0, params, math)
    if hip <= 0.0 or front <= 0.0:
        which = "hip" if hip <= 0.0 else "front end"
        raise SimpleModelError(
            f"theta0/gamma0/d0: the body's {which} starts at or below the ground "
            f"(hip {hip:.4g} m, front {front:.4g} m); both must be > 0"
        )
    if initial.d0 >= params.d_e and initial.d0dot > 0.0:
        return "leg_extended"
    terms = stance_terms(0.0, *y0[:4], initial.theta0, initial.thetadot0, params)
    if terms.normal_force_n <= 0.0:
        return "normal_force_zero"
    return None


def solve_stance(
    params: SimpleParams = TABLE_4_2,
    initial: InitialConditions = TABLE_4_3,
    *,
    options: SolveOptions | None = None,
) -> StanceResult:
    """Integrate the stance from ``initial`` to the first event; see the module docstring for events.

    Raises :class:`SimpleModelError` for inconsistent inputs (d0 > d_e, body below the ground). Never
    hangs: a stance still going at ``options.t_max_s`` ends with ``takeoff_event='time_limit'``.
    """
    options = options or SolveOptions()
    check_leg_length(params, initial)
    y0 = np.array([initial.gamma0, initial.gammadot0, initial.d0, initial.d0dot, 0.0])
    immediate = _initial_event(params, initial, y0)
    if immediate is not None:
        return _result(params, initial, options, immediate, np.array([0.0]), y0[:, None])
    rhs, events = _make_problem(params, initial)
    try:
        sol = solve_ivp(
            _guarded(rhs, options.wall_limit_s), (0.0, options.t_max_s), y0, method=options.method,
            rtol=options.rtol, atol=options.atol, max_step=options.max_step_s, events=events,
        )
    except _WallClockLimit as exc:
        raise SimpleModelError(
            f"stance: the {options.method} solver ran past its wall-clock limit of {options.wall_limit_s:g} s at "
            f"t = {exc.t_s:.4g} s of {options.t_max_s:g} s (a stiff or runaway stance); give inputs nearer the thesis "
            "robot (Tables 4.2, 4.3), a stiff method (--method Radau) or a larger wall_limit_s") from None
    if sol.status == -1:
        return _result(params, initial, options, f"solver_failure: {sol.message}", sol.t, sol.y)
    event = "time_limit"
    if sol.status == 1:
        event = next(name for name, times in zip(EVENT_NAMES, sol.t_events) if len(times))
    return _result(params, initial, options, event, sol.t, sol.y)


def _result(params, initial, options, event, t_s, states) -> StanceResult:
    """Summarize a trajectory: t_s (n,) [s], states (5, n)."""
    theta0, thetadot0 = initial.theta0, initial.thetadot0
    gamma, gamma_dot, d, d_dot, work = states
    terms = stance_terms(t_s, gamma, gamma_dot, d, d_dot, theta0, thetadot0, params, xp=np)
    normal, friction = np.asarray(terms.normal_force_n), np.asarray(terms.friction_force_n)
    pressed = normal >= FRICTION_LOAD_FRACTION * params.m * params.g
    friction_ratio = np.abs(friction[pressed] / normal[pressed]) if pressed.any() else np.array([math.nan])
    end = -1
    t_end, end_values = float(t_s[end]), [float(v) for v in states[:4, end]]
    vx, vy = cg_velocity_m_s(t_end, *end_values, theta0, thetadot0, params, math)
    x, y = cg_position_m(t_end, end_values[0], end_values[2], theta0, thetadot0, params, math)
    kinetic, gravity, spring = energies_j(t_s[[0, end]], gamma[[0, end]], gamma_dot[[0, end]], d[[0, end]],
                                          d_dot[[0, end]], theta0, thetadot0, params)
    took_off = event in TAKEOFF_EVENTS
    nan = math.nan
    return StanceResult(
        params=params,
        initial=initial,
        options=options,
        takeoff_event=event,
        took_off=took_off,
        end_time_s=t_end,
        takeoff_time_s=t_end if took_off else nan,
        takeoff_velocity_m_s=math.hypot(vx, vy) if took_off else nan,
        takeoff_angle_rad=math.atan2(vy, vx) if took_off else nan,
        takeoff_vx_m_s=vx if took_off else nan,
        takeoff_vy_m_s=vy if took_off else nan,
        end_state={
            "t_s": t_end, "theta_rad": theta0 + thetadot0 * t_end,
            "gamma_rad": end_values[0], "gammadot_rad_s": end_values[1], "d_m": end_values[2],
            "ddot_m_s": end_values[3], "x_m": x, "y_m": y, "vx_m_s": vx, "vy_m_s": vy,
        },
        min_normal_force_n=float(normal.min()),
        peak_friction_ratio=float(friction_ratio.max()),
        peak_hip_torque_nm=float(np.abs(terms.hip_torque_nm).max()),
        hip_work_j=float(work[end]),
        delta_kinetic_j=float(kinetic[1] - kinetic[0]),
        delta_gravity_j=float(gravity[1] - gravity[0]),
        delta_spring_j=float(spring[1] - spring[0]),
        n_steps=len(t_s) - 1,
        t_s=np.asarray(t_s),
        states=np.asarray(states),
    )
