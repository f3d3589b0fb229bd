"""Measurements on a trace: flight detection, the thesis jump metrics and scene outcomes (jump).

Imports ``plant``, ``robot`` and ``parameters``; never runs a simulation.
"""
