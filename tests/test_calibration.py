"""The calibration: two constants, fitted on material 2 alone, stored in one place, keyed by
nothing; ``dexlift calibrate`` re-derives them."""

import dataclasses
import inspect
import json
import subprocess
import sys

import pytest

from dexlift.cell.air_field import AirField
from dexlift.cell.air_laws import CALIBRATION, PneumaticConstants, calibrated_constants
from dexlift.cell.calibration import calibrate
from dexlift.cell.pneumatic import PneumaticGripper

KAPPA, BETA = CALIBRATION.flow_scale, CALIBRATION.rim_opening_weight
CALIBRATED_FIELDS = {"flow_scale", "rim_opening_weight"}


def test_exactly_two_constants_are_calibrated_and_none_is_keyed_by_material_or_method():
    """The constants' comments mark exactly two as CALIBRATED, and the laws never see which
    material or method they act in: the air systems take the material's physical properties
    (porous, thickness through the strip) and the gripper's version (redirect), no name."""
    src = inspect.getsource(PneumaticConstants)
    marked = {line.split(":")[0].strip() for line in src.splitlines() if "# CALIBRATED" in line}
    assert marked == CALIBRATED_FIELDS
    fields = {f.name for f in dataclasses.fields(PneumaticConstants)}
    assert not {f for f in fields if any(w in f for w in ("material", "method", "mat_"))}
    for cls in (AirField, PneumaticGripper):
        params = set(inspect.signature(cls.__init__).parameters)
        assert not params & {"material", "method", "material_number", "trajectory"}, cls
    c = calibrated_constants()
    assert (c.flow_scale, c.rim_opening_weight) == (KAPPA, BETA)
    assert {f for f in fields if getattr(c, f) != getattr(PneumaticConstants(), f)} <= \
        CALIBRATED_FIELDS


def test_calibrate_command_brackets_the_stored_constants(tmp_path):
    """With the stored pair: D lifts material 2 at 105 kPa at the stored flow scale and fails
    3 % below it; A fails at 125 kPa 0.04 above the stored rim-opening weight and lifts at it
    (narrow brackets, one round, the first fit at the stored weight: four lifts). The stored
    constants are where the command finds the thresholds."""
    out = tmp_path / "cal.json"
    r = subprocess.run([sys.executable, "-m", "dexlift.cell.cli.main", "calibrate",
                        "--lo", repr(0.97 * KAPPA), "--hi", repr(KAPPA),
                        "--rel-tol", "0.5", "--beta-lo", repr(BETA),
                        "--beta-hi", f"{BETA + 0.04:.4f}", "--abs-tol", "0.5", "--rounds", "1",
                        "--beta-start", repr(BETA),
                        "-o", str(out)],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    cal = json.loads(out.read_text())
    assert [ok for _, ok in cal["flow_trials"]] == [True, False]
    assert cal["stored"] == {"flow_scale": KAPPA, "rim_opening_weight": BETA}
    assert [ok for _, ok in cal["rim_trials"]] == [False, True]


def test_calibrate_refuses_a_bracket_that_does_not_hold(tmp_path):
    r = subprocess.run([sys.executable, "-m", "dexlift.cell.cli.main", "calibrate",
                        "--lo", "3", "--hi", "2"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "--lo" in r.stderr and len(r.stderr.strip().splitlines()) == 1


@pytest.mark.slow
def test_calibration_reproduces_the_stored_constants():
    """The whole calibration from its default brackets lands on the stored constants."""
    cal = calibrate()
    assert cal.flow_scale == pytest.approx(KAPPA, rel=0.02)
    assert cal.rim_opening_weight == pytest.approx(BETA, abs=0.005)


def test_the_stored_constants_put_the_thresholds_at_the_papers_figures():
    """On the calibration's own seed and placement, with the stored constants, material 2's
    thresholds are the paper's to the 5 kPa grid: D fails at 100 kPa (in the grasp) and lifts
    at 105, A fails at 120 (in the lift) and lifts at 125."""
    from dexlift.cell.calibration import calibration_scenario
    from dexlift.cell.lift_sim import LiftOptions, simulate_lift
    from dexlift.cell.study_trials import outcome

    sc = calibration_scenario()
    got = {}
    for method, p in (("D", 100.0), ("D", 105.0), ("A", 120.0), ("A", 125.0)):
        r = simulate_lift(material=sc.material_of(2), method=method, pressure_kpa=p, scenario=sc,
                          options=LiftOptions(stop_when_dropped=True, visuals=False))
        got[(method, p)] = outcome(r)
    assert got == {("D", 100.0): (False, "grasp"), ("D", 105.0): (True, ""),
                   ("A", 120.0): (False, "lift"), ("A", 125.0): (True, "")}
