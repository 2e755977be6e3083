"""Scenarios on the command line: named scenarios, overrides, bad files, ``dexlift show``."""

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from dexlift.cell.scenario import load_scenario


def dexlift(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "dexlift.cell.cli.main", *args],
                          capture_output=True,
                          text=True, cwd=cwd, timeout=300)


def test_named_scenario_and_override():
    s = load_scenario(name="left_arm", text="{gripper: G1, placement: {x_m: 0.6}}")
    assert s.working_arm == "left" and s.gripper == "G1"
    assert s.placement.x_m == 0.6 and s.placement.y_m == 0.15  # the rest of left_arm stays
    assert s.tool_directives.endswith("tool_left_g1.dmd.yaml")


def test_show_html_with_resolved_scenario(tmp_path):
    out = tmp_path / "cell.html"
    r = dexlift("show", "--scenario-name", "g1", "--html", str(out))
    assert r.returncode == 0, r.stderr
    html = out.read_text()
    assert html.startswith("<!DOCTYPE html>") or "<html" in html[:500]
    assert len(html) > 100_000 and "http://" not in html.split("<body")[0].lower()
    resolved = yaml.safe_load((tmp_path / "cell.html.scenario.yaml").read_text())
    assert resolved["gripper"] == "G1" and resolved["placement"]["yaw_deg"] == -90.0


def test_path_writes_resolved_scenario(tmp_path):
    out = tmp_path / "p.json"
    r = dexlift("path", "--material", "3", "--scenario-name", "angled", "-o", str(out))
    assert r.returncode == 0, r.stderr
    resolved = yaml.safe_load((tmp_path / "p.json.scenario.yaml").read_text())
    assert resolved["placement"]["yaw_deg"] == -70.0


BAD_FILES = [
    ("default:\n  gripper: G2\n  colour: red\n", "colour"),
    ("default:\n  placement: {x_m: near}\n", "placement.x_m"),
    ("default:\n  material: 9\n", "material"),
    ("default:\n  material: 2.5\n", "material"),
    ("default:\n  working_arm: middle\n", "working_arm"),
    ("default:\n  simulation: {num_links: -3}\n", "simulation.num_links"),
    ("default:\n  edge_offset_m: 0.5\n", "edge_offset_m"),
    ("default:\n  edge_offset_m: 0.05\n  strip_length_m: 0.1\n", "edge_offset_m"),
    ("default:\n  bending_rigidity_scale: 0\n", "bending_rigidity_scale"),
    ("default:\n  simulation: {static_friction_ratio: 2.5}\n", "simulation.static_friction_ratio"),
    ("default:\n  simulation: {static_friction_ratio: 0.9}\n", "simulation.static_friction_ratio"),
    ("default:\n  simulation: {breakaway_speed_m_per_s: 0}\n",
     "simulation.breakaway_speed_m_per_s"),
    ("default:\n  bending_rigidity_scale: .nan\n", "bending_rigidity_scale"),
    ("default:\n  gripper: [G1\n", "scenario file"),
    ("other:\n  gripper: G1\n", "--scenario-name"),
    ("- just\n- a list\n", "scenario file"),
]


@pytest.mark.parametrize("text, field", BAD_FILES)
def test_bad_scenario_file(tmp_path, text, field):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    out = tmp_path / "cell.html"
    r = dexlift("show", "--scenario", str(f), "--html", str(out))
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0] and "Traceback" not in r.stderr
    assert not out.exists()


def test_bad_scenario_text(tmp_path):
    out = tmp_path / "p.csv"
    r = dexlift("path", "--material", "1", "--scenario-text", "{placement: {yaw_deg: x}}",
                "-o", str(out))
    assert r.returncode == 2 and "placement.yaw_deg" in r.stderr and not out.exists()


@pytest.mark.parametrize("name", list(yaml.safe_load(
    (Path(__file__).resolve().parents[1] / "models" / "cell" / "scenarios.yaml").read_text())))
def test_every_shipped_scenario_is_feasible(name):
    """Each named scenario the project ships loads, and T1 and T2 of its material (4 in all of
    them) plan and verify in it (a scenario a user starts from must work)."""
    from dexlift.cell.cli.feasibility_cmd import feasibility_materials, feasibility_table

    scenario = load_scenario(name=name)
    table = feasibility_table(scenario, feasibility_materials(scenario, one=True))
    assert table.passed.all(), table[["material", "method", "failure"]].to_string()
