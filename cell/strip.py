"""The textile strip as a planar chain of rigid links in the strip frame S's x-z plane.

Frames (see ``planning.geometry``): S has its origin at the strip's free end on the covering's
top surface, x along the strip towards the gripped edge, z up. The chain's root is the free-end
link, attached to the world by a ``PlanarJoint`` whose frame F is S turned by Rx(+90 deg)
(x_F = x_S, y_F = z_S, z_F = -y_S) and raised by half the strip's thickness, so that the
joint's (x, y, theta) are the free end's (x_S, z_S) and the first link's angle to x_S
(positive lifts the link). Links 1 ... N-1 hang off their predecessor by revolute joints about
-y_S (positive lifts the link's far end), so a link's angle is the sum of the joint angles
before it. At zero positions the strip lies straight along x_S on the covering.

Discretisation: link lengths are finer over the gripped end (``fine_length_m`` at
``fine_link_m`` each, default the last 0.10 m in 10 mm links, which covers the gripper face
D = 50 mm plus the edge offset and the first few centimetres of the lift-off region) and
uniform over the rest. With the default ``num_links=50`` and a 0.5 m strip every link is
10 mm; with 20 links the free 0.40 m is 10 links of 40 mm (good enough for the catenary far
from the gripper, coarse for the lift-off point: a modelling limit of the fast setting).

Physics (all assumptions named):

- Mass: areal mass x width x link length per link (uniform density; inertia of a thin
  box ell x width x thickness about the link's centre).
- Bending: Euler-Bernoulli, EI = B * width with B the material's ``bending_rigidity_Nm``
  (per unit width). A joint between links of lengths l_a, l_b gets the rotational stiffness
  EI / ((l_a + l_b) / 2) (N*m/rad), so that the discrete chain has the continuum's curvature
  for a given moment. Stiffness and damping are PD gains of a joint actuator with desired
  state 0, which Drake's SAP solver treats implicitly (drake-notes "Simulation"); a
  ``RevoluteSpring`` is explicit and unstable with 1e-4 kg links at 1 ms.
- Damping: the joint's D gain is ``bending_damping_s`` x stiffness (a relaxation time; the
  default 0.02 s is an estimate: fabrics are heavily damped, and it keeps the link modes well
  damped without slowing a 0.05 m/s lift).
- Contact: one sphere of radius thickness/2 at every joint (node) and at both strip ends, so
  contact is resolved at the nodes; the strip's centre line lies at z_S = thickness/2. Point
  contact gives one point per geometry pair. All strip-strip collisions are filtered (the
  strip is not expected to fold onto itself in these lifts: an assumption).
- Friction: Drake combines two geometries' coefficients as mu = 2 mu1 mu2 / (mu1 + mu2)
  (a harmonic mean). ``friction_split`` chooses mu_strip = max(k, f) and solves
  1/mu_other = 2/mu_pair - 1/mu_strip for the covering (pair value k) and the gripper (pair
  value f); see its docstring. The caller applies mu_covering / mu_gripper to those bodies'
  geometries (``set_friction``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from pydrake.geometry import (
    AddContactMaterial,
    Box,
    CollisionFilterDeclaration,
    GeometryId,
    GeometrySet,
    ProximityProperties,
    RoleAssign,
    SceneGraph,
    Sphere,
)
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    ModelInstanceIndex,
    PdControllerGains,
    PlanarJoint,
    RevoluteJoint,
    RigidBody,
    RotationalInertia,
    SpatialInertia,
)

from dexlift.planning.materials import Material

FloatArray = NDArray[np.float64]

DEFAULT_NUM_LINKS = 50
DEFAULT_FINE_LENGTH_M = 0.10
DEFAULT_FINE_LINK_M = 0.01
DEFAULT_BENDING_DAMPING_S = 0.02
STRIP_POINT_STIFFNESS_N_PER_M = 2.0e4
"""Point-contact stiffness of the strip's spheres (N/m); an estimate: stiff enough that the
largest suction load on a link (about 1 N) presses it less than 0.1 mm into the grid, and
handled implicitly (SAP's near-rigid regime clips it for the tiny link masses)."""
HUNT_CROSSLEY_DISSIPATION_S_PER_M = 20.0
"""Hunt-Crossley dissipation of every contact the strip takes part in (s/m); an estimate."""


@dataclass(frozen=True)
class FrictionSplit:
    """Per-geometry friction coefficients giving the intended pair values.

    Attributes:
        mu_strip: on the strip's spheres.
        mu_covering: on the covering; pairs with the strip to k.
        mu_gripper: on the gripper's geometries; pairs with the strip to f.
    """

    mu_strip: float
    mu_covering: float
    mu_gripper: float


def combined_friction(mu1: float, mu2: float) -> float:
    """Drake's rule for two geometries' friction: 2 mu1 mu2 / (mu1 + mu2)."""
    return 2.0 * mu1 * mu2 / (mu1 + mu2)


def friction_split(*, k_covering: float, f_gripper: float) -> FrictionSplit:
    """Coefficients such that strip-covering pairs give k and strip-gripper pairs give f.

    With mu_strip = max(k, f), 1/mu_x = 2/mu_pair - 1/mu_strip is positive for both pairs
    (2/mu_pair >= 2/mu_strip > 1/mu_strip), so both have an exact positive solution; the
    larger of the two pair values equals mu_strip itself.
    """
    mu_s = max(k_covering, f_gripper)
    return FrictionSplit(mu_strip=mu_s, mu_covering=partner_mu(k_covering, mu_s),
                         mu_gripper=partner_mu(f_gripper, mu_s))


def partner_mu(mu_pair: float, mu_strip: float) -> float:
    """The coefficient that pairs with the strip's ``mu_strip`` to ``mu_pair`` under Drake's
    combination 2 mu1 mu2 / (mu1 + mu2): 1 / (2 / mu_pair - 1 / mu_strip).

    Raises:
        ValueError: mu_pair >= 2 mu_strip (no positive partner exists).
    """
    if not 0.0 < mu_pair < 2.0 * mu_strip:
        raise ValueError(f"a pair coefficient {mu_pair} needs a partner of the strip's "
                         f"{mu_strip}: it must be in (0, {2.0 * mu_strip})")
    return 1.0 / (2.0 / mu_pair - 1.0 / mu_strip)


def contact_properties(mu: float, *, point_stiffness_N_per_m: float) -> ProximityProperties:
    """Proximity properties for point contact with friction ``mu`` (static = dynamic)."""
    props = ProximityProperties()
    AddContactMaterial(
        dissipation=HUNT_CROSSLEY_DISSIPATION_S_PER_M,
        point_stiffness=point_stiffness_N_per_m,
        friction=CoulombFriction(mu, mu),
        properties=props,
    )
    return props


def set_friction(
    plant: MultibodyPlant, scene_graph: SceneGraph, body: RigidBody, mu: float, *,
    point_stiffness_N_per_m: float = 1.0e6, names: Sequence[str] | None = None,
) -> list[GeometryId]:
    """Replaces the proximity properties of ``body``'s collision geometries (before Finalize).

    Args:
        names: only the geometries whose name ends with one of these (default: all).

    Returns:
        The geometries changed.
    """
    inspector = scene_graph.model_inspector()
    changed = []
    for gid in plant.GetCollisionGeometriesForBody(body):
        name = inspector.GetName(gid)
        if names is not None and not any(name.endswith(n) for n in names):
            continue
        props = contact_properties(mu, point_stiffness_N_per_m=point_stiffness_N_per_m)
        scene_graph.AssignRole(plant.get_source_id(), gid, props, RoleAssign.kReplace)
        changed.append(gid)
    return changed


def link_lengths(
    length_m: float, num_links: int, *, fine_length_m: float = DEFAULT_FINE_LENGTH_M,
    fine_link_m: float = DEFAULT_FINE_LINK_M,
) -> FloatArray:
    """Link lengths (m) from the free end to the gripped edge: coarse first, fine last.

    The last ``round(fine_length_m / fine_link_m)`` links (at most num_links - 1) have length
    ``fine_link_m``; the rest share the remaining length equally. If the uniform length
    would already be at most ``fine_link_m``, all links are equal.
    """
    if num_links < 2:
        raise ValueError(f"num_links must be >= 2, got {num_links}")
    uniform = length_m / num_links
    if uniform <= fine_link_m * (1 + 1e-9):
        return np.full(num_links, uniform)
    n_fine = min(round(fine_length_m / fine_link_m), num_links - 1)
    coarse = (length_m - n_fine * fine_link_m) / (num_links - n_fine)
    return np.concatenate([np.full(num_links - n_fine, coarse), np.full(n_fine, fine_link_m)])


@dataclass(frozen=True)
class Strip:
    """Handles of the strip in a plant, and its planar kinematics.

    Attributes:
        model_instance: the strip's model instance (its desired-state port must be fed zeros:
            ``num_actuators`` x 2).
        bodies: links from the free end to the gripped edge.
        lengths_m: link lengths (m).
        mass_kg: link masses (kg).
        thickness_m, width_m: the strip's (m).
        X_WS: the strip frame in the world.
        geometry_ids: the strip's collision spheres.
        planar_joint: root joint; positions (x_S, z_S - thickness/2, theta).
        joint_stiffness_Nm_per_rad: bending stiffness of joints 1 ... N-1.
        friction: the coefficients used.
    """

    model_instance: ModelInstanceIndex
    bodies: tuple[RigidBody, ...]
    lengths_m: FloatArray
    mass_kg: FloatArray
    thickness_m: float
    width_m: float
    X_WS: RigidTransform
    geometry_ids: tuple[GeometryId, ...]
    planar_joint: PlanarJoint
    joint_stiffness_Nm_per_rad: FloatArray
    friction: FrictionSplit

    @property
    def num_links(self) -> int:
        return len(self.bodies)

    @property
    def num_actuators(self) -> int:
        return len(self.bodies) - 1

    def planar_kinematics(self, Q: FloatArray) -> tuple[NDArray[np.complex128], ...]:
        """The strip's planar kinematics in S's x-z plane as complex numbers x + i z, for K
        configurations at once: from the strip's positions Q (K, nq) (the planar joint's
        (x_S, z_S - thickness/2, theta), then the joints' angles), the links' unit tangents
        e = exp(i phi) (K, N), the nodes of the centre line (K, N + 1; free end first) and the
        link centres (K, N). The air forces' hot path calls this at every step."""
        # np.add.accumulate is np.cumsum without its Python wrapper (a few us a call on these
        # small arrays)
        e = np.exp(1j * np.add.accumulate(Q[:, 2:], axis=1))
        d = self.lengths_m * e
        nodes = np.zeros((Q.shape[0], self.num_links + 1), dtype=np.complex128)
        np.add.accumulate(d, axis=1, out=nodes[:, 1:])
        nodes += (Q[:, 0] + 1j * (Q[:, 1] + 0.5 * self.thickness_m))[:, None]
        return e, nodes, nodes[:, 1:] - 0.5 * d


def _add_links(plant: MultibodyPlant, instance: ModelInstanceIndex, name: str,
               lengths: FloatArray, masses: FloatArray, t: float, w: float,
               sphere_props: ProximityProperties,
               visual: bool) -> tuple[list[RigidBody], list[GeometryId]]:
    """The links (thin boxes ell x w x t), a contact sphere at each node, a visual box each."""
    num_links = len(lengths)
    bodies: list[RigidBody] = []
    gids: list[GeometryId] = []
    for i, (ell, m) in enumerate(zip(lengths, masses, strict=True)):
        I_Bcm = RotationalInertia(m * (w * w + t * t) / 12.0, m * (ell * ell + t * t) / 12.0,
                                  m * (ell * ell + w * w) / 12.0)
        M_BBo = SpatialInertia.MakeFromCentralInertia(m, [0.5 * ell, 0.0, 0.0], I_Bcm)
        body = plant.AddRigidBody(f"{name}_link_{i:02d}", instance, M_BBo)
        bodies.append(body)
        gids.append(plant.RegisterCollisionGeometry(
            body, RigidTransform(), Sphere(0.5 * t), f"{name}_node_{i:02d}", sphere_props))
        if i == num_links - 1:  # the gripped edge
            gids.append(plant.RegisterCollisionGeometry(
                body, RigidTransform([ell, 0.0, 0.0]), Sphere(0.5 * t), f"{name}_node_{i + 1:02d}",
                sphere_props))
        if visual:
            plant.RegisterVisualGeometry(
                body, RigidTransform([0.5 * ell, 0.0, 0.0]),
                Box(ell, w, t),
                f"{name}_visual_{i:02d}", np.array([0.2, 0.3, 0.7, 1.0]))

    return bodies, gids


def _add_bending_joints(plant: MultibodyPlant, name: str, bodies: list[RigidBody],
                        lengths: FloatArray, EI: float, bending_damping_s: float) -> FloatArray:
    """Revolute joints about -y_S between the links, their bending as implicit PD gains."""
    num_links = len(bodies)
    stiffness = np.empty(num_links - 1)
    for i in range(1, num_links):
        parent = bodies[i - 1]
        P = plant.AddFrame(FixedOffsetFrame(f"{name}_hinge_{i:02d}", parent.body_frame(),
                                             RigidTransform([lengths[i - 1], 0.0, 0.0])))
        joint = plant.AddJoint(RevoluteJoint(f"{name}_joint_{i:02d}", P, bodies[i].body_frame(),
                                             [0.0, -1.0, 0.0]))
        k = EI / (0.5 * (lengths[i - 1] + lengths[i]))
        stiffness[i - 1] = k
        actuator = plant.AddJointActuator(f"{name}_bend_{i:02d}", joint)
        actuator.set_controller_gains(PdControllerGains(p=k, d=bending_damping_s * k))
    return stiffness


def add_strip(
    plant: MultibodyPlant,
    scene_graph: SceneGraph,
    *,
    material: Material,
    X_WS: RigidTransform,
    num_links: int = DEFAULT_NUM_LINKS,
    fine_length_m: float = DEFAULT_FINE_LENGTH_M,
    fine_link_m: float = DEFAULT_FINE_LINK_M,
    bending_damping_s: float = DEFAULT_BENDING_DAMPING_S,
    name: str = "strip",
    visual: bool = True,
) -> Strip:
    """Adds the strip, lying flat and straight along x_S on the covering (before Finalize).

    Args:
        plant: a discrete plant registered with ``scene_graph``.
        material: the strip's material (length, width, areal mass, thickness, B, k, f).
        X_WS: the strip frame S in the world (``StripPlacement``: its z is the covering top).
        num_links: N, the number of links (>= 2).
        fine_length_m, fine_link_m: the finer discretisation over the gripped end.
        bending_damping_s: joint damping as a multiple of the joint stiffness (s).
        name: the model instance's name.
        visual: register a visual box per link (False for plants nobody looks at: every
            geometry's pose is updated at every step).

    Returns:
        The strip's handles. Set its desired state to zeros and its friction partners with
        ``friction`` (``set_friction``).
    """
    t, w = material.thickness_m, material.width_m
    lengths = link_lengths(material.length_m, num_links, fine_length_m=fine_length_m,
                           fine_link_m=fine_link_m)
    masses = material.areal_mass_kg_per_m2 * w * lengths
    instance = plant.AddModelInstance(name)
    friction = friction_split(k_covering=material.k_covering, f_gripper=material.f_gripper)
    sphere_props = contact_properties(
        friction.mu_strip, point_stiffness_N_per_m=STRIP_POINT_STIFFNESS_N_PER_M)
    bodies, gids = _add_links(plant, instance, name, lengths, masses, t, w, sphere_props,
                              visual)
    R_SF = RotationMatrix(RollPitchYaw(0.5 * np.pi, 0.0, 0.0))  # x_F = x_S, y_F = z_S
    X_WF = X_WS @ RigidTransform(R_SF, [0.0, 0.0, 0.5 * t])
    F = plant.AddFrame(FixedOffsetFrame(f"{name}_plane", plant.world_frame(), X_WF))
    M = plant.AddFrame(FixedOffsetFrame(f"{name}_root", bodies[0].body_frame(),
                                         RigidTransform(R_SF)))
    planar = plant.AddJoint(PlanarJoint(f"{name}_planar", F, M))

    stiffness = _add_bending_joints(plant, name, bodies, lengths,
                                    material.bending_rigidity_Nm * w, bending_damping_s)
    scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeWithin(GeometrySet(gids)))
    return Strip(
        model_instance=instance, bodies=tuple(bodies), lengths_m=lengths, mass_kg=masses,
        thickness_m=t, width_m=w, X_WS=X_WS, geometry_ids=tuple(gids), planar_joint=planar,
        joint_stiffness_Nm_per_rad=stiffness, friction=friction,
    )


__all__ = [
    "DEFAULT_NUM_LINKS",
    "FrictionSplit",
    "Strip",
    "add_strip",
    "combined_friction",
    "friction_split",
    "link_lengths",
    "partner_mu",
    "set_friction",
]
