"""The trace of one run: the column layout the controller kernel writes every step, and ``Trace``."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pawjump.plant.legs import LEGS


def _cols(prefix: str) -> list[str]:
    return [f"{prefix}_{leg}" for leg in LEGS]


LOG_COLUMNS: tuple[str, ...] = tuple(
    ["time_s"] + _cols("hip_angle_rad") + _cols("shaft_angle_rad") + _cols("hip_desired_rad")
    + _cols("wheel_speed_rad_s") + _cols("wheel_desired_rad_s") + _cols("leg_compression_m")
    + _cols("hip_current_a") + _cols("wheel_current_a") + _cols("hip_torque_nm") + _cols("wheel_torque_nm")
    + ["battery_voltage_v", "battery_current_a"] + _cols("wheel_normal_force_n") + ["body_normal_force_n"]
    + ["cg_x_m", "cg_y_m", "cg_z_m", "body_x_m", "body_y_m", "body_z_m", "body_pitch_rad", "body_up_z"]
    + [f"wheel_{a}_m_{leg}" for leg in LEGS for a in ("x", "y", "z")]
    # drivetrain state for the energy books (tests/plant/test_energy_books.py)
    + _cols("hip_shaft_rate_rad_s") + _cols("hip_motor_voltage_v") + _cols("hip_current_end_a") + _cols("wheel_duty")
)
COL = {name: i for i, name in enumerate(LOG_COLUMNS)}


def _block(name: str) -> slice:
    start = COL[f"{name}_{LEGS[0]}"]
    return slice(start, start + 4)


# Column offsets (first leg of each four-leg block) for the numba kernel and the metrics
C_HIP_ANGLE, C_SHAFT, C_HIP_DES = COL["hip_angle_rad_fl"], COL["shaft_angle_rad_fl"], COL["hip_desired_rad_fl"]
C_W_SPEED, C_W_DES, C_COMPRESSION = COL["wheel_speed_rad_s_fl"], COL["wheel_desired_rad_s_fl"], COL["leg_compression_m_fl"]
C_HIP_I, C_WHEEL_I = COL["hip_current_a_fl"], COL["wheel_current_a_fl"]
C_HIP_T, C_WHEEL_T = COL["hip_torque_nm_fl"], COL["wheel_torque_nm_fl"]
C_VB, C_IB, C_W_TOUCH, C_B_TOUCH = COL["battery_voltage_v"], COL["battery_current_a"], COL["wheel_normal_force_n_fl"], COL["body_normal_force_n"]
C_CG, C_BODY, C_PITCH, C_UP, C_W_POS = COL["cg_x_m"], COL["body_x_m"], COL["body_pitch_rad"], COL["body_up_z"], COL["wheel_x_m_fl"]
C_HIP_RATE, C_HIP_V, C_HIP_I_END, C_W_DUTY = (COL["hip_shaft_rate_rad_s_fl"], COL["hip_motor_voltage_v_fl"],
                                              COL["hip_current_end_a_fl"], COL["wheel_duty_fl"])


@dataclass(frozen=True)
class Trace:
    """Time series of one run: ``data`` is (n_steps, len(columns))."""

    data: np.ndarray
    columns: tuple[str, ...] = LOG_COLUMNS

    def __getitem__(self, name: str) -> np.ndarray:
        if name in COL:
            return self.data[:, COL[name]]
        if f"{name}_{LEGS[0]}" in COL:
            return self.data[:, _block(name)]
        raise KeyError(f"unknown trace column {name!r}")

    def __contains__(self, name: str) -> bool:
        return name in COL or f"{name}_{LEGS[0]}" in COL

    @property
    def time_s(self) -> np.ndarray:
        return self.data[:, 0]

    def to_dataframe(self):
        import pandas as pd

        return pd.DataFrame(self.data, columns=list(self.columns))
