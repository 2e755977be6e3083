"""Physics validation of the lift simulation against the catenary model (planning.catenary).

Default suite: a 20-link strip, short or fast lifts (each test a few to ~15 s of wall time).
The 50-link, 0.05 m/s versions are marked slow. Targets (from the brief, not loosened):
(a) vertical lift: free-end slip = L1 - l1 within 15 % at z1 = 0.1 and 0.25 m;
(b) along T2: free end moves < 3 mm, strip angle at A within 5 deg of alpha_t;
(c) static hold at 90 deg: the (payload-compensated, unquantised) reading = the hanging
    strip's weight within 5 % (the model applies no net air force to the gripper itself);
(d) too low a pressure drops the strip; (e) same seed, same rows.

The air law used here is fixed (flow scale HOLD_FLOW_SCALE at HOLD_PRESSURE_KPA, the local-gap
law: rim-opening weight 0), far above any calibration, so that (a)-(c) test the mechanics, not
the force law's margin.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from dexlift.cell.lift_sim import LiftOptions, simulate_lift
from dexlift.cell.pneumatic import PneumaticConstants
from dexlift.cell.scenario import Scenario
from dexlift.cell.strip import combined_friction, friction_split, link_lengths
from dexlift.planning import catenary
from dexlift.planning.geometry import StripPlacement
from dexlift.planning.materials import material
from dexlift.planning.paths import GripperGeometry, LiftPath, catenary_length, lift_path

HOLD_FLOW_SCALE = 5.0 ** 0.5
HOLD_PRESSURE_KPA = 185.0
N_FAST = 20
STRONG = PneumaticConstants(flow_scale=HOLD_FLOW_SCALE, rim_opening_weight=0.0)


def planar(*, speed: float | None = None, **simulation) -> Scenario:
    """The default scenario with these simulation settings (and TCP speed, m/s)."""
    sc = Scenario().with_simulation(**simulation)
    return sc if speed is None else sc.with_planning(max_tcp_speed_m_per_s=speed)


def _vertical_path(L: float, k: float, z_start: float, z_end: float) -> LiftPath:
    """Shifted TCP (A) straight up at x = L, oriented at the catenary's alpha_t(z1)."""
    z = np.arange(z_start, z_end + 1e-9, 1e-3)
    alpha = catenary.solve(z, length_m=L, k=k).alpha_rad
    n_al = 10
    seg = ["align"] * n_al + ["lift"] * len(z)
    wp = pd.DataFrame({
        "segment": seg,
        "z_strip_m": np.concatenate([np.full(n_al, z[0]), z]),
        "x_strip_m": np.full(n_al + len(z), L),
        "alpha_deg": np.rad2deg(np.concatenate([np.linspace(0, alpha[0], n_al + 1)[:-1],
                                                alpha])),
    })
    return LiftPath(method="T2", tcp="shifted", waypoints=wp)


def test_friction_split_gives_pair_values() -> None:
    for n in (1, 2, 3, 4):
        m = material(n)
        fs = friction_split(k_covering=m.k_covering, f_gripper=m.f_gripper)
        assert combined_friction(fs.mu_strip, fs.mu_covering) == pytest.approx(m.k_covering)
        assert combined_friction(fs.mu_strip, fs.mu_gripper) == pytest.approx(m.f_gripper)


def test_link_lengths_resolve_gripped_end() -> None:
    ell = link_lengths(0.5, 20)
    assert ell.sum() == pytest.approx(0.5)
    assert np.all(ell[-10:] <= 0.01 + 1e-12)
    assert np.allclose(link_lengths(0.5, 50), 0.01)


def _z1_of(df: pd.DataFrame, placement: StripPlacement) -> np.ndarray:
    return df["z_m"].to_numpy() - placement.z_m


@pytest.mark.parametrize("num_links,speed", [(N_FAST, 0.1)])
def test_vertical_lift_slip_matches_catenary(num_links: int, speed: float) -> None:
    _vertical_slip_check(num_links, speed)


@pytest.mark.slow
def test_vertical_lift_slip_matches_catenary_fine() -> None:
    _vertical_slip_check(50, 0.05)


def _vertical_slip_check(num_links: int, speed: float) -> None:
    m = material(4)
    placement = StripPlacement()
    L = catenary_length(m.length_m, GripperGeometry())
    z0 = m.thickness_m + 5e-3
    path = _vertical_path(L, m.k_covering, z0, 0.26)
    r = simulate_lift(material=m, method="D", pressure_kpa=HOLD_PRESSURE_KPA, path=path,
                      scenario=planar(num_links=num_links, hold_s=0.2, speed=speed),
                      constants=STRONG)
    assert r.summary["held"], r.summary
    df = r.samples
    x0 = df["free_end_x_m"].iloc[0]
    z1 = _z1_of(df, placement)
    for target in (0.1, 0.25):
        k = int(np.argmin(np.abs(z1 - target)))
        slip = df["free_end_x_m"].iloc[k] - x0
        expected = float(catenary.solve(target, length_m=L, k=m.k_covering).slip_m[0])
        print(f"z1={target}: slip {slip * 1e3:.1f} mm, catenary L1-l1 {expected * 1e3:.1f} mm")
        assert slip == pytest.approx(expected, rel=0.15)


def test_t2_keeps_lying_part_and_angle() -> None:
    """Along T2 at the default TCP speed (0.05 m/s), planar carrier, default 2 ms step: the free
    end moves 1.5 mm (1.76, 1.94, 1.96 mm at 1, 0.5, 0.25 ms: converged below 3 mm)."""
    _t2_check(speed=None, time_step_s=None)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="at twice the default TCP speed (0.1 m/s) T2's lying "
                   "part slides: 5.3 mm at a 0.5 ms step (3.5 mm at 1 ms; 0.96 mm at 2 ms, where "
                   "the solver's dissipation hides it); the no-slide property is quasi-static")
def test_t2_keeps_lying_part_at_twice_the_speed() -> None:
    _t2_check(speed=0.1, time_step_s=0.5e-3)


def _t2_check(*, speed: float | None, time_step_s: float | None) -> None:
    m = material(2)
    sc = planar(num_links=N_FAST, hold_s=0.3, speed=speed)
    if time_step_s is not None:
        sc = sc.with_plant_config(time_step=time_step_s)
    r = simulate_lift(material=m, method="D", pressure_kpa=105.0, scenario=sc, constants=STRONG)
    assert r.summary["held"], r.summary
    slip = r.summary["max_slip_m"]
    print(f"T2 free-end motion {slip * 1e3:.2f} mm")
    # strip angle at A (first link past the face edge) against alpha_t at 1/4 ... 3/4 of the lift
    df = r.samples
    lift = df[df["stage"] == "lift"]
    L = catenary_length(m.length_m, GripperGeometry())
    worst = 0.0
    for frac in (0.25, 0.5, 0.75):
        row = lift.iloc[int(frac * (len(lift) - 1))]
        z1 = row["z_m"] - StripPlacement().z_m
        alpha_t = np.rad2deg(float(catenary.solve(min(z1, L), length_m=L,
                                                  k=m.k_covering).alpha_rad[0]))
        err = row["alpha_A_deg"] - alpha_t
        print(f"z1={z1:.3f}: strip angle at A {row['alpha_A_deg']:.1f} deg, "
              f"alpha_t {alpha_t:.1f} deg")
        worst = max(worst, abs(err))
    assert worst < 5.0
    assert slip < 3e-3


def test_hold_reads_hanging_weight() -> None:
    """The Nano17's hold reading is the hanging strip's weight, and so is the grid's
    tangential (friction) force on the strip logged by ``cell.grip_log``: the face is
    vertical, the strip hangs along it."""
    m = material(3)
    base = lift_path("T2", strip_length_m=m.length_m, k=m.k_covering, thickness_m=m.thickness_m)
    wp = base.waypoints[["segment", "z_strip_m", "x_strip_m", "alpha_deg"]]
    top = wp.iloc[-1]
    extra = pd.DataFrame({"segment": "raise", "z_strip_m": top["z_strip_m"] +
                          np.arange(1, 31) * 1e-3, "x_strip_m": top["x_strip_m"],
                          "alpha_deg": top["alpha_deg"]})
    path = LiftPath(method="T2", tcp="shifted", waypoints=pd.concat([wp, extra]))
    r = simulate_lift(material=m, method="D", pressure_kpa=HOLD_PRESSURE_KPA, path=path,
                      scenario=planar(num_links=N_FAST, hold_s=1.5, speed=0.2,
                                      compensate_payload=True), constants=STRONG,
                      options=LiftOptions(log_grip=True))
    assert r.summary["held"], r.summary
    df = r.samples
    hold = df[(df["stage"] == "hold") & (df["t_s"] > df["t_s"].max() - 1.0)]
    weight = m.areal_mass_kg_per_m2 * m.width_m * m.length_m * 9.81
    F = hold["F_N"].mean()
    print(f"hold reading {F * 1e3:.2f} mN, strip weight {weight * 1e3:.2f} mN")
    assert pytest.approx(weight, rel=0.05) == F
    # the grip log's tangential force (the contacts' friction of the last step plus the tie
    # read at the sample) reads 5-6 % above the weight here, with or without the jet (4.8 %
    # with law 3 sampled at the link centres, 5.6 % now): a known bias of the diagnostic
    # log, not of the plant (the sensor above agrees to 0.2 %)
    assert pytest.approx(weight, rel=0.08) == hold["grip_tangential_N"].mean()
    assert (hold["grip_normal_N"] > 0.0).all()  # the grid pushes back against the suction


def test_low_pressure_drops() -> None:
    m = material(2)
    r = simulate_lift(material=m, method="D", pressure_kpa=10.0,
                      scenario=planar(num_links=N_FAST, hold_s=0.2, speed=0.2),
                      constants=STRONG, options=LiftOptions(stop_when_dropped=True))
    assert not r.summary["held"]


def test_same_seed_same_rows() -> None:
    m = material(1)
    base = lift_path("T1", strip_length_m=m.length_m, k=m.k_covering, thickness_m=m.thickness_m)
    path = LiftPath(method="T1", tcp="classic", waypoints=base.waypoints.iloc[:80])
    kw = dict(material=m, method="A", pressure_kpa=HOLD_PRESSURE_KPA, path=path,
              scenario=planar(num_links=N_FAST, hold_s=0.3, grasp_s=0.3), constants=STRONG)
    a = simulate_lift(seed=7, **kw).samples  # type: ignore[arg-type]
    b = simulate_lift(seed=7, **kw).samples  # type: ignore[arg-type]
    pd.testing.assert_frame_equal(a, b)


def test_t2_in_the_cell_keeps_lying_part_and_angle() -> None:
    """(b) in the cell: the robot follows its verified T2 plan at the default 0.05 m/s."""
    from dexlift.cell.cell_sim import simulate_cell_lift
    from dexlift.cell.scenario import load_scenario

    m = material(2)
    scenario = load_scenario().with_simulation(num_links=N_FAST, hold_s=0.3)
    r = simulate_cell_lift(scenario=scenario, material=m, method="D", pressure_kpa=150.0)
    assert r.summary["held"], r.summary
    assert r.summary["max_slip_m"] < 3e-3, r.summary
    lift = r.samples[r.samples["stage"] == "lift"]
    L = catenary_length(m.length_m, GripperGeometry())
    z_cover = scenario.strip_placement().z_m
    for frac in (0.25, 0.5, 0.75):
        row = lift.iloc[int(frac * (len(lift) - 1))]
        z1 = row["z_m"] - z_cover
        alpha_t = np.rad2deg(float(catenary.solve(min(z1, L), length_m=L,
                                                  k=m.k_covering).alpha_rad[0]))
        assert abs(row["alpha_A_deg"] - alpha_t) < 5.0, (frac, row["alpha_A_deg"], alpha_t)


def test_generalized_air_forces_equal_the_per_link_spatial_forces() -> None:
    """The fast path (J^T F on the generalized-force input) against the reference (one
    ExternallyAppliedSpatialForce per link): the same run, the same samples."""
    m = material(2)
    base = lift_path("T2", strip_length_m=m.length_m, k=m.k_covering, thickness_m=m.thickness_m)
    short = LiftPath(method="T2", tcp="shifted", waypoints=base.waypoints.iloc[:40])
    runs = {}
    for output in ("generalized", "spatial"):
        runs[output] = simulate_lift(
            material=m, method="C", pressure_kpa=150.0, path=short, seed=3,
            scenario=planar(num_links=12, hold_s=0.1, grasp_s=0.3),
            options=LiftOptions(force_output=output)).samples
    a, b = runs["generalized"], runs["spatial"]
    assert len(a) == len(b) > 100
    for col in ("Fx_N", "Fz_N", "Ty_Nm", "free_end_x_m", "z_m"):
        np.testing.assert_allclose(a[col], b[col], atol=1e-6, err_msg=col)


def test_payload_wrenches_are_the_static_reaction_at_every_orientation() -> None:
    """The sensor's payload compensation, for many orientations at once, against the closed
    form: F = m g R_WS^T e_z (the parent holds the payload up), tau = p_SC x F; and the same
    values as the one-orientation function."""
    from scipy.spatial.transform import Rotation

    from dexlift.cell.ft_sensor import payload_wrench, payload_wrenches
    from dexlift.planning.materials import GRAVITY_M_PER_S2

    m, p = 0.12, np.array([0.002, -0.001, 0.031])
    R = Rotation.random(50, random_state=3).as_matrix()
    R[0] = Rotation.from_euler("x", 90.0, degrees=True).as_matrix()
    W = payload_wrenches(m, p, R)
    for k in range(len(R)):
        F = m * GRAVITY_M_PER_S2 * np.linalg.solve(R[k], [0.0, 0.0, 1.0])
        assert np.allclose(W[k, :3], F, atol=1e-12)
        assert np.allclose(W[k, 3:], np.cross(p, F), atol=1e-12)
        assert np.array_equal(W[k], payload_wrench(m, p, R[k]))
    # rotated 90 deg about x, the sensor's y axis points up: the reaction is +m g along y_S
    assert np.allclose(W[0, :3], [0.0, m * GRAVITY_M_PER_S2, 0.0], atol=1e-12)


def test_scenario_fine_link_length_reaches_the_plants_strip() -> None:
    """``simulation.fine_link_m`` sets the gripped end's links in the built plant: the link
    centres, read from the plant's kinematics at rest, lie 5 mm apart over the last 0.10 m and
    40 mm apart over the rest (30 links of a 0.5 m strip), and a value out of range is refused
    naming the field."""
    from pydrake.systems.framework import DiagramBuilder

    from dexlift.cell.carriers import PlanarCarrier
    from dexlift.cell.rig import build_table_rigs, placement_X_WS
    from dexlift.cell.scenario import load_scenario
    from dexlift.planning.errors import InputError

    sc = load_scenario(name="study", text="{simulation: {num_links: 30, fine_link_m: 0.005}}")
    mat = sc.material_of(2)
    assert mat.length_m == pytest.approx(0.5)
    plant, _, (rig,) = build_table_rigs(
        DiagramBuilder(), plant_config=sc.plant_config, material=mat,
        X_WS=placement_X_WS(sc.strip_placement()), num_links=sc.simulation.num_links,
        gripper_name="g2", carriers=[PlanarCarrier(tcp_speed_m_per_s=0.05)], visuals=False,
        fine_link_m=sc.simulation.fine_link_m)
    ctx = plant.CreateDefaultContext()
    p_W = np.array([b.EvalPoseInWorld(ctx).translation() for b in rig.strip.bodies])
    spacing = np.linalg.norm(np.diff(p_W, axis=0), axis=1)
    assert len(rig.strip.bodies) == 30
    assert np.allclose(spacing[-19:], 0.005, atol=1e-9)
    assert np.allclose(spacing[:9], 0.04, atol=1e-9)
    with pytest.raises(InputError, match=r"simulation\.fine_link_m"):
        load_scenario(name="study", text="{simulation: {fine_link_m: 0.05}}")
    # 20 links cannot hold 20 fine links of 5 mm and a coarse part: refused, not capped
    with pytest.raises(InputError, match=r"simulation\.fine_link_m.*num_links 20"):
        load_scenario(name="study", text="{simulation: {fine_link_m: 0.005}}")
    with pytest.raises(InputError, match=r"simulation\.fine_link_m.*num_links 5"):
        load_scenario(name="study", text="{simulation: {num_links: 5, fine_link_m: 0.005}}")
    # the robot cell's strip takes it from the scenario too
    from dexlift.cell.rig import build_cell_rig

    _, cell_rig = build_cell_rig(DiagramBuilder(), scenario=sc, material=mat, num_links=30,
                                 carrier=None)
    ell = cell_rig.strip.lengths_m
    assert np.allclose(ell[-20:], 0.005) and ell.sum() == pytest.approx(0.5)
