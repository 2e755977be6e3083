"""The minimum-pressure protocols and executors (Fig. 11 study).

The protocols are checked with the quasi-static trial model (deterministic, milliseconds),
whose minimum pressure is known independently (``cell.quasi_static.minimum_pressure_kpa``);
the simulated search runs in the slow suite.
"""

import math
import subprocess
import sys

import pandas as pd
import pytest

from cell.pressure_study import (
    STEP_KPA,
    make_executor,
    quasi_static_trial,
    search_task,
    static_hold_pressure_kpa,
)
from cell.quasi_static import minimum_pressure_kpa
from cell.scenario import load_scenario
from planning.materials import material


def _grid_answer(number: int, method: str) -> float:
    """The least pressure on the protocol's grid P0 + 5 k (k >= 1) at or above the estimate."""
    p0 = static_hold_pressure_kpa(number)
    k = max(1, math.ceil((minimum_pressure_kpa(material(number), method) - p0) / STEP_KPA - 1e-9))
    return p0 + STEP_KPA * k


@pytest.mark.parametrize("number", [1, 2, 3, 4])
@pytest.mark.parametrize("method", ["A", "D"])
def test_protocols_agree_with_the_oracle(number, method):
    scenario = load_scenario()
    paper = search_task(scenario, number, method, "paper", 10, 20, 0, quasi_static_trial)
    bisect = search_task(scenario, number, method, "bisect", 10, 20, 0, quasi_static_trial)
    assert paper.p_min_kpa == bisect.p_min_kpa == _grid_answer(number, method)
    # The paper protocol: one run per failing 5 kPa step, then 11 at the answer.
    k = round((paper.p_min_kpa - paper.p0_kpa) / STEP_KPA)
    assert paper.runs == (k - 1) + 11
    # Bisection: about 2 log2(k) probes of trial 0, then the 10 confirmations.
    assert bisect.runs <= 2 * math.ceil(math.log2(k)) + 1 + 10
    assert all(held for p, _, held, _ in paper.trials if p == paper.p_min_kpa)


def test_bisect_needs_fewer_runs_over_the_study():
    scenario = load_scenario()
    runs = {protocol: sum(search_task(scenario, n, m, protocol, 10, 20, 0, quasi_static_trial).runs
                          for n in (1, 2, 3, 4) for m in "ABCD")
            for protocol in ("paper", "bisect")}
    assert runs["bisect"] < runs["paper"]


def test_dask_cluster_gives_the_same_results_as_local_processes():
    distributed = pytest.importorskip("dask.distributed")
    scenario = load_scenario()
    tasks = [(n, m) for n in (2, 4) for m in ("A", "D")]

    def run(executor):
        jobs = [executor.submit(search_task, scenario, n, m, "bisect", 3, 20, 0,
                                quasi_static_trial) for n, m in tasks]
        return [(j.result().p_min_kpa, j.result().runs) for j in jobs]

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        dask_results = run(make_executor(workers=2, scheduler=cluster.scheduler_address))
    with make_executor(workers=2, scheduler=None) as pool:
        local_results = run(pool)
    assert dask_results == local_results


def dexlift(*args):
    return subprocess.run([sys.executable, "-m", "cell.cli.main", *args], capture_output=True,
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


@pytest.mark.parametrize("args, field", [
    (["--material", "7"], "--material"),
    (["--method", "E"], "--method"),
    (["--protocol", "guess"], "--protocol"),
    (["--scheduler", "tcp://127.0.0.1:9"], "--scheduler"),
])
def test_cli_bad_input(tmp_path, args, field):
    out = tmp_path / "results.csv"
    r = dexlift("pressure", "--model", "quasi-static", *args, "-o", str(out))
    assert r.returncode == 2 and field in r.stderr and not out.exists()
    assert len(r.stderr.strip().splitlines()) == 1


@pytest.mark.slow
def test_simulated_search_protocols_agree():
    scenario = load_scenario()
    paper = search_task(scenario, 2, "D", "paper", 1, 20, 0)
    bisect = search_task(scenario, 2, "D", "bisect", 1, 20, 0)
    assert paper.p_min_kpa == bisect.p_min_kpa
    print(f"material 2, D: {paper.p_min_kpa} kPa; runs paper {paper.runs}, bisect {bisect.runs}")


def test_a_diverged_trial_stops_the_search_naming_it():
    from cell.lift_sim import SimulationDivergedError

    def diverging(scenario, number, method, pressure, seed, links):
        if pressure > 60:
            raise SimulationDivergedError("non-finite state")
        return False

    with pytest.raises(SimulationDivergedError, match=r"material 2, method D at 65 kPa \(seed 0\)"):
        search_task(load_scenario(), 2, "D", "paper", 10, 20, 0, diverging)


def test_planning_error_survives_a_process_pool():
    import pickle

    from planning.joint_plan import PlanningError

    err = pickle.loads(pickle.dumps(PlanningError("no plan", {"worst_waypoint": 3})))
    assert str(err) == "no plan" and err.report == {"worst_waypoint": 3}
