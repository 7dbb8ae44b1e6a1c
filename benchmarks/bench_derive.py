"""Time the symbolic derivation of every template against SymPy's LagrangesMethod.

Each measurement runs in a fresh Python process, so that nothing is cached: ``import
ridelab`` and ``import sympy`` are timed apart, then ``ridelab.symbolic.derive`` on a
vehicle of each template (first call: the derivation; second call on a variant with other
values: the cache by structure), then ``Derivation.numeric()``. The peer is SymPy's
``LagrangesMethod`` on the same ``L = T - U`` (it has no dissipation argument, so it gets
the undamped problem; its ``form_lagranges_equations`` plus ``mass_matrix`` and the linear
coefficients by ``jacobian``).

Run from the repository root:  .venv/bin/python benchmarks/bench_derive.py
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

TEMPLATES = ("quarter-car", "bounce-pitch", "half-car", "full-car")

CHILD = textwrap.dedent(
    """
    import json, sys, time
    template = sys.argv[1]
    t0 = time.perf_counter()
    import sympy
    t1 = time.perf_counter()
    import ridelab
    from ridelab.symbolic import derive
    from ridelab import Body, Corner, Vehicle
    t2 = time.perf_counter()

    def corner(**extra):
        values = dict(distance_to_cg=1.3, spring_rate=3.0e4, damping=2.5e3)
        if template != "bounce-pitch":
            values |= dict(unsprung_mass=40.0, tire_rate=2.0e5, tire_damping=50.0)
        if template == "full-car":
            values |= dict(track_width=1.5, anti_roll_rate=1.0e4)
        values.update(extra)
        return Corner(**values)

    if template == "quarter-car":
        q = corner()
        wheel = Corner(spring_rate=q.spring_rate, damping=q.damping,
                       unsprung_mass=q.unsprung_mass, tire_rate=q.tire_rate,
                       tire_damping=q.tire_damping)
        car = Vehicle(template, Body(mass=400.0), wheel=wheel)
        key = "wheel.spring_rate"
    else:
        body = Body(mass=1500.0, pitch_inertia=2500.0,
                    roll_inertia=500.0 if template == "full-car" else None)
        car = Vehicle(template, body, front=corner(), rear=corner(distance_to_cg=1.5))
        key = "front.spring_rate"
    t3 = time.perf_counter()
    d = derive(car)
    t4 = time.perf_counter()
    d2 = derive(car.with_parameters({key: 2.0e4}))
    t5 = time.perf_counter()
    d2.numeric()
    t6 = time.perf_counter()
    d2.numeric()
    t7 = time.perf_counter()

    from sympy.physics.mechanics import LagrangesMethod
    q = list(d.equations.coordinates)
    L = d.T - d.U
    t8 = time.perf_counter()
    lm = LagrangesMethod(L, q)
    lm.form_lagranges_equations()
    mass = lm.mass_matrix
    stiffness = (lm.forcing).jacobian(q)
    t9 = time.perf_counter()
    same = sympy.simplify(mass - d.equations.M) == sympy.zeros(*mass.shape) and (
        sympy.simplify(stiffness + d.equations.K) == sympy.zeros(*stiffness.shape))
    print(json.dumps(dict(
        n_dof=len(d.coordinates), import_sympy=t1 - t0, import_ridelab=t2 - t1,
        derive=t4 - t3, derive_cached=t5 - t4, numeric_first=t6 - t5, numeric=t7 - t6,
        lagranges_method=t9 - t8, peer_agrees=bool(same))))
    """
)


def main() -> None:
    rows = []
    for template in TEMPLATES:
        run = subprocess.run(
            [sys.executable, "-c", CHILD, template], capture_output=True, text=True
        )
        if run.returncode:
            sys.exit(f"{template}: the child process failed:\n{run.stderr}")
        rows.append((template, json.loads(run.stdout)))
    print(
        "| template | DOF | derive (fresh process) | derive, variant (cached) | numeric() "
        "first / next | SymPy LagrangesMethod, undamped | peer's M, K equal | target |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for template, r in rows:
        target = "< 10 s: **met**" if r["derive"] < 10 else "< 10 s: **not met**"
        print(
            f"| {template} | {r['n_dof']} | {r['derive']:.2f} s | {r['derive_cached'] * 1e3:.1f} ms"
            f" | {r['numeric_first'] * 1e3:.1f} / {r['numeric'] * 1e3:.2f} ms"
            f" | {r['lagranges_method']:.2f} s | {'yes' if r['peer_agrees'] else 'NO'}"
            f" | {target if template == 'full-car' else ''} |"
        )
    r = rows[0][1]
    print(
        f"\nimport sympy {r['import_sympy']:.2f} s, import ridelab {r['import_ridelab']:.2f} s "
        "(not included above)."
    )


if __name__ == "__main__":
    main()
