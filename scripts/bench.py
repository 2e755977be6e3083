"""``make bench``: every benchmark, one after the other, each printing its own ratios."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
BENCHMARKS = ["bench_catenary.py", "bench_planning.py", "bench_air_kernel.py", "bench_lift_sim.py",
              "bench_batch.py", "bench_pressure.py"]


def main() -> int:
    status = 0
    for name in BENCHMARKS:
        print(f"=== {name} ===", flush=True)
        status |= subprocess.call([sys.executable, str(HERE / name), *sys.argv[1:]])
    return status


if __name__ == "__main__":
    sys.exit(main())
