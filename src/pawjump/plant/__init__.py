"""The physics plant: MjSpec -> MjModel (robot + scene), legs, the libmujoco loader, the drivetrain,
the tyre law, the controllers, the numba time loop (kernel), its stop rules, the flight law and the trace.

Imports only ``robot`` and ``parameters``.
"""
