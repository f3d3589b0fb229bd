"""Development-time derivation of the simple model's equations of motion with sympy (eqs. 4.2-4.10).

Not used at run time: :mod:`pawjump.simple.dynamics` holds the closed-form results, and the tests
check them against these expressions. Run ``python -m pawjump.simple.derivation`` to print them.
Needs sympy (a test dependency).
"""

from __future__ import annotations


def derive() -> dict[str, object]:
    """Lagrange's equations in (gamma, d) with theta = theta0 + thetadot0 t prescribed.

    Returns sympy expressions in the symbols G, Gd, D, Dd, TH, THd (gamma, gamma', d, d', theta,
    theta') and l, m, k, I, d_e, g: ``M`` (2x2, divided by m), ``f`` (2, divided by m), the CG
    accelerations ``x_ddot``/``y_ddot`` and ``hip_torque`` (generalized force on theta) in terms of the
    accelerations Gdd, Ddd, and ``energy`` (T + V). Unsimplified (fast); ``main`` prints simplified forms.
    """
    import sympy as sp

    t = sp.symbols("t")
    l, m, k, I, d_e, g = sp.symbols("l m k I d_e g", positive=True)
    gamma, d, theta = (sp.Function(n)(t) for n in ("gamma", "d", "theta"))
    x = l / 2 * sp.cos(gamma) - d * sp.cos(theta - gamma)
    y = l / 2 * sp.sin(gamma) + d * sp.sin(theta - gamma)
    kinetic = m / 2 * (x.diff(t) ** 2 + y.diff(t) ** 2) + I / 2 * gamma.diff(t) ** 2
    potential = m * g * y + k / 2 * (d_e - d) ** 2
    lagrangian = kinetic - potential

    G, Gd, Gdd, D, Dd, Ddd, TH, THd = sp.symbols("G Gd Gdd D Dd Ddd TH THd")
    derivatives = {gamma.diff(t, 2): Gdd, d.diff(t, 2): Ddd, theta.diff(t, 2): 0,
                   gamma.diff(t): Gd, d.diff(t): Dd, theta.diff(t): THd}

    def plain(expr):
        return expr.subs(derivatives).subs({gamma: G, d: D, theta: TH})

    def euler_lagrange(q):
        return plain(sp.diff(lagrangian.diff(q.diff(t)), t) - lagrangian.diff(q))

    eqs = [sp.expand(euler_lagrange(q) / m) for q in (gamma, d)]
    M = sp.Matrix([[sp.diff(e, a) for a in (Gdd, Ddd)] for e in eqs])
    f = [sp.expand(-(e - sp.diff(e, Gdd) * Gdd - sp.diff(e, Ddd) * Ddd)) for e in eqs]
    return {
        "M": M,
        "f": f,
        "x_ddot": sp.expand(plain(x.diff(t, 2))),
        "y_ddot": sp.expand(plain(y.diff(t, 2))),
        "hip_torque": sp.expand(euler_lagrange(theta)),
        "energy": plain(kinetic + potential),
        "symbols": {"G": G, "Gd": Gd, "Gdd": Gdd, "D": D, "Dd": Dd, "Ddd": Ddd, "TH": TH, "THd": THd,
                    "l": l, "m": m, "k": k, "I": I, "d_e": d_e, "g": g},
    }


def main() -> None:
    import sympy as sp

    result = derive()
    print("M / m =", result["M"].applyfunc(sp.simplify))
    for i, fi in enumerate(result["f"], start=1):
        print(f"f{i} / m =", sp.collect(sp.expand(sp.simplify(fi)), sp.symbols("Gd Dd THd")))
    print("x'' =", result["x_ddot"])
    print("y'' =", result["y_ddot"])
    print("tau =", sp.simplify(result["hip_torque"]))


if __name__ == "__main__":
    main()
