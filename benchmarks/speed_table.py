import time, dataclasses, json, sys
from drake_osprey import paper_scenario, simulate
p = paper_scenario()
rows = []
for sign, acc in (("boundary_layer", 1e-5), ("exact", 1e-4)):
    for backend in ("python", "fused"):
        for scheme in ("runge_kutta3", "runge_kutta5"):
            s = p.replace(controller=dataclasses.replace(p.controller, sign=sign)).with_simulator(accuracy=acc, integration_scheme=scheme)
            best = None
            for _ in range(2 if backend == "fused" else 1):
                r = simulate(s, backend=backend)
                best = r.wall_time_s if best is None else min(best, r.wall_time_s)
            rows.append((sign, acc, backend, scheme, best, r.steps, r.derivative_evaluations, 1e6 * best / r.derivative_evaluations))
            print(rows[-1], flush=True)
json.dump(rows, open("/tmp/speed.json", "w"))
