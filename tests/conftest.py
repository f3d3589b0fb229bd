"""Session-wide test setup, loaded before any test module imports MuJoCo."""

import os

# MuJoCo picks its GL backend when first imported: headless machines render offscreen through EGL.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"
