"""The pressure study's trial models: one trial, several at once, and P0, per model.

A *trial* is one simulated lift at a supply pressure, with the outflow's vibration seeded and
the strip lying slightly off where the robot expects it (seeded placement noise, normal: 2 mm
in x and y, 0.5 deg in yaw; documented assumptions: the gripper follows the NOMINAL path while
the strip is displaced, so the grasp lands a little off). It succeeds when the strip is still
held at the end of the hold. Every setting (links, grasp and hold, plant, placement) is the
scenario's. Trial models (``MODELS``):

- ``planar`` (default): ``cell.lift_sim.simulate_lift`` with the kinematic planar carrier: the
  gripper follows the method's TCP path exactly; the placement noise acts along the strip
  only (its x offset shifts the path relative to the strip; y and yaw are out of the planar
  model's plane and are not represented). Confirmations run side by side in plants of at
  most ``MAX_BATCH_COPIES`` copies each (``cell.lift_batch``).
- ``cell``: ``cell.cell_sim.simulate_cell_lift``: the robot follows its verified plan for the
  nominal placement (planned once per process and method) while the strip lies displaced by
  all three noise components.
- ``quasi-static``: ``cell.quasi_static`` judges the trial (deterministic, milliseconds): a
  preview, and the oracle of the protocol tests.

P0, the least pressure that holds the strip statically at the end pose:

- simulated (``simulated_static_hold``): one planar lift at a pressure that lifts the strip
  (150 kPa, doubled until it does), then, ``RELEASE_DELAY_S`` into the hold, the supply
  pressure decays as exp(-t / ``RELEASE_TAU_S``); P0 is the least pressure on the 5 kPa grid
  above the one at which the strip is lost. ``planar_trial_p0`` measures it on a trial's own
  run instead, released the same way after its hold.
- quasi-static (``quasi_static_hold``): f N(P0) = the strip's weight, rounded down to 5 kPa.

The runs judge "held" on the state sampled at the scenario's ``simulation.sensor_rate_hz`` (the
shipped ``study`` scenario: 50 Hz, since a trial reads no wrench) and the planar ones build
their plants without visual geometry (the same physics, less work per step).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from dexlift.cell.air_laws import PneumaticConstants
from dexlift.cell.cell_sim import simulate_cell_lift, verified_plan
from dexlift.cell.judge import lost_stage, summarise
from dexlift.cell.kernel import RELEASE_DELAY_S
from dexlift.cell.lift_batch import simulate_lift_batch
from dexlift.cell.lift_paths import scenario_gripper
from dexlift.cell.lift_sim import LiftOptions, method_path, simulate_lift
from dexlift.cell.quasi_static import holding_force_N, required_margin_N
from dexlift.cell.scenario import Scenario
from dexlift.planning.geometry import RATED_SUPPLY_PRESSURE_KPA
from dexlift.planning.materials import Material
from dexlift.planning.methods import method as method_of
from dexlift.planning.paths import LiftPath

STEP_KPA = 5.0
MAX_PRESSURE_KPA = RATED_SUPPLY_PRESSURE_KPA
"""The searches' top: the gripper's rated supply pressure (kPa)."""
STATIC_LIFT_KPA = 150.0
"""The first lift pressure of the simulated static hold (doubled until the strip is lifted)."""
RELEASE_TAU_S = 4.0
"""Time constant of the simulated static hold's pressure release (s): the pressure falls by
~5 % in the 0.2 s a strip takes to come off, so P0 is found to about one 5 kPa step."""
RELEASE_FLOOR_KPA = 1.0
"""The release ends when the pressure reaches this (kPa): a strip held below it gets P0 = 5."""
_QUIET = LiftOptions(stop_when_dropped=True, visuals=False)
MAX_BATCH_COPIES = 5
"""The most copies ``planar_trials`` puts in one plant: more are split into plants of as equal
sizes as can be. Drake's cost per copy grows with the plant (each contact's Jacobian spans
every copy's velocities): 10 held copies of material 4, D, 95 kPa took 68.7 s in one plant,
55.1 s in two of 5, 54.6 s in 4 + 3 + 3, 54.3 s in 6 + 4, 64.8 s in five of 2 and 10.0 s
alone (session 11, measured with the plant's output ports unsampled, a configuration then
tried and dropped); with them sampled, as shipped, 60.0 s in one plant against 55.4 s in two
(1.08 x; ``scripts/bench_batch.py --sizes 10 --material 4 --method D --pressure 95``, beside
one other job; docs/benchmarks.md). A copy's outcome does not depend on its mates beyond
the contact solver's tolerance (``cell.lift_batch``)."""



def static_hold_pressure_kpa(m: Material, constants: PneumaticConstants | None = None) -> float:
    """The quasi-static P0 (kPa, 5 kPa grid, rounded down): the holding force f N(P) carries
    the hanging strip's weight along the face (f N(P) = q x length)."""
    from scipy.optimize import brentq

    weight = m.q_N_per_m * m.length_m
    p = brentq(lambda x: m.f_gripper * holding_force_N(x, m, constants) - weight, 1e-3,
               MAX_PRESSURE_KPA)
    return STEP_KPA * math.floor(p / STEP_KPA)


def quasi_static_hold(scenario: Scenario, material_number: int | None,
                      method: str) -> tuple[float, int]:
    """(P0, runs) by the quasi-static model (no runs)."""
    return static_hold_pressure_kpa(scenario.material_of(material_number), scenario.air()), 0


def nominal_path(scenario: Scenario, material_number: int | None, method: str,
                 dx_m: float = 0.0) -> LiftPath:
    """The method's TCP path in S for the scenario's strip, shifted by -dx along the strip
    (the strip lies dx further along x_S than the path assumes)."""
    path = method_path(scenario, scenario.material_of(material_number), method_of(method))
    if dx_m == 0.0:
        return path
    wp = path.waypoints.copy()
    wp["x_strip_m"] = wp["x_strip_m"] - dx_m
    return LiftPath(method=path.method, tcp=path.tcp, waypoints=wp,
                    meta={**path.meta, "placement_offset_x_m": dx_m})


def simulated_static_hold(scenario: Scenario, material_number: int | None,
                          method: str) -> tuple[float, int]:
    """(P0, runs): the least 5 kPa grid pressure above the one at which a slowly released strip
    is lost at the method's end pose (planar carrier; see the module docstring)."""
    m = scenario.material_of(material_number)
    p_lift, runs = STATIC_LIFT_KPA, 0
    while p_lift <= MAX_PRESSURE_KPA:
        hold_s = RELEASE_DELAY_S + RELEASE_TAU_S * math.log(p_lift / RELEASE_FLOOR_KPA)
        r = simulate_lift(material=m, method=method, pressure_kpa=p_lift, seed=0,
                          scenario=scenario.with_simulation(hold_s=hold_s),
                          path=nominal_path(scenario, material_number, method),
                          options=dataclasses.replace(_QUIET, release_tau_s=RELEASE_TAU_S))
        runs += 1
        t = r.samples["t_s"].to_numpy()
        held = r.samples["held"].to_numpy()
        t_release = r.schedule.t_lift_end_s + RELEASE_DELAY_S
        lifted = (t >= r.schedule.t_lift_start_s) & (t < t_release)
        if not lifted.any() or not held[lifted].all():
            p_lift *= 2.0  # not lifted at this pressure: the release says nothing yet
            continue
        return p0_from_release(r, t_release), runs
    return MAX_PRESSURE_KPA, runs


def p0_from_release(result, t_release_s: float) -> float:
    """P0 from a released hold (a ``LiftResult`` run with ``stop_when_dropped``): the least
    5 kPa grid pressure above the supply pressure at the first sample after ``t_release_s`` at
    which the strip is not held; if the run was stopped by a drop that fell after its last
    sample (between it and the check that saw it), the pressure at the last sample; 5 kPa if
    the strip was held down to the release's floor."""
    samples = result.samples
    t = samples["t_s"].to_numpy()
    supply = samples["supply_kpa"].to_numpy()
    lost = (t >= t_release_s) & ~samples["held"].to_numpy()
    if lost.any():
        p_lost = float(supply[np.argmax(lost)])
    elif result.summary.get("t_stopped_s") is not None and t[-1] >= t_release_s:
        p_lost = float(supply[-1])
    else:
        p_lost = 0.0
    return STEP_KPA * (math.floor(p_lost / STEP_KPA) + 1)


def planar_trial_p0(scenario: Scenario, material_number: int | None, method: str,
                    pressure_kpa: float, seed: int) -> tuple[bool, str, float | None]:
    """``planar_trial``, and, if it succeeds, P0 measured on the same run: after the trial's
    hold, the supply pressure decays as exp(-t / ``RELEASE_TAU_S``) and P0 is found as in
    ``simulated_static_hold`` (the strip has hung at the end pose for the whole hold). The
    trial's outcome is judged at the end of its hold, before the release, so it is the one
    ``planar_trial`` gives. Returns (held, stage lost in, P0 or None if not held)."""
    dx, _, _ = placement_noise(scenario, seed)
    hold_s = scenario.simulation.hold_s
    release_s = RELEASE_TAU_S * math.log(max(pressure_kpa, RELEASE_FLOOR_KPA) / RELEASE_FLOOR_KPA)
    r = simulate_lift(material=scenario.material_of(material_number), method=method,
                      pressure_kpa=pressure_kpa, seed=seed,
                      scenario=scenario.with_simulation(hold_s=hold_s + release_s),
                      path=nominal_path(scenario, material_number, method, dx),
                      options=dataclasses.replace(_QUIET, release_tau_s=RELEASE_TAU_S,
                                                  release_delay_s=hold_s))
    t_release = r.schedule.t_lift_end_s + hold_s
    df = r.samples
    t = df["t_s"].to_numpy()
    # the samples a plain trial (ending at t_release) has: t_k = k period <= t_release - period
    period = 1.0 / scenario.simulation.sensor_rate_hz
    trial_part = df[t <= period * math.floor(t_release / period + 1e-9) - period + 1e-9]
    summary = summarise(trial_part, r.schedule)
    held = bool(summary["held"])
    if held and r.summary["t_stopped_s"] is not None:
        # stopped by a drop: held only if still held at the first sample after the trial
        after = t > trial_part["t_s"].iloc[-1] + 1e-9
        held = bool(after.any() and df["held"].to_numpy()[after][0])
        if not held:
            summary.update(held=False, t_drop_s=summary["t_drop_s"] or t_release)
    if not held:
        return False, lost_stage(summary, r.schedule), None
    return True, "", p0_from_release(r, t_release)


def placement_noise(scenario: Scenario, seed: int) -> tuple[float, float, float]:
    """(dx m, dy m, dyaw deg): the seeded placement noise of trial ``seed``, normal with the
    scenario's ``simulation.placement_noise_m`` and ``placement_noise_yaw_deg`` as standard
    deviations (each trial's draws are the same standard normals scaled: halving the noise
    halves every trial's shift)."""
    sim = scenario.simulation
    rng = np.random.default_rng(seed)
    dx, dy = rng.normal(0.0, sim.placement_noise_m, 2)
    return float(dx), float(dy), float(rng.normal(0.0, sim.placement_noise_yaw_deg))


def perturbed(scenario: Scenario, seed: int) -> Scenario:
    """The scenario with the strip's placement perturbed by the seeded placement noise."""
    dx, dy, dyaw = placement_noise(scenario, seed)
    p = scenario.placement
    placement = dataclasses.replace(p, x_m=p.x_m + dx, y_m=p.y_m + dy, yaw_deg=p.yaw_deg + dyaw)
    return dataclasses.replace(scenario, placement=placement, random_seed=seed)


def outcome(result) -> tuple[bool, str]:
    """(held at the end, the stage in which the strip was lost: "grasp" (never held), "lift",
    "hold", or "" if held) of a simulated lift."""
    return bool(result.summary["held"]), lost_stage(result.summary, result.schedule)


def planar_trial(scenario: Scenario, material_number: int | None, method: str, pressure_kpa: float,
                 seed: int) -> tuple[bool, str]:
    """One simulated lift on the planar carrier: ``outcome``."""
    dx, _, _ = placement_noise(scenario, seed)
    return outcome(simulate_lift(
        material=scenario.material_of(material_number), method=method,
        pressure_kpa=pressure_kpa,
        seed=seed, scenario=scenario,
        path=nominal_path(scenario, material_number, method, dx), options=_QUIET))


def planar_trials(scenario: Scenario, material_number: int | None, method: str,
                  pressure_kpa: float, seeds: list[int]) -> list[tuple[bool, str]]:
    """Trials ``seeds`` at one pressure on planar carriers, simulated side by side in plants of
    at most ``MAX_BATCH_COPIES`` copies (``cell.lift_batch``, ``batch_chunks``): ``outcome``
    per seed, as ``planar_trial`` would give it (to the contact solver's tolerance)."""
    out: list[tuple[bool, str]] = []
    for chunk in batch_chunks(seeds):
        paths = [nominal_path(scenario, material_number, method, placement_noise(scenario, s)[0])
                 for s in chunk]
        out += [(o.held, o.lost_in) for o in simulate_lift_batch(
            material=scenario.material_of(material_number), method=method,
            pressure_kpa=pressure_kpa, seeds=chunk, paths=paths, scenario=scenario)]
    return out


def batch_chunks(seeds: list[int], max_copies: int = MAX_BATCH_COPIES) -> list[list[int]]:
    """``seeds`` in order, split into the fewest plants of at most ``max_copies`` copies, their
    sizes differing by at most one."""
    if max_copies < 1:
        raise ValueError(f"max_copies must be 1 or more, got {max_copies}")
    n = -(-len(seeds) // max_copies)
    if n == 0:
        return []
    if n == 1:
        return [list(seeds)]
    size, extra = divmod(len(seeds), n)
    out, start = [], 0
    for i in range(n):
        end = start + size + (i < extra)
        out.append(list(seeds[start:end]))
        start = end
    return out


_PLANS: dict = {}


def cell_trial(scenario: Scenario, material_number: int | None, method: str, pressure_kpa: float,
               seed: int) -> tuple[bool, str]:
    """One simulated lift in the cell, the robot following its plan for the nominal placement
    while the strip lies perturbed: ``outcome``."""
    m = scenario.material_of(material_number)
    key = (repr(scenario), material_number, method)
    if key not in _PLANS:
        _PLANS[key] = verified_plan(scenario=scenario, material=m, method=method)
    return outcome(simulate_cell_lift(
        scenario=perturbed(scenario, seed), material=m, method=method, pressure_kpa=pressure_kpa,
        seed=seed, plan=_PLANS[key], options=LiftOptions(stop_when_dropped=True)))


def quasi_static_trial(scenario: Scenario, material_number: int | None, method: str,
                       pressure_kpa: float, seed: int) -> bool:
    """A trial judged by the quasi-static model (``cell.quasi_static``) instead of a simulation:
    deterministic and fast, for previews and for testing the protocols and executors."""
    m = scenario.material_of(material_number)
    return bool(required_margin_N(pressure_kpa, m, method, constants=scenario.air(),
                                  gripper_geometry=scenario_gripper(scenario)) >= 0.0)


Trial = Callable[[Scenario, "int | None", str, float, int], "bool | tuple[bool, str]"]
"""A trial: held (or (held, stage lost in)) from (scenario, material, method, kPa, seed)."""
StaticHold = Callable[[Scenario, "int | None", str], tuple[float, int]]
"""P0 and the runs it took, from (scenario, material, method)."""
Trials = Callable[[Scenario, "int | None", str, float, list[int]], list[tuple[bool, str]]]
"""Several trials at one pressure at once: (held, stage lost in) per seed."""
TrialP0 = Callable[[Scenario, "int | None", str, float, int],
                   tuple[bool, str, "float | None"]]
"""A trial that also measures P0 on its run if it succeeds: (held, stage lost in, P0)."""


@dataclass(frozen=True)
class TrialModel:
    """A trial model: one trial, the P0 finder, and optionally several trials at once (None:
    one after another) and the trial that measures P0 on its own run (None: ``bisect`` runs
    the P0 finder first)."""

    trial: Trial
    static_hold: StaticHold
    batch: Trials | None = None
    trial_p0: TrialP0 | None = None


MODELS: dict[str, TrialModel] = {
    "planar": TrialModel(planar_trial, simulated_static_hold, planar_trials, planar_trial_p0),
    "cell": TrialModel(cell_trial, simulated_static_hold),
    "quasi-static": TrialModel(quasi_static_trial, quasi_static_hold),
}
"""Trial model name -> ``TrialModel``."""
