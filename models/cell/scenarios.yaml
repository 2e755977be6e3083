# Named dexlift scenarios (cell/scenario.py's Scenario schema; every field has a default, so a
# scenario lists only what differs). Pick one with --scenario-name; override with
# --scenario-text '{gripper: G1}'.
default:
  material: 4
  gripper: G2
  working_arm: right
  placement: {x_m: 0.50, y_m: -0.30, yaw_deg: -90.0}

# The classic grid.
g1:
  gripper: G1

# The left arm at the covering's left end (the covering ends at y = 0.20 m, so the strip lies
# along -y from y = 0.15 m; the mirror image of the default, y = +0.30 m, is off the table).
left_arm:
  working_arm: left
  placement: {x_m: 0.50, y_m: 0.15, yaw_deg: -90.0}

# The strip turned 20 deg from the default, its free end 5 cm nearer the robot (at -60 deg,
# further out, T1 has no plan: its 80 mm pre-lift then needs more reach than the arm has).
angled:
  placement: {x_m: 0.45, y_m: -0.30, yaw_deg: -70.0}

# The pressure study's scenario (`dexlift pressure` and `dexlift calibrate` use it by default):
# the default cell with a 20-link strip, the study's speed/accuracy trade-off, and "held" judged
# on the state sampled at 50 Hz (a trial reads no wrench) (docs/pressure-study.md).
study:
  simulation: {num_links: 20, sensor_rate_hz: 50.0}
