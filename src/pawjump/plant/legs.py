"""Leg names and sides: the order of every four-leg array (model addresses, trace columns, profiles).

No MuJoCo here, so the trace and the metrics can name legs without building a model.
"""

from __future__ import annotations

import numpy as np

LEGS: tuple[str, ...] = ("fl", "fr", "rl", "rr")   # front-left, front-right, rear-left, rear-right
FRONT = np.array([True, True, False, False])        # True for the front legs, in LEGS order
