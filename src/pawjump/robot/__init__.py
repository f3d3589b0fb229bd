"""The robot description: the validated RobotSpec (spec), its sources, design scaling and TOML reading.

Imports nothing of pawjump but ``parameters``; every other layer reads a robot from here. The bundled
robots are the TOML files in ``pawjump/robots/`` (a data folder, read with ``importlib.resources``).
"""
