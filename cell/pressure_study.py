"""The minimum supply pressure of a method for a material, by the paper's protocol or by bisection.

A *trial* is one simulated lift at a supply pressure (``cell.study_trials``: the trial
models, the placement noise and the P0 finders). Trial ``i`` of a search uses seed
``base_seed + i`` whatever the pressure, so both protocols see the same trials. P0 is the
least pressure that holds the strip statically at the end pose.

Protocols (5 kPa resolution, the paper's Sec. II-B):

- ``paper``: lift at P = P0 + 5; on a failure raise P by 5; on a success run 10 more trials
  (seeds 1-10); fix P if all succeed, else raise it by 5 and repeat.
- ``bisect``: the same criterion (the first trial and the 10 more all succeed at P, on the same
  5 kPa grid above P0), assuming each trial's success is monotone in P (which the ``paper``
  protocol does not): trial 0's threshold by growing steps from below and bisection, then the
  confirmations together at that pressure (batches of simulations in plants of at most five,
  ``cell.study_trials.planar_trials``, where the model has them: ``planar``), those failing
  raised 5 kPa at a time, together; trials that succeeded at a lower pressure are not rerun
  (``bisect_protocol``).

A search is one task (``search_task``), so searches run in parallel on any
``concurrent.futures``-style executor: local processes, or a Dask cluster's ``get_executor()``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from dexlift.cell.samples import SimulationDivergedError
from dexlift.cell.scenario import Scenario
from dexlift.cell.study_trials import (
    MAX_PRESSURE_KPA,
    MODELS,
    STEP_KPA,
    TrialModel,
)
from dexlift.planning.errors import InputError

PROTOCOLS = ("paper", "bisect")
RERUNS = ("batched", "sequential")


@dataclass(frozen=True)
class SearchSpec:
    """One search: a material (Table 1's number, or None: the scenario's own, its material
    file) and method, the protocol, the confirmations, the first seed."""

    material: int | None
    method: str
    protocol: str
    confirm: int = 10
    base_seed: int = 0
    reruns: str = "batched"
    """``bisect``'s failing confirmations: ``batched`` (together, 5 kPa at a time) or
    ``sequential`` (one after another; ``bisect_protocol``)."""


@dataclass
class SearchResult:
    """One material and method's search.

    Attributes:
        p_min_kpa: the least pressure meeting the criterion (inf if none up to 600 kPa).
        runs: simulated runs (trials, and the static-hold runs that found P0).
        p0_kpa: P0, the grid's floor (with ``bisect`` on the planar model: as measured on
            trial 0's first successful run; NaN if trial 0 never succeeded).
        trials: (pressure, seed, held, wall s) of every trial, in order.
        p0_runs: of ``runs``, those that found P0.
        lost_in: per trial, the stage in which the strip was lost ("" if held; "" for trial
            models that do not say).
    """

    material: int | str
    method: str
    protocol: str
    p_min_kpa: float
    runs: int
    p0_kpa: float
    wall_s: float
    trials: list[tuple[float, int, bool, float]] = field(default_factory=list)
    p0_runs: int = 0
    lost_in: list[str] = field(default_factory=list)


class TrialLog:
    """Runs and remembers trials (pressure, seed) -> held."""

    def __init__(self, scenario: Scenario, spec: SearchSpec, model: TrialModel,
                 *, measure_p0: bool = False) -> None:
        self.args = (scenario, spec.material, spec.method)
        self.base_seed = spec.base_seed
        self.trial = model.trial
        self.batch = model.batch
        self.trial_p0 = model.trial_p0 if measure_p0 else None
        self.p0: float | None = None
        """With ``trial_p0``: P0 as measured on trial 0's first successful run."""
        self.log: list[tuple[float, int, bool, float]] = []
        self.lost_in: list[str] = []
        self.cache: dict[tuple[float, int], bool] = {}

    def __call__(self, pressure: float, i: int) -> bool:
        key = (pressure, i)
        if key not in self.cache:
            t0 = time.perf_counter()
            seed = self.base_seed + i
            trial_p0 = self.trial_p0 if i == 0 and self.p0 is None else None
            out: bool | tuple[bool, str]
            try:
                if trial_p0 is not None:
                    held_p0, lost_p0, p0 = trial_p0(*self.args, pressure, seed)
                    out = (held_p0, lost_p0)
                    self.p0 = p0
                else:
                    out = self.trial(*self.args, pressure, seed)
            except SimulationDivergedError as err:
                raise SimulationDivergedError(
                    f"trial of material {self.args[1]}, method {self.args[2]} at {pressure:g} kPa "
                    f"(seed {seed}) diverged: {err}") from None
            held, lost_in = (bool(out[0]), out[1]) if isinstance(out, tuple) else (bool(out), "")
            self.cache[key] = held
            self.log.append((pressure, self.base_seed + i, held, time.perf_counter() - t0))
            self.lost_in.append(lost_in)
        return self.cache[key]

    def many(self, pressure: float, indices: list[int]) -> list[bool]:
        """Trials ``indices`` at one pressure: in one batch if the model has one (each logged
        with an equal share of the batch's wall time), else one after another."""
        todo = [i for i in indices if (pressure, i) not in self.cache]
        if len(todo) > 1 and self.batch is not None:
            t0 = time.perf_counter()
            seeds = [self.base_seed + i for i in todo]
            try:
                outs = self.batch(*self.args, pressure, seeds)
            except SimulationDivergedError:
                outs = None  # one copy diverged: each trial alone (which names the culprit)
            if outs is not None:
                share = (time.perf_counter() - t0) / len(todo)
                for i, seed, (held, lost_in) in zip(todo, seeds, outs, strict=True):
                    self.cache[(pressure, i)] = bool(held)
                    self.log.append((pressure, seed, bool(held), share))
                    self.lost_in.append(lost_in)
        return [self(pressure, i) for i in indices]


def paper_protocol(trials: TrialLog, p0: float, confirm: int) -> float:
    p = p0 + STEP_KPA
    while p <= MAX_PRESSURE_KPA:
        if trials(p, 0) and all(trials(p, i) for i in range(1, confirm + 1)):
            return p
        p += STEP_KPA
    return math.inf


def bisect_protocol(trials: TrialLog, p0: float, confirm: int, reruns: str = "batched") -> float:
    """The paper's criterion (trial 0 and the ``confirm`` more all succeed at P, on the 5 kPa
    grid above P0) in fewer runs, assuming each trial's success is monotone in P.

    Under that assumption every trial i has a threshold P_i (the least grid pressure at which it
    succeeds) and the criterion's answer is max_i P_i. So:

    1. k0, the least k >= 1 at which trial 0 succeeds at P0 + 5 k, is bracketed by probes at
       k = 1, 3, 6, 10, 15, ... (growing steps: a failing trial, lost in the grasp, costs about
       a tenth of a succeeding one, so the search approaches from below rather than doubling
       far above k0) and bisected (one run per probe);
    2. the ``confirm`` confirmation trials run together at the current answer
       (``TrialLog.many``: one batch where the trial model has one); those that failed run
       together again (one batch) at the answer raised 5 kPa, and so on until none fails
       (``reruns="batched"``); or (``"sequential"``) each that failed runs again, one after
       another, at the current answer raised 5 kPa at a time until it succeeds (fewer runs,
       none batched; ``scripts/bench_pressure.py --compare-reruns`` measures both). Trials that
       succeeded at a lower pressure are known to succeed at the answer and are not rerun.

    About sqrt(2 k0) + log2(sqrt(2 k0)) + ``confirm`` runs, plus one per failing confirmation
    and step (sum over the confirmations of k_i - k0 for those above trial 0's k0), against
    the paper protocol's k0 + ``confirm`` and 1 + ``confirm`` more per step. Only the
    ``paper`` protocol runs every trial at the final pressure.
    """

    def ok(k: int, i: int) -> bool:
        return trials(p0 + STEP_KPA * k, i)

    k_max = math.floor((MAX_PRESSURE_KPA - p0) / STEP_KPA + 1e-9)
    if k_max < 1:
        return math.inf
    lo, hi, step = 0, 1, 1
    while not ok(hi, 0):
        if hi == k_max:
            return math.inf
        step += 1
        lo, hi = hi, min(hi + step, k_max)
    if trials.p0 is not None and trials.p0 > p0:
        # P0 measured on trial 0's run (``search_task``): the answer lies above it, and trial
        # 0 succeeds there if it succeeded at a lower pressure
        lo = max(lo, math.floor((trials.p0 - p0) / STEP_KPA + 1e-9))
        if lo >= k_max:
            return math.inf
        hi = max(hi, lo + 1)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ok(mid, 0):
            hi = mid
        else:
            lo = mid
    k = _confirmed_step(trials, p0, hi, k_max, confirm, reruns)
    return math.inf if k is None else p0 + STEP_KPA * k


def _confirmed_step(trials: TrialLog, p0: float, k: int, k_max: int, confirm: int,
                    reruns: str) -> int | None:
    """Step 2 of ``bisect_protocol``: the least step >= k at which confirmations 1..confirm
    all succeed (None: none up to k_max)."""
    if reruns not in RERUNS:
        raise ValueError(f"reruns must be one of {RERUNS}, got {reruns!r}")
    pending = list(range(1, confirm + 1))
    held = trials.many(p0 + STEP_KPA * k, pending)
    pending = [i for i, h in zip(pending, held, strict=True) if not h]
    if reruns == "sequential":
        for i in pending:
            while not trials(p0 + STEP_KPA * k, i):
                k += 1
                if k > k_max:
                    return None
        return k
    while pending:
        k += 1
        if k > k_max:
            return None
        held = trials.many(p0 + STEP_KPA * k, pending)
        pending = [i for i, h in zip(pending, held, strict=True) if not h]
    return k


def grid_threshold_kpa(held: Callable[[float], bool], start_kpa: float, *,
                       step_kpa: float = STEP_KPA, max_kpa: float = MAX_PRESSURE_KPA) -> float:
    """The least pressure on the ``step_kpa`` grid at which ``held`` is true, searched from
    ``start_kpa`` by doubling steps (down while it holds, up while it fails) and bisection,
    assuming ``held`` is monotone; inf if it fails up to ``max_kpa``.

    Raises:
        ValueError: ``start_kpa`` not a finite positive number.
    """
    if not (math.isfinite(start_kpa) and start_kpa > 0.0):
        raise ValueError(f"start_kpa must be a finite positive pressure, got {start_kpa!r}")
    k = max(1, round(start_kpa / step_kpa))
    k_max = math.floor(max_kpa / step_kpa + 1e-9)
    k = min(k, k_max)
    if held(k * step_kpa):
        hi, lo, jump = k, 0, 1
        while hi - jump >= 1:
            if not held((hi - jump) * step_kpa):
                lo = hi - jump
                break
            hi -= jump
            jump *= 2
    else:
        lo, jump = k, 1
        while True:
            if lo == k_max:
                return math.inf
            cand = min(lo + jump, k_max)
            if held(cand * step_kpa):
                hi = cand
                break
            lo, jump = cand, jump * 2
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if held(mid * step_kpa):
            hi = mid
        else:
            lo = mid
    return hi * step_kpa


def search_task(scenario: Scenario, spec: SearchSpec, model: TrialModel) -> SearchResult:
    """One material and method's search (a picklable task for any executor).

    ``paper`` finds P0 first (``model.static_hold``). ``bisect`` does too unless the model has
    a ``trial_p0``: then trial 0 is searched on the whole 5 kPa grid (5, 10, ... kPa; P0 is a
    grid pressure, so the grid above P0 is part of it), its first successful run also measures
    P0 (``cell.study_trials.planar_trial_p0``: the release after the hold), and the answer is
    the larger of the search's and P0 + 5 kPa: under the monotonicity bisect assumes, every
    trial that succeeds at a lower pressure succeeds at P0 + 5, so this is the criterion's
    answer on the grid above this P0. It saves the separate static-hold run (a whole lift) per
    search. This P0 is a different measurement from ``static_hold``'s (trial 0's seed and
    placement noise, lifted at the probe's pressure, released after the whole hold): the two
    protocols' answers agree whenever the answer exceeds P0 + 5 by either measurement.
    """
    if spec.protocol not in PROTOCOLS:
        raise InputError("--protocol", "paper or bisect", spec.protocol)
    t0 = time.perf_counter()
    if spec.protocol == "bisect" and model.trial_p0 is not None:
        trials = TrialLog(scenario, spec, model, measure_p0=True)
        p_star = bisect_protocol(trials, 0.0, spec.confirm, spec.reruns)
        p0, p0_runs = (math.nan if trials.p0 is None else trials.p0), 0
        p_min = p_star if math.isnan(p0) else max(p_star, p0 + STEP_KPA)
        if p_min > MAX_PRESSURE_KPA:
            p_min = math.inf
    else:
        p0, p0_runs = model.static_hold(scenario, spec.material, spec.method)
        trials = TrialLog(scenario, spec, model)
        p_min = (paper_protocol(trials, p0, spec.confirm) if spec.protocol == "paper"
                 else bisect_protocol(trials, p0, spec.confirm, spec.reruns))
    label = spec.material if spec.material is not None else scenario.material_of(None).name
    return SearchResult(material=label, method=spec.method, protocol=spec.protocol,
                        p_min_kpa=p_min, runs=len(trials.log) + p0_runs, p0_kpa=p0,
                        wall_s=time.perf_counter() - t0, trials=trials.log, p0_runs=p0_runs,
                        lost_in=trials.lost_in)


def run_study(*, scenario: Scenario, specs: list[SearchSpec], model: str, executor,
              progress: Callable[[int, int, SearchResult], None] | None = None,
              ) -> list[SearchResult]:
    """Every search on ``executor``; results in the order of ``specs``.

    ``progress(done, total, result)`` is called as each search completes (in completion
    order). The executor's futures must work with ``concurrent.futures.as_completed``
    (local process pools and Dask's ``ClientExecutor`` do).
    """
    from concurrent.futures import as_completed

    if model not in MODELS:
        raise InputError("--model", "one of " + ", ".join(MODELS), model)
    jobs = {executor.submit(search_task, scenario, spec, MODELS[model]): k
            for k, spec in enumerate(specs)}
    done: dict[int, SearchResult] = {}
    for k, job in enumerate(as_completed(jobs), 1):
        result = job.result()
        done[jobs[job]] = result
        if progress is not None:
            progress(k, len(jobs), result)
    return [done[k] for k in range(len(specs))]


def study_specs(*, materials: list[int | None], methods: list[str], protocol: str,
                confirm: int, base_seed: int, reruns: str = "batched") -> list[SearchSpec]:
    """The searches of a study, in (material, method) order."""
    return [SearchSpec(material=n, method=m, protocol=protocol, confirm=confirm,
                       base_seed=base_seed, reruns=reruns) for n in materials for m in methods]
