"""Real-time factor of a full lift (method D, material 2, 105 kPa, 50-link strip).

Median of ``--runs`` runs (sim time / wall time) and a short cProfile summary of one run.
Usage: python scripts/bench_lift_sim.py [--num-links 50] [--runs 3] [--speed 0.05]
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import statistics
import time

from cell.lift_sim import simulate_lift
from planning.materials import material


def run_once(num_links: int, speed: float, method: str) -> float:
    t0 = time.perf_counter()
    r = simulate_lift(material=material(2), method=method, pressure_kpa=105.0,
                      num_links=num_links, tcp_speed_m_per_s=speed)
    return r.schedule.t_end_s / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--num-links", type=int, default=50)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--speed", type=float, default=0.05)
    ap.add_argument("--method", default="D")
    args = ap.parse_args()
    rtf = [run_once(args.num_links, args.speed, args.method) for _ in range(args.runs)]
    print(f"real-time factor ({args.num_links} links, method {args.method}): median "
          f"{statistics.median(rtf):.2f} x  runs {', '.join(f'{x:.2f}' for x in rtf)}  "
          f"(goal >= 1 x)")
    prof = cProfile.Profile()
    prof.enable()
    run_once(args.num_links, args.speed, args.method)
    prof.disable()
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(8)
    print(out.getvalue())


if __name__ == "__main__":
    main()
