"""The minimum-pressure protocols and executors (Fig. 11 study).

The protocols are checked with the quasi-static trial model (deterministic, milliseconds),
whose minimum pressure is known independently (``cell.quasi_static.minimum_pressure_kpa``);
the simulated search runs in the slow suite.
"""

import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from dexlift.cell.executors import make_executor
from dexlift.cell.pressure_study import SearchSpec, run_study, search_task, study_specs
from dexlift.cell.quasi_static import minimum_pressure_kpa
from dexlift.cell.scenario import load_scenario
from dexlift.cell.study_trials import (
    STEP_KPA,
    TrialModel,
    batch_chunks,
    quasi_static_hold,
    quasi_static_trial,
    static_hold_pressure_kpa,
)
from dexlift.planning.materials import material

QS = TrialModel(quasi_static_trial, quasi_static_hold)


def _grid_answer(number: int, method: str) -> float:
    """The least pressure on the protocol's grid P0 + 5 k (k >= 1) at or above the estimate."""
    p0 = static_hold_pressure_kpa(material(number))
    k = max(1, math.ceil((minimum_pressure_kpa(material(number), method) - p0) / STEP_KPA - 1e-9))
    return p0 + STEP_KPA * k


@pytest.mark.parametrize("number", [1, 2, 3, 4])
@pytest.mark.parametrize("method", ["A", "D"])
def test_protocols_agree_with_the_oracle(number, method):
    scenario = load_scenario()
    paper = search_task(scenario, SearchSpec(number, method, "paper", 10), QS)
    bisect = search_task(scenario, SearchSpec(number, method, "bisect", 10), QS)
    assert paper.p_min_kpa == bisect.p_min_kpa == _grid_answer(number, method)
    # The paper protocol: one run per failing 5 kPa step, then 11 at the answer.
    k = round((paper.p_min_kpa - paper.p0_kpa) / STEP_KPA)
    assert paper.runs == (k - 1) + 11
    # Trial 0: g growing probes (k = 1, 3, 6, ...: g (g + 1) / 2 >= k), bisection of the last
    # gap (< g wide), then the 10 confirmations.
    g = math.ceil((math.sqrt(8 * k + 1) - 1) / 2)
    assert bisect.runs <= g + max(math.ceil(math.log2(g)), 0) + 10
    assert all(held for p, _, held, _ in paper.trials if p == paper.p_min_kpa)


def test_bisect_needs_fewer_runs_where_the_search_is_long():
    """Over the 16 searches of the quasi-static study: where P_min lies 6 or more steps above
    P0, bisect needs fewer runs than the paper's protocol; closer, at most one more (its
    growing probes overshoot a short search by one)."""
    scenario = load_scenario()
    long_searches = 0
    for n in (1, 2, 3, 4):
        for m in "ABCD":
            paper = search_task(scenario, SearchSpec(n, m, "paper", 10), QS)
            bisect = search_task(scenario, SearchSpec(n, m, "bisect", 10), QS)
            k = round((paper.p_min_kpa - paper.p0_kpa) / STEP_KPA)
            if k >= 6:
                long_searches += 1
                assert bisect.runs < paper.runs, (n, m, k)
            else:
                assert bisect.runs <= paper.runs + 1, (n, m, k)
    assert long_searches >= 1  # both cases occur


def test_dask_cluster_gives_the_same_results_as_local_processes():
    distributed = pytest.importorskip("dask.distributed")
    scenario = load_scenario()

    def run(executor):
        seen = []
        specs = study_specs(materials=[2, 4], methods=["A", "D"], protocol="bisect", confirm=3,
                            base_seed=0)
        results = run_study(scenario=scenario, specs=specs, model="quasi-static",
                            executor=executor, progress=lambda k, n, r: seen.append((k, n)))
        assert sorted(seen) == [(k, 4) for k in range(1, 5)]
        return [(r.material, r.method, r.p_min_kpa, r.runs) for r in results]

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        dask_results = run(make_executor(workers=2, scheduler=cluster.scheduler_address))
    with make_executor(workers=2, scheduler=None) as pool:
        local_results = run(pool)
    assert dask_results == local_results
    assert [(n, m) for n, m, _, _ in local_results] == [(2, "A"), (2, "D"), (4, "A"), (4, "D")]


def dexlift(*args):
    return subprocess.run([sys.executable, "-m", "dexlift.cell.cli.main", *args],
                          capture_output=True,
                          text=True, timeout=600)


def test_cli_quasi_static_study(tmp_path):
    out = tmp_path / "results.csv"
    r = dexlift("pressure", "--model", "quasi-static", "--protocol", "bisect", "-o", str(out))
    assert r.returncode == 0, r.stderr
    table = pd.read_csv(out)
    assert len(table) == 16
    for col in ("material", "method", "p_min_kpa", "runs", "quasi_static_kpa",
                "paper_A_over_D_pct", "predicted_A_over_D_pct"):
        assert col in table.columns
    assert (tmp_path / "results.png").read_bytes()[:4] == b"\x89PNG"
    trials = pd.read_csv(tmp_path / "results_trials.csv")
    assert set(trials.columns) >= {"material", "method", "pressure_kpa", "seed", "held"}
    # every search ends with its confirmed pressure: all its trials there held
    assert np.isfinite(table.p_min_kpa).all()
    for (n, m), sub in trials.groupby(["material", "method"]):
        p_min = table[(table.material == n) & (table.method == m)].p_min_kpa.item()
        assert sub[sub.pressure_kpa == p_min].held.all() and len(sub) == table[
            (table.material == n) & (table.method == m)].runs.item()


@pytest.mark.parametrize("args, field", [
    (["--material", "7"], "--material"),
    (["--method", "E"], "--method"),
    (["--protocol", "guess"], "--protocol"),
    (["--scheduler", "tcp://127.0.0.1:9"], "--scheduler"),
    (["--seed", "-1"], "--seed"),
])
def test_cli_bad_input(tmp_path, args, field):
    out = tmp_path / "results.csv"
    r = dexlift("pressure", "--model", "quasi-static", *args, "-o", str(out))
    assert r.returncode == 2 and field in r.stderr and not out.exists()
    assert len(r.stderr.strip().splitlines()) == 1


@pytest.mark.slow
def test_simulated_search_protocols_agree():
    from dexlift.cell.study_trials import MODELS

    scenario = load_scenario(name="study")
    paper = search_task(scenario, SearchSpec(2, "D", "paper", 1), MODELS["planar"])
    bisect = search_task(scenario, SearchSpec(2, "D", "bisect", 1), MODELS["planar"])
    assert paper.p_min_kpa == bisect.p_min_kpa
    print(f"material 2, D: {paper.p_min_kpa} kPa; runs paper {paper.runs}, bisect {bisect.runs}")


def test_a_diverged_trial_stops_the_search_naming_it():
    from dexlift.cell.samples import SimulationDivergedError

    def diverging(scenario, number, method, pressure, seed):
        if pressure > 60:
            raise SimulationDivergedError("non-finite state")
        return False

    # the paper's protocol steps up from P0 by 5 kPa: the first pressure above 60 diverges
    p0 = static_hold_pressure_kpa(material(2))
    first = p0 + STEP_KPA * max(1, math.floor((60 - p0) / STEP_KPA) + 1)
    with pytest.raises(SimulationDivergedError,
                       match=rf"material 2, method D at {first:g} kPa \(seed 0\)"):
        search_task(load_scenario(), SearchSpec(2, "D", "paper", 10),
                    TrialModel(diverging, quasi_static_hold))


def test_planning_error_survives_a_process_pool():
    import pickle

    from dexlift.planning.joint_plan import PlanningError

    err = pickle.loads(pickle.dumps(PlanningError("no plan", {"worst_waypoint": 3})))
    assert str(err) == "no plan" and err.report == {"worst_waypoint": 3}


def test_input_error_survives_a_process_pool():
    """An InputError raised in a worker (a bad setting met while a search builds its plant)
    reaches the parent as itself, so the command prints its one line and exits 2."""
    import pickle

    from dexlift.planning.errors import InputError

    err = pickle.loads(pickle.dumps(InputError("DEXLIFT_AIR_KERNEL", "one of compiled, numpy",
                                               "fortran", detail="an environment variable")))
    assert isinstance(err, InputError) and err.field == "DEXLIFT_AIR_KERNEL"
    assert (err.accepted, err.got, err.detail) == ("one of compiled, numpy", "fortran",
                                                   "an environment variable")
    assert str(err) == ("DEXLIFT_AIR_KERNEL: expected one of compiled, numpy, got 'fortran' "
                        "(an environment variable)")


def test_release_follows_its_law_and_loses_the_strip():
    """The simulated static hold's release: the supply pressure is P until RELEASE_DELAY_S into
    the hold, then P exp(-t / tau) (the column supply_kpa against the law), and the strip,
    held before the release, is lost once the pressure has fallen."""
    import numpy as np

    from dexlift.cell.kernel import RELEASE_DELAY_S
    from dexlift.cell.lift_sim import LiftOptions, simulate_lift
    from dexlift.cell.pneumatic import PneumaticConstants
    from dexlift.cell.scenario import Scenario

    m = material(2)
    path = _nominal_path_for_test(m)
    tau, P = 0.4, 150.0
    r = simulate_lift(material=m, method="D", pressure_kpa=P, path=path,
                      scenario=Scenario().with_simulation(num_links=12, hold_s=3.0),
                      constants=PneumaticConstants(flow_scale=5.0 ** 0.5),
                      options=LiftOptions(release_tau_s=tau))
    df = r.samples
    t = df["t_s"].to_numpy()
    t0 = r.schedule.t_lift_end_s + RELEASE_DELAY_S
    on = t >= r.schedule.t_air_on_s + 0.1
    law = np.where(t > t0, P * np.exp(-(t - t0) / tau), P)
    assert np.allclose(df["supply_kpa"].to_numpy()[on], law[on], rtol=1e-9)
    held = df["held"].to_numpy()
    assert held[(t > r.schedule.t_lift_start_s) & (t < t0)].all()
    assert not held[-1]
    p_lost = df["supply_kpa"].to_numpy()[np.argmax((t >= t0) & ~held)]
    assert 0.0 < p_lost < P


def _nominal_path_for_test(m):
    """T2's first 20 mm of lift: enough to hang the strip's gripped end off the covering."""
    from dexlift.planning.paths import LiftPath, lift_path

    path = lift_path("T2", strip_length_m=m.length_m, k=m.k_covering, thickness_m=m.thickness_m)
    wp = path.waypoints
    wp = wp[wp["z_strip_m"] <= wp["z_strip_m"].iloc[0] + 0.02].reset_index(drop=True)
    return LiftPath(method=path.method, tcp=path.tcp, waypoints=wp, meta=path.meta)


@pytest.mark.slow
def test_simulated_static_hold_is_on_the_grid_and_at_most_the_quasi_static_hold():
    """P0 by simulation is on the 5 kPa grid, at least 5 kPa, and not above the quasi-static
    hold's f N(P) = weight pressure + 5 (the simulated strip holds at less: 25 vs 40 kPa for
    material 2; see the README's results)."""
    from dexlift.cell.study_trials import simulated_static_hold

    p0, runs = simulated_static_hold(load_scenario(name="study"), 2, "D")
    print(f"material 2, D: simulated P0 {p0:g} kPa ({runs} runs); quasi-static "
          f"{static_hold_pressure_kpa(material(2)):g} kPa")
    assert p0 % STEP_KPA == 0 and STEP_KPA <= p0 <= static_hold_pressure_kpa(material(2)) + STEP_KPA
    assert runs >= 1


def test_protocols_agree_when_trials_differ():
    """Monotone trials with seed-dependent thresholds (an oracle: the answer is the grid pressure
    at or above the largest threshold of trials 0-10): both protocols find it, bisect with the
    exact run count its batched confirmations give, in fewer simulations (single runs and
    batches) than the paper protocol's runs, and the paper protocol ran all 11 trials at the
    answer."""
    thresholds = {seed: 52.0 + 7.0 * ((seed * 37) % 11) / 10.0 * 4 for seed in range(11)}

    def trial(scenario, number, method, pressure, seed):
        return pressure >= thresholds[seed]

    def hold(scenario, number, method):
        return 40.0, 0

    simulations = []

    def batch(scenario, number, method, pressure, seeds):
        simulations.append(len(seeds))  # one simulation of len(seeds) lifts in one plant
        return [(trial(scenario, number, method, pressure, s), "") for s in seeds]

    def single(scenario, number, method, pressure, seed):
        simulations.append(1)
        return trial(scenario, number, method, pressure, seed)

    scenario = load_scenario()
    paper = search_task(scenario, SearchSpec(2, "D", "paper", 10), TrialModel(trial, hold))
    bisect = search_task(scenario, SearchSpec(2, "D", "bisect", 10),
                         TrialModel(single, hold, batch))
    expected = 40.0 + STEP_KPA * math.ceil((max(thresholds.values()) - 40.0) / STEP_KPA)
    assert paper.p_min_kpa == bisect.p_min_kpa == expected
    assert sum(p == expected for p, _, _, _ in paper.trials) == 11
    # bisect's confirmations: all ten at trial 0's grid threshold k0, then those still failing
    # together, one 5 kPa step at a time: trial i runs at k0 ... max(k_i, k0)
    k_of = {s: math.ceil((t - 40.0) / STEP_KPA - 1e-9) for s, t in thresholds.items()}
    confirmation_runs = sum(max(k_of[s], k_of[0]) - k_of[0] + 1 for s in range(1, 11))
    trial0_runs = sum(seed == 0 for _, seed, _, _ in bisect.trials)
    assert bisect.runs == trial0_runs + confirmation_runs
    # in fewer simulations than the paper's runs (a batch is one simulation, a single run one)
    assert sum(simulations) == bisect.runs
    assert len(simulations) < paper.runs
    # the failing confirmations one after another: the same answer in fewer runs, none batched
    simulations.clear()
    sequential = search_task(scenario, SearchSpec(2, "D", "bisect", 10, reruns="sequential"),
                             TrialModel(single, hold, batch))
    assert sequential.p_min_kpa == expected
    assert sequential.runs < bisect.runs
    assert simulations.count(1) == sequential.runs - 10  # one batch: the first ten together
    with pytest.raises(ValueError, match="reruns"):
        search_task(scenario, SearchSpec(2, "D", "bisect", 10, reruns="parallel"),
                    TrialModel(single, hold, batch))
    print(f"answer {expected:g} kPa; runs paper {paper.runs}, bisect {bisect.runs} in "
          f"{len(simulations)} simulations")


def test_cli_on_a_dask_cluster(tmp_path):
    """The command line end to end on a LocalCluster (its executor has no cancel_futures)."""
    distributed = pytest.importorskip("dask.distributed")
    out = tmp_path / "results.csv"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        r = dexlift("pressure", "--model", "quasi-static", "--material", "2", "--method", "all",
                    "--scheduler", cluster.scheduler_address, "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert len(pd.read_csv(out)) == 4


def test_bisect_reaches_the_top_of_the_range():
    """A strip that only holds at 590 kPa (P0 = 15: the grid 15 + 5 k) is found by both
    protocols; with P0 at the top no trial above 600 kPa is run."""

    def trial(scenario, number, method, pressure, seed):
        assert pressure <= 600.0
        return pressure >= 590.0

    def hold_at(p0):
        return lambda scenario, number, method: (p0, 0)

    scenario = load_scenario()
    for protocol in ("paper", "bisect"):
        r = search_task(scenario, SearchSpec(2, "D", protocol, 2), TrialModel(trial, hold_at(15.0)))
        assert r.p_min_kpa == 590.0, protocol
        top = search_task(scenario, SearchSpec(2, "D", protocol, 2),
                          TrialModel(trial, hold_at(600.0)))
        assert top.p_min_kpa == math.inf and top.runs == 0, protocol


def test_batched_trials_match_single_runs():
    """Two trials side by side in one plant (cell.lift_batch) against the same trials run
    alone (cell.lift_sim): the same outcomes, and the free end's path agrees to 1 um through the
    grasp and the lift's first seconds and to 0.5 mm over the whole lift. SAP solves the batch
    as one problem: agreement to its tolerance, not bits, and a stick-slip micro-slide of the
    lying part can flip at that tolerance: with the planner's time law, seed 4 alone slides
    0.16 mm more, once, 8.1 s in (under the old planar time law the paths agreed to 0.1 mm).
    Both sample the plant's output ports (the grip's ties read the last step's contact
    results), so that the comparison is of the batching alone."""
    from dexlift.cell.lift_batch import simulate_lift_batch
    from dexlift.cell.lift_sim import simulate_lift
    from dexlift.cell.study_trials import nominal_path, placement_noise

    scenario = load_scenario(name="study").with_simulation(
        num_links=12, hold_s=0.5, grasp_s=0.8)
    m = material(2)
    seeds = [3, 4]
    paths = [nominal_path(scenario, 2, "D", placement_noise(scenario, s)[0]) for s in seeds]
    common = dict(material=m, method="D", pressure_kpa=105.0, scenario=scenario)
    batch = simulate_lift_batch(seeds=seeds, paths=paths, **common)
    for seed, path, b in zip(seeds, paths, batch, strict=True):
        single = simulate_lift(seed=seed, path=path, **common)
        assert b.held == single.summary["held"] is True
        x = single.samples["free_end_x_m"].to_numpy()
        t = single.samples["t_s"].to_numpy()
        assert len(t) == len(b.t_s) and np.allclose(t, b.t_s)
        d = np.abs(x - b.free_end_x_m)
        assert np.max(d[t < 4.0]) < 1e-6
        assert np.max(d) < 5e-4
        assert np.ptp(x) > 5e-3  # the free end did slide: the comparison has something to see


@pytest.mark.parametrize("p0", [40.0, 95.0])
def test_bisect_with_p0_from_trial_zero_gives_the_paper_answer(p0):
    """Monotone oracle trials (seed-dependent thresholds 52-80 kPa) whose trial 0 reports P0 on
    its first success, as ``planar_trial_p0`` does: bisect (trial 0 on the whole grid, P0 from
    that run) gives the paper protocol's answer (P0 found first, grid above P0), also when P0
    + 5 is above every threshold."""
    thresholds = {seed: 52.0 + 7.0 * ((seed * 37) % 11) / 10.0 * 4 for seed in range(11)}

    def trial(scenario, number, method, pressure, seed):
        return pressure >= thresholds[seed]

    def trial_p0(scenario, number, method, pressure, seed):
        held = trial(scenario, number, method, pressure, seed)
        return held, "" if held else "grasp", p0 if held else None

    def hold(scenario, number, method):
        return p0, 0

    scenario = load_scenario()
    paper = search_task(scenario, SearchSpec(2, "D", "paper", 10), TrialModel(trial, hold))
    bisect = search_task(scenario, SearchSpec(2, "D", "bisect", 10),
                         TrialModel(trial, hold, None, trial_p0))
    expected = p0 + STEP_KPA * max(1, math.ceil((max(thresholds.values()) - p0) / STEP_KPA))
    assert paper.p_min_kpa == bisect.p_min_kpa == expected
    assert bisect.p0_kpa == p0 and bisect.p0_runs == 0
    trial0_runs = sum(seed == 0 for _, seed, _, _ in bisect.trials)
    if p0 < min(thresholds.values()):
        # trial 0 on the whole grid (5, 10, ... kPa), then the confirmations from its threshold
        # k0, those failing together 5 kPa at a time: trial i runs at k0 ... max(k_i, k0)
        k_of = {s: math.ceil(t / STEP_KPA - 1e-9) for s, t in thresholds.items()}
        k0 = k_of[0]
        assert bisect.runs == trial0_runs + sum(max(k_of[s], k0) - k0 + 1 for s in range(1, 11))
    else:
        # P0 + 5 is above every threshold: the confirmations all succeed at once there
        assert bisect.runs == trial0_runs + 10


def test_trial_measuring_p0_judges_the_trial_as_the_plain_trial():
    """``planar_trial_p0`` runs the trial and then releases the pressure: its outcome is the
    plain trial's (judged at the end of the hold, before the release), and its P0 lies on the
    grid, at most the trial's pressure, within one 5 kPa step of the separate static-hold
    run's."""
    from dexlift.cell.study_trials import planar_trial, planar_trial_p0, simulated_static_hold

    sc = load_scenario(name="study").with_simulation(num_links=12, hold_s=0.5)
    held, lost_in, p0 = planar_trial_p0(sc, 2, "D", 110.0, 0)
    assert (held, lost_in) == planar_trial(sc, 2, "D", 110.0, 0) == (True, "")
    assert p0 is not None and p0 % STEP_KPA == 0 and STEP_KPA <= p0 <= 110.0
    p0_separate, _ = simulated_static_hold(sc, 2, "D")
    print(f"material 2, D, 12 links: P0 {p0:g} kPa on the trial's run, {p0_separate:g} separate")
    assert abs(p0 - p0_separate) <= STEP_KPA
    # a trial that loses the strip in the grasp measures nothing
    assert planar_trial_p0(sc, 2, "D", 20.0, 0) == (False, "grasp", None)


def test_bisect_with_p0_at_the_top_of_the_range_finds_nothing():
    """A trial-0 P0 at or above 600 kPa leaves no grid pressure above P0 within the range: no
    answer (inf), as the paper protocol gives with that P0."""
    def trial(scenario, number, method, pressure, seed):
        return pressure >= 50.0

    def trial_p0(scenario, number, method, pressure, seed):
        held = trial(scenario, number, method, pressure, seed)
        return held, "" if held else "grasp", 600.0 if held else None

    def hold(scenario, number, method):
        return 600.0, 0

    scenario = load_scenario()
    paper = search_task(scenario, SearchSpec(2, "D", "paper", 10), TrialModel(trial, hold))
    bisect = search_task(scenario, SearchSpec(2, "D", "bisect", 10),
                         TrialModel(trial, hold, None, trial_p0))
    assert paper.p_min_kpa == bisect.p_min_kpa == math.inf


def test_batch_runs_the_whole_schedule_when_asked():
    """Every copy lost in the grasp (20 kPa): the default batch stops at the drop check, with
    ``stop_when_dropped=False`` it runs to the schedule's end; both return the judge's table and
    schedule, and the table's verdicts are the outcome's (lost: no sample held after the lift
    began)."""
    from dexlift.cell.lift_batch import simulate_lift_batch
    from dexlift.cell.study_trials import nominal_path, placement_noise

    scenario = load_scenario(name="study").with_simulation(num_links=12, hold_s=0.5,
                                                           grasp_s=0.8)
    seeds = [1, 2]
    paths = [nominal_path(scenario, 2, "D", placement_noise(scenario, s)[0]) for s in seeds]
    common = dict(material=material(2), method="D", pressure_kpa=20.0, scenario=scenario,
                  seeds=seeds, paths=paths)
    short = simulate_lift_batch(**common)
    whole = simulate_lift_batch(stop_when_dropped=False, **common)
    for s, w in zip(short, whole, strict=True):
        assert not s.held and not w.held and w.lost_in == s.lost_in == "grasp"
        assert w.schedule is not None and w.samples is not None and s.samples is not None
        t_end = w.schedule.t_end_s
        assert w.samples["t_s"].iloc[-1] == pytest.approx(t_end, abs=0.05)
        assert s.samples["t_s"].iloc[-1] < w.schedule.t_lift_start_s + 1.0 < t_end
        after = w.samples["t_s"] >= w.schedule.t_lift_start_s
        assert not w.samples["held"][after].any()


def test_placement_noise_scales_with_the_scenario():
    """The trials' placement noise is the scenario's: the same draws scaled by its standard
    deviations (half the noise, half of every shift; none at 0), and out-of-range values are
    refused by the scenario's check."""
    import dataclasses

    from dexlift.cell.scenario import validate
    from dexlift.cell.study_trials import placement_noise
    from dexlift.planning.errors import InputError

    sc = load_scenario(name="study")
    half = dataclasses.replace(sc, simulation=dataclasses.replace(
        sc.simulation, placement_noise_m=0.5 * sc.simulation.placement_noise_m,
        placement_noise_yaw_deg=0.5 * sc.simulation.placement_noise_yaw_deg))
    none = dataclasses.replace(sc, simulation=dataclasses.replace(
        sc.simulation, placement_noise_m=0.0, placement_noise_yaw_deg=0.0))
    for seed in range(11):
        full = np.array(placement_noise(sc, seed))
        assert np.allclose(placement_noise(half, seed), 0.5 * full, rtol=1e-12, atol=0.0)
        assert placement_noise(none, seed) == (0.0, 0.0, 0.0)
    assert abs(placement_noise(sc, 8)[0]) > 1.5 * sc.simulation.placement_noise_m  # seed 8: far
    bad = dataclasses.replace(sc, simulation=dataclasses.replace(sc.simulation,
                                                                 placement_noise_m=-0.001))
    with pytest.raises(InputError, match="placement_noise_m"):
        validate(bad)


def test_a_lost_copy_is_parked_with_the_verdict_it_would_get():
    """Material 2, method A at 120 kPa, four copies (12 links): three lose the strip in the
    lift, one holds. With the lost strips parked (the default) every copy's verdict (held,
    grasped, t_drop_s, lost_in) is the one it gets when every strip runs to the end; the first
    parked copy's samples before its parking are those of the unparked run (until then the two
    runs are the same computation); the parking comes after the drop, within one drop check,
    and every sample from it on is masked (NaN, not held)."""
    from dexlift.cell.kernel import CHECK_PERIOD_S
    from dexlift.cell.lift_batch import simulate_lift_batch
    from dexlift.cell.study_trials import nominal_path, placement_noise

    scenario = load_scenario(name="study").with_simulation(num_links=12, hold_s=0.5,
                                                           grasp_s=0.8)
    seeds = [1, 2, 3, 4]
    paths = [nominal_path(scenario, 2, "A", placement_noise(scenario, s)[0]) for s in seeds]
    common = dict(material=material(2), method="A", pressure_kpa=120.0, scenario=scenario,
                  seeds=seeds, paths=paths)
    parked = simulate_lift_batch(**common)
    kept = simulate_lift_batch(park_lost=False, **common)
    assert sum(p.t_parked_s is not None for p in parked) == 3
    assert any(p.held for p in parked)  # the batch ran on after the parkings
    first = min(p.t_parked_s for p in parked if p.t_parked_s is not None)
    for p, k in zip(parked, kept, strict=True):
        assert (p.held, p.grasped, p.lost_in) == (k.held, k.grasped, k.lost_in)
        assert k.t_parked_s is None and p.samples is not None and k.samples is not None
        before = p.samples["t_s"] < first - 1e-9
        numeric = [c for c in p.samples.columns if c not in ("t_s", "stage")]
        assert p.samples.loc[before, numeric].equals(k.samples.loc[before, numeric])
        if p.t_parked_s is None:
            continue
        assert p.t_drop_s == k.t_drop_s
        assert p.t_drop_s < p.t_parked_s <= p.t_drop_s + CHECK_PERIOD_S + 0.03
        at = p.samples["t_s"] >= p.t_parked_s - 1e-9
        floats = [c for c in numeric if c != "held"]
        assert at.any() and p.samples.loc[at, floats].isna().all().all()
        assert not p.samples.loc[at, "held"].any()
        assert p.samples.loc[~at, floats].notna().all().all()


def test_batch_chunks_split_evenly_in_order():
    """More than MAX_BATCH_COPIES confirmations are split into the fewest plants, in order, their
    sizes at most one apart; none left out or repeated."""
    from dexlift.cell.study_trials import MAX_BATCH_COPIES

    assert batch_chunks([]) == []
    assert batch_chunks([7]) == [[7]]
    assert [len(c) for c in batch_chunks(list(range(10)))] == [5, 5]
    assert [len(c) for c in batch_chunks(list(range(11)))] == [4, 4, 3]
    for n in range(1, 24):
        seeds = list(range(100, 100 + n))
        chunks = batch_chunks(seeds)
        assert [s for c in chunks for s in c] == seeds
        assert len(chunks) == -(-n // MAX_BATCH_COPIES)
        assert max(map(len, chunks)) <= MAX_BATCH_COPIES
        assert max(map(len, chunks)) - min(map(len, chunks)) <= 1
    with pytest.raises(ValueError, match="max_copies"):
        batch_chunks([1, 2], max_copies=0)
