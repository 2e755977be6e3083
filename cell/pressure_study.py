"""The minimum supply pressure of a method for a material, by the paper's protocol or by bisection.

A *trial* is one simulated lift in the cell (``cell.cell_sim.simulate_cell_lift``, the robot
following its verified plan) at a supply pressure, with the outflow's vibration seeded and the
strip's placement perturbed by a seeded small noise (normal, 2 mm in x and y, 0.5 deg in yaw,
documented assumptions); it succeeds when the strip is still held at the end of the hold. Trial
``i`` of a search uses seed ``base_seed + i`` whatever the pressure, so both protocols see the same
trials.

Protocols (5 kPa resolution, the paper's Sec. II-B):

- ``paper``: P0 is the least pressure that holds the strip statically at the end pose, here the
  quasi-static static hold (``cell.quasi_static``: f N(P0) = the strip's weight), rounded down to
  5 kPa (a documented deviation: the paper measured it). Lift at P = P0 + 5; on a failure raise P
  by 5; on a success run 10 more trials (seeds 1-10); fix P if all succeed, else raise it by 5
  and repeat.
- ``bisect``: the same criterion (the first trial and the 10 more all succeed at P, on the same
  5 kPa grid above P0), with the first pressure at which trial 0 succeeds found by doubling and
  bisection (one run per probe) instead of 5 kPa steps; then as the paper. It assumes that each
  trial's success is monotone in P, which the ``paper`` protocol does not. It saves runs when the
  minimum lies many steps above P0, and can cost one or two more when it lies a few steps above.

A search is one task (``search_task``), so searches run in parallel on any
``concurrent.futures``-style executor: local processes, or a Dask cluster's ``get_executor()``.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from cell.quasi_static import holding_force_N
from cell.scenario import Scenario
from planning.errors import InputError

STEP_KPA = 5.0
PLACEMENT_NOISE_M = 0.002
YAW_NOISE_DEG = 0.5
MAX_PRESSURE_KPA = 600.0


@dataclass
class SearchResult:
    """One material and method's search.

    Attributes:
        p_min_kpa: the least pressure meeting the criterion (inf if none up to 600 kPa).
        runs: trials simulated.
        p0_kpa: the protocol's starting pressure.
        trials: (pressure, seed, held, wall s) of every trial, in order.
    """

    material: int
    method: str
    protocol: str
    p_min_kpa: float
    runs: int
    p0_kpa: float
    wall_s: float
    trials: list[tuple[float, int, bool, float]] = field(default_factory=list)


def static_hold_pressure_kpa(material_number: int) -> float:
    """P0: the least pressure (kPa, 5 kPa grid, rounded down) whose quasi-static holding force
    carries the hanging strip's weight along the face (f N(P) = q x length)."""
    from scipy.optimize import brentq

    from planning.materials import material

    m = material(material_number)
    weight = m.q_N_per_m * m.length_m
    p = brentq(lambda x: m.f_gripper * holding_force_N(x, m) - weight, 1e-3, MAX_PRESSURE_KPA)
    return STEP_KPA * math.floor(p / STEP_KPA)


def perturbed(scenario: Scenario, seed: int) -> Scenario:
    """The scenario with the strip's placement perturbed by the seeded placement noise."""
    rng = np.random.default_rng(seed)
    dx, dy = rng.normal(0.0, PLACEMENT_NOISE_M, 2)
    dyaw = rng.normal(0.0, YAW_NOISE_DEG)
    p = scenario.placement
    placement = dataclasses.replace(p, x_m=p.x_m + dx, y_m=p.y_m + dy, yaw_deg=p.yaw_deg + dyaw)
    return dataclasses.replace(scenario, placement=placement, random_seed=seed)


def lift_trial(scenario: Scenario, material_number: int, method: str, pressure_kpa: float,
               seed: int, num_links: int) -> bool:
    """One simulated lift; True if the strip is held at the end."""
    from cell.cell_sim import simulate_cell_lift
    from planning.materials import material

    result = simulate_cell_lift(scenario=perturbed(scenario, seed),
                                material=material(material_number), method=method,
                                pressure_kpa=pressure_kpa, seed=seed, num_links=num_links,
                                stop_when_dropped=True)
    return bool(result.summary["held"])


def quasi_static_trial(scenario: Scenario, material_number: int, method: str,
                       pressure_kpa: float, seed: int, num_links: int) -> bool:
    """A trial judged by the quasi-static model (``cell.quasi_static``) instead of a simulation:
    deterministic and fast, for previews and for testing the protocols and executors."""
    from cell.quasi_static import required_margin_N
    from planning.materials import material

    return required_margin_N(pressure_kpa, material(material_number), method) >= 0.0


TRIALS = {"simulation": lift_trial, "quasi-static": quasi_static_trial}


class _Trials:
    """Runs and remembers trials (pressure, seed) -> held."""

    def __init__(self, scenario, material_number, method, num_links, base_seed, trial):
        self.args = (scenario, material_number, method)
        self.num_links = num_links
        self.base_seed = base_seed
        self.trial = trial
        self.log: list[tuple[float, int, bool, float]] = []
        self.cache: dict[tuple[float, int], bool] = {}

    def __call__(self, pressure: float, i: int) -> bool:
        key = (pressure, i)
        if key not in self.cache:
            from cell.lift_sim import SimulationDivergedError

            t0 = time.perf_counter()
            seed = self.base_seed + i
            try:
                held = self.trial(*self.args, pressure, seed, self.num_links)
            except SimulationDivergedError as err:
                raise SimulationDivergedError(
                    f"trial of material {self.args[1]}, method {self.args[2]} at {pressure:g} kPa "
                    f"(seed {seed}) diverged: {err}") from None
            self.cache[key] = held
            self.log.append((pressure, self.base_seed + i, held, time.perf_counter() - t0))
        return self.cache[key]

    def all_succeed(self, pressure: float, confirm: int) -> bool:
        return all(self(pressure, i) for i in range(confirm + 1))


def paper_protocol(trials: _Trials, p0: float, confirm: int) -> float:
    p = p0 + STEP_KPA
    while p <= MAX_PRESSURE_KPA:
        if trials(p, 0) and all(trials(p, i) for i in range(1, confirm + 1)):
            return p
        p += STEP_KPA
    return math.inf


def bisect_protocol(trials: _Trials, p0: float, confirm: int) -> float:
    """The paper's criterion with the first pressure found by bisection on trial 0 alone.

    k0, the least k >= 1 at which trial 0 succeeds at P0 + 5 k, is bracketed by doubling and
    bisected (one run per probe); from there the 10 confirmations run, and on a failure the
    pressure rises by 5 kPa as in the paper. If each trial's success is monotone in P, no k < k0
    can meet the criterion, so the answer is the paper protocol's, found in about
    2 log2(k0) + 10 runs instead of k0 + 10.
    """

    def first(k: int) -> bool:
        return trials(p0 + STEP_KPA * k, 0)

    lo, hi = 0, 1
    while not first(hi):
        lo, hi = hi, 2 * hi
        if p0 + STEP_KPA * hi > MAX_PRESSURE_KPA:
            return math.inf
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if first(mid):
            hi = mid
        else:
            lo = mid
    k = hi
    while p0 + STEP_KPA * k <= MAX_PRESSURE_KPA:
        if trials.all_succeed(p0 + STEP_KPA * k, confirm):
            return p0 + STEP_KPA * k
        k += 1
    return math.inf


def search_task(scenario: Scenario, material_number: int, method: str, protocol: str,
                confirm: int, num_links: int, base_seed: int, trial=lift_trial) -> SearchResult:
    """One material and method's search (a picklable task for any executor)."""
    if protocol not in ("paper", "bisect"):
        raise InputError("--protocol", "paper or bisect", protocol)
    t0 = time.perf_counter()
    p0 = static_hold_pressure_kpa(material_number)
    trials = _Trials(scenario, material_number, method, num_links, base_seed, trial)
    run = paper_protocol if protocol == "paper" else bisect_protocol
    p_min = run(trials, p0, confirm)
    return SearchResult(material=material_number, method=method, protocol=protocol,
                        p_min_kpa=p_min, runs=len(trials.log), p0_kpa=p0,
                        wall_s=time.perf_counter() - t0, trials=trials.log)


def make_executor(*, workers: int, scheduler: str | None):
    """A ``concurrent.futures``-style executor: local processes, or a Dask cluster."""
    if scheduler:
        try:
            from dask.distributed import Client
        except ImportError:
            raise InputError("--scheduler", "a Dask scheduler address, with dask[distributed] "
                             "installed (the `cluster` extra)", scheduler) from None
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as err:
            raise InputError("--scheduler", "a reachable Dask scheduler address", scheduler,
                             detail=str(err).splitlines()[0]) from None
        return client.get_executor()
    from concurrent.futures import ProcessPoolExecutor

    return ProcessPoolExecutor(max_workers=workers)
