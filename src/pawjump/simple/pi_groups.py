"""Pi groups of the simple model (thesis Table 4.6) and the time scale of eqs. 4.11-4.12.

The base configuration (Table 4.2, l_base = 0.322 m) has unit time scale. Matching the gravity group
g t^2 / l to the base gives t = sqrt(l / l_base) (in seconds, t_base = 1 s); t enters only the velocity
and spring groups.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from pawjump.simple.params import TABLE_4_2

BASE_BODY_LENGTH_M = TABLE_4_2.l
PI_GROUP_NAMES = ("pi_v", "pi_d0", "pi_de", "pi_k", "pi_I", "pi_g")
INDEPENDENT_GROUPS = ("pi_de", "pi_d0", "pi_k", "pi_I")
PI_GROUP_LABELS = {
    "pi_v": "v t / l",
    "pi_d0": "d0 / l",
    "pi_de": "d_e / l",
    "pi_k": "k t^2 / m",
    "pi_I": "I / (m l^2)",
    "pi_g": "g t^2 / l",
}


def time_scale_s(l_m, *, l_base_m: float = BASE_BODY_LENGTH_M):
    """Eq. 4.12: t = sqrt(l / l_base) [s] (scalar or array)."""
    return np.sqrt(np.asarray(l_m, dtype=float) / l_base_m)


@dataclass(frozen=True)
class PiGroups:
    """The six groups of Table 4.6 (dimensionless; pi_g equals g / l_base for every model)."""

    pi_v: float
    pi_d0: float
    pi_de: float
    pi_k: float
    pi_I: float
    pi_g: float

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def pi_groups(*, v_m_s, l_m, m_kg, k_n_m, I_kg_m2, d0_m, d_e_m, g_m_s2=9.81, l_base_m: float = BASE_BODY_LENGTH_M):
    """Table 4.6 groups from the physical variables; works elementwise on arrays.

    Returns a dict of the six group names; use :class:`PiGroups` for one scalar run.
    """
    t = time_scale_s(l_m, l_base_m=l_base_m)
    l, m = np.asarray(l_m, dtype=float), np.asarray(m_kg, dtype=float)
    return {
        "pi_v": np.asarray(v_m_s) * t / l,
        "pi_d0": np.asarray(d0_m) / l,
        "pi_de": np.asarray(d_e_m) / l,
        "pi_k": np.asarray(k_n_m) * t * t / m,
        "pi_I": np.asarray(I_kg_m2) / (m * l * l),
        "pi_g": g_m_s2 * t * t / l,
    }


def pi_groups_of(result) -> PiGroups:
    """Pi groups of a :class:`~pawjump.simple.solve.StanceResult` (pi_v is NaN without takeoff)."""
    p, ic = result.params, result.initial
    groups = pi_groups(v_m_s=result.takeoff_velocity_m_s, l_m=p.l, m_kg=p.m, k_n_m=p.k, I_kg_m2=p.I,
                       d0_m=ic.d0, d_e_m=p.d_e, g_m_s2=p.g)
    return PiGroups(**{name: float(value) for name, value in groups.items()})
