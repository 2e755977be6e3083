"""The compiled air step (``cell.air_kernel``, numba) against the numpy reference it reproduces
bit for bit (``AirField.step_reference``), measured side by side in this run.

    python scripts/bench_air_kernel.py [--quick] [--repeats 3] [--material 4] [--method D]
                                       [--pressure 95] [--copies 5]

Each measurement is a fresh process with ``DEXLIFT_AIR_KERNEL`` set to ``compiled`` or
``numpy`` (the two alternate, ``--repeats`` times), timing, after the imports and one trial
that warms the process up (seed 0; a process's first lift costs several seconds more, as the
study's workers pay once), one study trial (``planar_trial``: the study scenario, 20 links,
seed 1) and one batch of ``--copies`` of them (``planar_trials``, seeds 1..copies: in one
plant up to ``MAX_BATCH_COPIES``, 5, in plants of at most five beyond). The kernel is compiled
once per machine into numba's cache (the first, uncounted run here; about 15 s). Prints the
medians (wall and CPU time), their ratios, and whether the two kernels gave the same verdicts
(a check of the timing's setting only: ``tests/test_air_kernel.py`` tests the forces).
``--quick``: one repeat and a batch of 2, whatever ``--repeats`` and ``--copies`` say.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

CHILD = """
import json, sys, time
from dexlift.cell.scenario import load_scenario
from dexlift.cell.study_trials import planar_trial, planar_trials
material, method = int(sys.argv[1]), sys.argv[2]
pressure, copies = float(sys.argv[3]), int(sys.argv[4])
sc = load_scenario(name="study")
planar_trial(sc, material, method, pressure, 0)  # the process's warm-up, not counted
t0, c0 = time.perf_counter(), time.process_time()
one = planar_trial(sc, material, method, pressure, 1)
t1, c1 = time.perf_counter(), time.process_time()
batch = planar_trials(sc, material, method, pressure, list(range(1, copies + 1)))
t2, c2 = time.perf_counter(), time.process_time()
print(json.dumps({"single_s": t1 - t0, "batch_s": t2 - t1, "single_cpu_s": c1 - c0,
                  "batch_cpu_s": c2 - c1, "verdicts": [one, *batch]}))
"""


def measure(kernel: str, args: argparse.Namespace, copies: int) -> dict:
    env = {**os.environ, "DEXLIFT_AIR_KERNEL": kernel}
    out = subprocess.run([sys.executable, "-c", CHILD, str(args.material), args.method,
                          str(args.pressure), str(copies)], env=env, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--material", type=int, default=4)
    ap.add_argument("--method", default="D")
    ap.add_argument("--pressure", type=float, default=95.0)
    ap.add_argument("--copies", type=int, default=5)
    args = ap.parse_args()
    repeats, copies = (1, 2) if args.quick else (max(1, args.repeats), max(1, args.copies))
    from dexlift.cell.numpy_rules import NUMPY_CABS_MODE, NUMPY_FUSES_CMUL, NUMPY_RULES_MISSED
    from dexlift.cell.study_trials import MAX_BATCH_COPIES

    print(f"material {args.material}, method {args.method}, {args.pressure:g} kPa; numpy's "
          f"complex product fused: {NUMPY_FUSES_CMUL}, |z| rule {NUMPY_CABS_MODE}; rules not "
          f"reproduced: {', '.join(NUMPY_RULES_MISSED) or 'none'}", flush=True)
    where = "in one plant" if copies <= MAX_BATCH_COPIES else f"in plants of <= {MAX_BATCH_COPIES}"
    measure("compiled", args, 1)  # compiles the kernel into numba's cache if it is not there
    runs: dict[str, list[dict]] = {"compiled": [], "numpy": []}
    for r in range(repeats):
        for kernel in (("compiled", "numpy") if r % 2 == 0 else ("numpy", "compiled")):
            runs[kernel].append(m := measure(kernel, args, copies))
            print(f"  {kernel:8s} one trial {m['single_s']:6.2f} s ({m['single_cpu_s']:.2f} s "
                  f"CPU), {copies} {where} {m['batch_s']:6.2f} s "
                  f"({m['batch_cpu_s']:.2f} s CPU)", flush=True)
    parts = ("single_s", "batch_s", "single_cpu_s", "batch_cpu_s")
    med = {k: {p: statistics.median(m[p] for m in v) for p in parts} for k, v in runs.items()}
    same = all(a["verdicts"] == b["verdicts"] for a, b in zip(runs["compiled"], runs["numpy"],
                                                               strict=True))
    for label, part in (("one trial", "single"), (f"{copies} trials {where}", "batch")):
        w = med["numpy"][f"{part}_s"], med["compiled"][f"{part}_s"]
        c = med["numpy"][f"{part}_cpu_s"], med["compiled"][f"{part}_cpu_s"]
        print(f"{label}: numpy {w[0]:.2f} s, compiled {w[1]:.2f} s: {w[0] / w[1]:.2f} x wall; "
              f"CPU {c[0]:.2f} against {c[1]:.2f} s: {c[0] / c[1]:.2f} x")
    print(f"same verdicts: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
