"""The scripted runs start: every script's --help, and the new flags' bad input (one line,
exit 2, before anything runs)."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("name", sorted(p.name for p in SCRIPTS.glob("*.py")))
def test_every_script_has_help(name):
    r = run(str(SCRIPTS / name), "--help")
    assert r.returncode == 0, r.stderr
    assert "usage" in r.stdout.lower()


@pytest.mark.parametrize("script, args, flag", [
    ("static_friction.py", ["--ratios", "0.5"], "--ratios"),
    ("static_friction.py", ["--ratios", "1,x"], "--ratios"),
    ("static_friction.py", ["--materials", "1"], "--materials"),
    ("static_friction.py", ["--simulate", "--breakaway-mm-s", "0.1"], "--breakaway-mm-s"),
    ("static_friction.py", ["--simulate", "--ratios", "2.5"], "--ratios"),
    ("static_friction.py", ["--simulate", "--materials", "7"], "--materials"),
    ("static_friction.py", ["--simulate", "--workers", "0"], "--workers"),
    ("static_friction.py", ["--simulate", "--pressure", "-5"], "--pressure"),
    ("static_friction.py", ["--simulate", "--start", "/nonexistent/results.csv"], "--start"),
    ("sensitivity.py", ["--only", "--static-friction", "2.5", "-o", "/tmp/never.csv"],
     "--static-friction"),
    ("sensitivity.py", ["--only", "--flow-bracket", "4", "2", "-o", "/tmp/never.csv"],
     "--flow-bracket"),
    ("fig15_convergence.py", ["--pressures", "1,2"], "--pressures"),
    ("fig15_convergence.py", ["--pressures", "100,100,100,100", "--steps", "0.001"], "--steps"),
    ("bench_batch.py", ["--sizes", "0"], "--sizes"),
    ("bench_pressure.py", ["--materials", "9"], "--materials"),
    ("bench_pressure.py", ["--methods", "AZ"], "--methods"),
    ("bench_pressure.py", ["--workers", "0"], "--workers"),
    ("judge_rate.py", ["--rate-hz", "70"], "--rate-hz"),
    ("judge_rate.py", ["--rate-hz", "10000"], "--rate-hz"),
    ("judge_rate.py", ["--workers", "0"], "--workers"),
    ("placement_sensitivity.py", ["--workers", "0"], "--workers"),
    ("placement_sensitivity.py", ["--seed", "-1"], "--seed"),
    ("fig15_convergence.py", ["--pressures", "100,100,100,100", "--workers", "0"], "--workers"),
    ("fig15_convergence.py", ["--pressures", "100,100,100,100", "--static-friction", "3"],
     "--static-friction"),
    ("placement_sensitivity.py", ["--dx-mm", "-20"], "--dx-mm"),
    ("placement_sensitivity.py", ["--materials", "0"], "--materials"),
    ("placement_sensitivity.py", ["--methods", "X"], "--methods"),
    ("placement_sensitivity.py", ["--scenario-text", "{simulation: {fine_link_m: 0.5}}"],
     "simulation.fine_link_m"),
    ("judge_rate.py", ["--materials", "5"], "--materials"),
    ("judge_rate.py", ["--methods", "AE"], "--methods"),
    ("judge_rate.py", ["--results", "/nonexistent/results.csv"], "--results"),
    ("flutter_margins.py", ["--materials", "7"], "--materials"),
    ("flutter_margins.py", ["--methods", "AX"], "--methods"),
    ("flutter_margins.py", ["--start", "/nonexistent/results.csv"], "--start"),
    ("step_convergence.py", ["--steps", "0.05"], "--steps"),
    ("step_convergence.py", ["--seeds", "x"], "--seeds"),
    ("step_convergence.py", ["--materials", "6"], "--materials"),
    ("step_convergence.py", ["--start", "-1"], "--start"),
])
def test_bad_flags_one_line_exit_2(script, args, flag):
    r = run(str(SCRIPTS / script), *args)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and flag in lines[0] and "Traceback" not in r.stderr


def _judge_rate():
    return _script("judge_rate")


def test_judge_rate_longest_unsealed_spell_counts_samples_after_the_lift():
    jr = _judge_rate()
    t = np.arange(10) * 0.002
    held = np.array([0, 0, 0, 1, 0, 0, 1, 0, 1, 1], dtype=bool)  # before t = 0.004: ignored
    assert jr.longest_unsealed_s(t, held, t_from_s=0.004, period_s=0.002) == pytest.approx(0.004)
    assert jr.longest_unsealed_s(t, np.ones(10, dtype=bool), t_from_s=0.0, period_s=0.002) == 0.0


def test_judge_rate_slow_judge_misses_a_dip_between_its_samples():
    """A one-sample dip at 500 Hz between two 50 Hz samples loses the strip only for the fast
    judge: the rule's verdict depends on the rate (what the script measures)."""
    import pandas as pd

    from dexlift.cell.judge import lost_stage, summarise
    from dexlift.cell.schedule import TcpSchedule

    jr = _judge_rate()
    sched = TcpSchedule(t_s=np.array([0.0, 3.2]), x_S_m=np.zeros(2), z_S_m=np.zeros(2),
                        alpha_rad=np.zeros(2), tcp="classic", t_air_on_s=0.2,
                        t_lift_start_s=1.2, t_lift_end_s=2.2, t_end_s=3.2)
    t = np.arange(0.0, sched.t_end_s + 1e-9, 0.002)
    held = t >= sched.t_air_on_s + 0.1
    k_dip = int(np.searchsorted(t, sched.t_lift_start_s + 0.5)) + 1  # not a multiple of 20 ms
    assert k_dip % 10
    held[k_dip] = False
    df = pd.DataFrame({"t_s": t, "held": held, "free_end_x_m": np.zeros_like(t)})
    fast = summarise(df, sched)
    assert not fast["held"] and lost_stage(fast, sched) == "lift"
    assert jr.judged_at(df, sched, 10) == (True, "")


def _script(name: str):
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("threshold", [3.0, 5.0, 7.0, 52.0, 100.0, 240.0, 598.0, 600.0, 601.0])
@pytest.mark.parametrize("start", [5.0, 60.0, 300.0, 600.0])
def test_grid_threshold_search_finds_the_grid_threshold(threshold, start):
    """Against a monotone oracle: the least 5 kPa grid pressure at or above the threshold (inf
    above 600 kPa), from any start, each pressure probed at most once."""
    from dexlift.cell.pressure_study import grid_threshold_kpa

    probed: list[float] = []

    def held(p):
        probed.append(p)
        return p >= threshold

    expected = 5.0 * max(1, math.ceil(threshold / 5.0)) if threshold <= 600.0 else math.inf
    assert grid_threshold_kpa(held, start) == expected
    assert len(probed) == len(set(probed))


@pytest.mark.parametrize("start", [math.inf, math.nan, 0.0, -5.0])
def test_grid_threshold_search_refuses_a_start_that_is_no_pressure(start):
    from dexlift.cell.pressure_study import grid_threshold_kpa

    with pytest.raises(ValueError, match="start_kpa"):
        grid_threshold_kpa(lambda p: True, start)
