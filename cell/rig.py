"""The rig builder: one plant holding K lift set-ups ("rigs"), from the scenario's plant config.

A rig is a table with its covering, the strip lying on it (``cell.strip``), a carrier
(``cell.carriers``), the Nano17 (``models/nano17``) welded to the carrier's flange and the
gripper (``models/gripper/g1.sdf`` or ``g2.sdf``) welded to the sensor's tool face, so the
sensing weld reads what it would on a robot flange. Two builders share every piece of it:

- ``build_table_rigs``: K rigs with planar carriers, ``COPY_SPACING_M`` apart along the world's
  y axis (K = 1 is the planar lift, K > 1 the batch of ``cell.lift_batch``); the copies are out
  of each other's reach (each strip 0.05-0.1 m wide, the tables 0.8 m);
- ``build_cell_rig``: the scenario's cell (``cell.station.build_cell``: robot, Nano17, gripper,
  table from the model directives) with the strip added through its ``add_models`` hook, the
  robot as the carrier: the same models the planner used.

The plant is configured by the scenario's ``plant_config`` (Drake's ``MultibodyPlantConfig``,
as in Drake's hardware_sim). Friction: the covering, the gripper and the Nano17 get the
coefficients that pair with the strip to the material's k and f (``cell.strip.friction_split``,
``apply_strip_friction``).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet, Meshcat, Role, SceneGraph
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import Frame, ModelInstanceIndex, MultibodyConstraintId, RigidBody
from pydrake.systems.framework import DiagramBuilder

from dexlift.cell.carriers import Carrier, CarrierHandles
from dexlift.cell.grip_stiction import add_grip_tie
from dexlift.cell.scenario import Scenario
from dexlift.cell.station import Cell, build_cell, idle_arm_locks
from dexlift.cell.strip import DEFAULT_FINE_LINK_M, Strip, add_strip, set_friction
from dexlift.models import PACKAGE_XML
from dexlift.planning.geometry import COVERING_TOP_Z_M, StripPlacement
from dexlift.planning.materials import Material

COVERING_STIFFNESS_N_PER_M = 1e6
"""Point-contact stiffness of the covering's, the gripper's and the Nano17's geometries (N/m)."""
COPY_SPACING_M = 1.0
"""Distance between neighbouring rigs of a batch along the world's y axis (m)."""
STRIP_NEAR_ROBOT_LINKS = ("link_5_r", "link_6_b", "link_7_t")
"""The working arm's links (suffixes) whose collision geometry keeps its pairs with the strip in
the simulated cell: the forearm and wrist above the gripper, the only robot parts a strip
hanging from the gripper (at most its 0.5 m below the face) can reach."""

_VISUAL_ELEMENT = re.compile(r"<visual\b.*?</visual>", re.DOTALL)


@dataclass(frozen=True)
class Rig:
    """Handles of one lift set-up in a plant."""

    strip: Strip
    carrier: CarrierHandles
    nano17: ModelInstanceIndex
    gripper: ModelInstanceIndex
    gripper_body: RigidBody
    table_body: RigidBody
    """The table, whose collision geometry is the covering the strip lies on."""
    grip_tie: MultibodyConstraintId | None = None
    """The strip's grip tie (``cell.grip_stiction``), or None (no grip stiction)."""

    def tcp_frame(self, plant: MultibodyPlant, tcp: str) -> Frame:
        """The gripper's ``tcp_classic`` or ``tcp_shifted`` frame (after Finalize)."""
        return plant.GetFrameByName(f"tcp_{tcp}", self.gripper)


def placement_X_WS(placement: StripPlacement) -> RigidTransform:
    """The strip frame's pose X_WS of a placement."""
    return RigidTransform(RotationMatrix(placement.R_WS), placement.p_WS)


def apply_strip_friction(plant: MultibodyPlant, scene_graph: SceneGraph, *, strip: Strip,
                         table_body: RigidBody, nano17: ModelInstanceIndex,
                         gripper_body: RigidBody) -> None:
    """The friction partners of the strip: the covering gets ``mu_covering`` (pairs to k), the
    gripper and the Nano17 ``mu_gripper`` (pairs to f); before Finalize."""
    partners = [(table_body, strip.friction.mu_covering),
                (gripper_body, strip.friction.mu_gripper)] + [
        (plant.GetBodyByName(name, nano17), strip.friction.mu_gripper)
        for name in ("nano17_mount", "nano17_tool")]
    for body, mu in partners:
        set_friction(plant, scene_graph, body, mu,
                     point_stiffness_N_per_m=COVERING_STIFFNESS_N_PER_M)


def _add_model(parser: Parser, url: str, visuals: bool) -> ModelInstanceIndex:
    """One model from a package URL; ``visuals=False`` leaves out its <visual> elements
    (SceneGraph updates every geometry's pose at every step; a plant nobody looks at needs
    none)."""
    if visuals:
        (instance,) = parser.AddModelsFromUrl(url)
    else:
        path = Path(parser.package_map().GetPath("dexlift")) / url.removeprefix(
            "package://dexlift/")
        text = _VISUAL_ELEMENT.sub("", path.read_text())
        (instance,) = parser.AddModelsFromString(text, "sdf")
    return instance


def add_table(plant: MultibodyPlant, parser: Parser, *, X_WS: RigidTransform, length_m: float,
              visuals: bool = True) -> RigidBody:
    """The table welded centred under a strip of ``length_m`` lying at X_WS, its covering's
    top at X_WS's height (before Finalize); returns its body (the covering's geometry)."""
    table = _add_model(parser, "package://dexlift/table/table.sdf", visuals)
    p_W_mid = X_WS.multiply([0.5 * length_m, 0.0, 0.0])
    X_W_table = RigidTransform([p_W_mid[0], p_W_mid[1], X_WS.translation()[2] - COVERING_TOP_Z_M])
    table_body = plant.GetBodyByName("table", table)
    plant.WeldFrames(plant.world_frame(), table_body.body_frame(), X_W_table)
    return table_body


def add_table_rig(plant: MultibodyPlant, scene_graph: SceneGraph, parser: Parser, *,
                  material: Material, X_WS: RigidTransform, num_links: int, gripper_name: str,
                  carrier: Carrier, strip_name: str = "strip", visuals: bool = True,
                  grip_stiction: bool = True, fine_link_m: float = DEFAULT_FINE_LINK_M) -> Rig:
    """Adds one rig (module docstring) with its table centred under the strip and the
    covering's top at X_WS's height (before Finalize). Several share a plant when the parser
    renames repeated models and each strip and carrier has its own name. ``grip_stiction``
    adds the strip's grip tie (``cell.grip_stiction``); ``fine_link_m``: the strip's links over
    its gripped end (m, ``cell.strip.link_lengths``)."""
    table_body = add_table(plant, parser, X_WS=X_WS, length_m=material.length_m,
                           visuals=visuals)
    strip = add_strip(plant, scene_graph, material=material, X_WS=X_WS, num_links=num_links,
                      fine_link_m=fine_link_m, name=strip_name, visual=visuals)
    handles = carrier.add_to_plant(plant, X_WS)
    nano = _add_model(parser, "package://dexlift/nano17/nano17.sdf", visuals)
    plant.WeldFrames(handles.flange, plant.GetFrameByName("nano17_mount", nano))
    grip = _add_model(parser, f"package://dexlift/gripper/{gripper_name}.sdf", visuals)
    plant.WeldFrames(plant.GetFrameByName("nano17_tool_face", nano),
                     plant.GetFrameByName("gripper_mount", grip))
    gripper_body = plant.GetBodyByName("gripper_body", grip)
    apply_strip_friction(plant, scene_graph, strip=strip, table_body=table_body, nano17=nano,
                         gripper_body=gripper_body)
    tie = add_grip_tie(plant, strip=strip, gripper_body=gripper_body) if grip_stiction else None
    return Rig(strip, handles, nano, grip, gripper_body, table_body, tie)


def build_table_rigs(builder: DiagramBuilder, *, plant_config: MultibodyPlantConfig,
                     material: Material, X_WS: RigidTransform, num_links: int,
                     gripper_name: str, carriers: Sequence[Carrier],
                     visuals: bool = True, grip_stiction: bool = True,
                     fine_link_m: float = DEFAULT_FINE_LINK_M,
                     ) -> tuple[MultibodyPlant, SceneGraph, list[Rig]]:
    """K = len(carriers) rigs in one new plant, rig k's strip at X_WS moved k
    ``COPY_SPACING_M`` along y_W; finalised. Rig k's models are named ``strip_k``, ... when
    K > 1, ``strip``, ... when K = 1. ``grip_stiction``: each strip gets its grip tie;
    ``fine_link_m``: the strips' links over the gripped end (m)."""
    plant, scene_graph = AddMultibodyPlant(plant_config, builder)
    parser = Parser(plant)
    parser.package_map().AddPackageXml(str(PACKAGE_XML))
    parser.SetAutoRenaming(len(carriers) > 1)
    rigs = []
    for k, carrier in enumerate(carriers):
        X_WSk = RigidTransform(X_WS.rotation(),
                               X_WS.translation() + np.array([0.0, COPY_SPACING_M * k, 0.0]))
        rigs.append(add_table_rig(
            plant, scene_graph, parser, material=material, X_WS=X_WSk, num_links=num_links,
            gripper_name=gripper_name, carrier=carrier,
            strip_name="strip" if len(carriers) == 1 else f"strip_{k}", visuals=visuals,
            grip_stiction=grip_stiction, fine_link_m=fine_link_m))
    plant.Finalize()
    return plant, scene_graph, rigs


def filter_irrelevant_collisions(plant: MultibodyPlant, scene_graph: SceneGraph, strip: Strip,
                                 working_arm: str) -> None:
    """Filters, in the SIMULATED cell only (the planner's plant keeps every pair), the collision
    pairs that the lift's physics does not need: robot-robot, robot-table and robot-tool (the
    plan is verified collision-free against them, and the PD-driven robot follows it), and
    robot-strip except for the working arm's ``STRIP_NEAR_ROBOT_LINKS``."""
    inspector = scene_graph.model_inspector()
    robot = plant.GetModelInstanceByName("sda10f")
    tool = [plant.GetModelInstanceByName(n) for n in ("gripper", "nano17")]
    table = plant.GetModelInstanceByName("table")
    groups: dict[str, list] = {"robot": [], "near": [], "tool": [], "table": []}
    for gid in inspector.GetAllGeometryIds(Role.kProximity):
        body = plant.GetBodyFromFrameId(inspector.GetFrameId(gid))
        if body is None:
            continue
        inst = body.model_instance()
        if inst == robot:
            groups["robot"].append(gid)
            if any(body.name() == f"arm_{working_arm}_{s}" for s in STRIP_NEAR_ROBOT_LINKS):
                groups["near"].append(gid)
        elif inst in tool:
            groups["tool"].append(gid)
        elif inst == table:
            groups["table"].append(gid)
    far = [g for g in groups["robot"] if g not in groups["near"]]
    decl = (CollisionFilterDeclaration()
            .ExcludeWithin(GeometrySet(groups["robot"]))
            .ExcludeBetween(GeometrySet(groups["robot"]),
                            GeometrySet(groups["table"] + groups["tool"]))
            .ExcludeBetween(GeometrySet(far), GeometrySet(list(strip.geometry_ids))))
    scene_graph.collision_filter_manager().Apply(decl)


def build_cell_rig(builder: DiagramBuilder, *, scenario: Scenario, material: Material,
                   num_links: int, carrier: Carrier | None,
                   meshcat: Meshcat | None = None) -> tuple[Cell, Rig]:
    """The scenario's cell (its gripper as given) with the strip at the scenario's placement;
    ``carrier`` (the robot) arms its drive and the irrelevant collisions are filtered; None
    builds the same plant undriven, for replays."""
    X_WS = placement_X_WS(scenario.strip_placement())
    added: dict = {}

    def add_models(plant: MultibodyPlant, scene_graph: SceneGraph, parser: Parser) -> None:
        strip = add_strip(plant, scene_graph, material=material, X_WS=X_WS, num_links=num_links,
                          fine_link_m=scenario.simulation.fine_link_m)
        nano = plant.GetModelInstanceByName("nano17")
        gripper_body = plant.GetBodyByName("gripper_body", plant.GetModelInstanceByName("gripper"))
        table_body = plant.GetBodyByName("table", plant.GetModelInstanceByName("table"))
        apply_strip_friction(plant, scene_graph, strip=strip, table_body=table_body,
                             nano17=nano, gripper_body=gripper_body)
        if scenario.simulation.grip_stiction:
            added["tie"] = add_grip_tie(plant, strip=strip, gripper_body=gripper_body)
        if carrier is not None:
            added["handles"] = carrier.add_to_plant(plant, X_WS)
            filter_irrelevant_collisions(plant, scene_graph, strip, scenario.working_arm)
        added.update(strip=strip, nano=nano, gripper_body=gripper_body, table_body=table_body)

    cell = build_cell(scenario=scenario, builder=builder, add_models=add_models,
                      locked_joints=idle_arm_locks(scenario), plant_config=scenario.plant_config,
                      meshcat=meshcat)
    handles = added.get("handles") or CarrierHandles(cell.robot, cell.flange_frame)
    return cell, Rig(added["strip"], handles, added["nano"], cell.models["gripper"],
                     added["gripper_body"], added["table_body"], added.get("tie"))
