"""The pneumatic (Bernoulli-type, radial outflow) gripper's air forces on the strip.

``PneumaticGripper`` is a LeafSystem that turns the strip's state and the gripper's pose into
``ExternallyAppliedSpatialForce`` for the plant. All laws act in the strip frame S's x-z
plane (the strip is a planar chain, ``cell.strip``); ``PneumaticConstants`` holds every
constant, with its units and source.

The laws (supply flow, suction against gap, its distribution over the face, the porous leak,
the rim jet's drag, the vibration, the valve), their constants and the ONE calibrated number
are documented in ``cell.air_laws``, numbered 1-7; this system applies them to every link of
the strip at every step.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple, cast

import numpy as np
from numpy.typing import NDArray
from pydrake.common.value import AbstractValue
from pydrake.geometry import FrameId, QueryObject
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.multibody.tree import RigidBody
from pydrake.systems.framework import BasicVector, Context, LeafSystem, ValueProducer

from dexlift.cell.air_field import AirField
from dexlift.cell.air_laws import PneumaticConstants, calibrated_constants
from dexlift.cell.scenario_settings import air_kernel_choice
from dexlift.cell.strip import Strip

FloatArray = NDArray[np.float64]

class PneumaticGripper(LeafSystem):
    """Air forces of K grippers on K strips (and the suction's reaction on each gripper).

    One system serves a batch of K identical set-ups in one plant (the same material, link
    count, pressure and timing; each strip with its own gripper and vibration seed;
    ``cell.lift_batch``): every law is evaluated for all K strips with one set of array
    operations per step, so the per-step cost of the Python system is shared. K = 1 is the
    ordinary single lift (``cell.lift_sim``). The strips do not interact through the air: each
    gripper acts on its own strip only.

    Input ports:
        plant_state: the plant's state (plant.get_state_output_port()); the strips' positions
            are read from it.
        geometry_query: the plant's SceneGraph's get_query_output_port() (the grippers' poses
            are read from the frame poses of the plant's current state: the plant's own
            kinematics, which its contact queries evaluate anyway).
    Output ports (connect EITHER the first two OR ``forces``, never both):
        generalized_forces: the air forces on the strips' links as generalized forces, J^T F
            (the plant's num_velocities(), zero outside the strips' velocities; to the plant's
            applied generalized force input).
        gripper_force: list holding the suction's reaction on each gripper body that has one
            (to the plant's applied spatial force input).
        forces: the same forces as a list of ExternallyAppliedSpatialForce, one per loaded link
            plus the grippers' reactions (the reference form; slower, it builds one Python
            object per link and step).

    The air is on for t >= ``t_air_on_s`` (with the valve ramp), at gauge ``pressure_kpa``.

    The forces are evaluated from the current state whenever the plant asks (every step,
    explicit in the step). Holding them between periodic updates was tried and dropped: a 2 ms
    hold on a 1 ms plant made method D on material 4 at 150 kPa (20 links, planar carrier)
    diverge 0.15 s after the air came on (the suction's gap dependence is stiff for the light
    links; the explicit force needs the step's own state).
    """

    def __init__(
        self, *, strip: Strip | Sequence[Strip], gripper_body: RigidBody | Sequence[RigidBody],
        X_GTc: RigidTransform, pressure_kpa: float, porous: bool, redirect: bool,
        t_air_on_s: float, duration_s: float, seed: int | Sequence[int],
        plant: MultibodyPlant, constants: PneumaticConstants | None = None,
        release: tuple[float, float] | None = None,
    ) -> None:
        """
        Args:
            strip: the strip's handles, or the K strips' (same material and link lengths).
            gripper_body: the gripper's body, or the K grippers' (strip k's gripper k).
            X_GTc: pose of the classic TCP (face centre; z out of the face, x towards A) in the
                gripper body frame (the same for every gripper).
            pressure_kpa: gauge supply pressure P (kPa).
            porous: the material's porous flag (law 5).
            redirect: True for G2 (law 6's redirected fraction).
            t_air_on_s: when the valve opens (s).
            duration_s: length of the random vibration sequence (s); beyond it, it repeats.
            seed: vibration sequence seed, or the K strips' seeds (strip k's sequence is the
                one a single lift with seed ``seed[k]`` draws).
            plant: the (finalised) plant.
            constants: the law's constants (default ``PneumaticConstants()``).
            release: (t_start_s, tau_s): from t_start_s on, the supply pressure decays as
                exp(-(t - t_start_s) / tau_s) (a slow release at a constant relative rate, to
                find the least holding pressure; ``cell.pressure_study``). None: it stays at P.

        The step's forces are computed as ``air_kernel_choice()`` says (the environment's
        ``DEXLIFT_AIR_KERNEL``; ``compiled`` by default): the same forces either way.
        """
        super().__init__()
        strips, bodies, seeds = _batch(strip, gripper_body, seed)
        c = constants or PneumaticConstants()
        self._c = c
        self._K = len(strips)
        self._strip = strips[0]
        self._t_on = float(t_air_on_s)
        self._kernel = air_kernel_choice()
        self._field = AirField(constants=c, strip=strips[0], pressure_kpa=pressure_kpa,
                               porous=porous, redirect=redirect, t_air_on_s=t_air_on_s,
                               duration_s=duration_s, seeds=seeds, release=release)
        self._init_templates(strips, bodies)
        self._init_frames(strips, X_GTc)
        self._init_indices(plant, strips)
        self._declare_ports(plant, bodies)

    def _init_templates(self, strips: list[Strip], bodies: list[RigidBody]) -> None:
        """One ExternallyAppliedSpatialForce per link (at its centre) and per gripper."""
        self._templates = []
        for st in strips:
            for body, ell in zip(st.bodies, st.lengths_m, strict=True):
                ef = ExternallyAppliedSpatialForce()
                ef.body_index = body.index()
                ef.p_BoBq_B = np.array([0.5 * ell, 0.0, 0.0])  # type: ignore[assignment]
                self._templates.append(ef)
        self._gripper_templates = []
        for body in bodies:
            ef = ExternallyAppliedSpatialForce()
            ef.body_index = body.index()
            ef.p_BoBq_B = np.zeros(3)  # type: ignore[assignment]
            self._gripper_templates.append(ef)

    def _init_frames(self, strips: list[Strip], X_GTc: RigidTransform) -> None:
        """The strips' frames S and the classic TCP in the gripper frame, as the step uses them."""
        self._R_WS = strips[0].X_WS.rotation().matrix()
        for st in strips[1:]:
            if not np.allclose(st.X_WS.rotation().matrix(), self._R_WS, atol=1e-12):
                raise ValueError("the strips of a batch must lie with the same orientation")
        self._ex = self._R_WS[:, 0].copy()
        self._ez = self._R_WS[:, 2].copy()
        self._ey = self._R_WS[:, 1].copy()
        R_GTc = X_GTc.rotation().matrix()
        self._R_SW = self._R_WS.T.copy()
        self._p_SW = np.array([st.X_WS.inverse().translation() for st in strips])  # (K, 3)
        self._M_WG = np.zeros((self._K, 3, 4))
        # [R_WG | p_WG] @ B_G = [x_T, z_T, p_Tc, p_G] in W (the classic TCP's axes and origin)
        self._B_G = np.zeros((4, 4))
        self._B_G[:3, :2] = np.ascontiguousarray(R_GTc[:, [0, 2]])
        self._B_G[:3, 2] = X_GTc.translation().copy()
        self._B_G[3, 2:] = 1.0
        self._p_SW_xz = self._p_SW[:, 0] + 1j * self._p_SW[:, 2]
        self._w_S = self._R_SW[0] + 1j * self._R_SW[2]  # a W vector -> its x + i z in S
        self._R_WS6 = np.kron(np.eye(2), self._R_WS)  # [tau; f] from S to W

    def _init_indices(self, plant: MultibodyPlant, strips: list[Strip]) -> None:
        """Where the strips' positions and velocities sit in the plant's state."""
        s0 = strips[0]
        nq = s0.planar_joint.num_positions() + s0.num_actuators
        self._nq = nq
        nq_plant, self._nv = plant.num_positions(), plant.num_velocities()
        self._q_index = np.array([np.asarray(plant.GetPositionsFromArray(
            st.model_instance, np.arange(nq_plant, dtype=np.float64))).astype(int)
            for st in strips])  # (K, nq)
        self._v_index = np.array([np.asarray(plant.GetVelocitiesFromArray(
            st.model_instance, np.arange(self._nv, dtype=np.float64))).astype(int)
            for st in strips])  # (K, nq)
        if self._q_index.shape != (self._K, nq) or self._v_index.shape != (self._K, nq):
            raise ValueError("the strip's velocities do not match its positions")
        self._gen_buffer = np.zeros(self._nv)

    def _declare_ports(self, plant: MultibodyPlant, bodies: list[RigidBody]) -> None:
        self.plant_state = self.DeclareVectorInputPort(
            "plant_state", plant.num_multibody_states())
        self._gripper_frame_ids: list[FrameId] = [
            plant.GetBodyFrameIdOrThrow(b.index()) for b in bodies]
        self.geometry_query = self.DeclareAbstractInputPort(
            "geometry_query", AbstractValue.Make(QueryObject()))
        self._cache = self.DeclareCacheEntry(
            "air forces", ValueProducer(allocate=lambda: AbstractValue.Make(_NO_FORCES),
                                        calc=self._calc_cache))
        self.forces = self.DeclareAbstractOutputPort(
            "forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_forces)
        self.generalized_forces = self.DeclareVectorOutputPort(
            "generalized_forces", self._nv, self._calc_generalized)
        self.gripper_force = self.DeclareAbstractOutputPort(
            "gripper_force", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_gripper_force)

    def pressure_at(self, t: float) -> float:
        """Supply pressure (kPa, gauge) at time t (law 9, and the optional release)."""
        return self._field.pressure_at(t)

    @property
    def constants(self) -> PneumaticConstants:
        """The air laws' constants this system applies."""
        return self._c

    def _calc_cache(self, context: Context, value: AbstractValue) -> None:
        """Everything the outputs need, once per context change: the link forces (S x-z), the
        strips' generalized forces and the suction's reactions on the grippers (W)."""
        t = context.get_time()
        if t < self._t_on:
            value.set_value(_NO_FORCES)
            return
        x = cast(FloatArray, self.plant_state.Eval(context))
        q = x[self._q_index]  # (K, nq)
        query = cast(QueryObject, self.geometry_query.Eval(context))
        M = self._M_WG  # (K, 3, 4): each X_WG
        for k, frame_id in enumerate(self._gripper_frame_ids):
            M[k] = query.GetPoseInWorld(frame_id).GetAsMatrix34()
        # in W: x_T, z_T, p_Tc, p_G (columns); then in S (origin not yet added), the x-z
        # components as complex x + i z
        A = M @ self._B_G
        plane = self._w_S @ A  # (K, 4): x + i z in S
        x_T, z_T = plane[:, 0], plane[:, 1]
        p_STc = plane[:, 2] + self._p_SW_xz
        p_SG = plane[:, 3] + self._p_SW_xz
        y_SG = A[:, :, 3] @ self._R_SW[1] + self._p_SW[:, 1]
        step = self._field.step if self._kernel == "compiled" else self._field.step_reference
        forces = step(q, x_T, z_T, p_STc, p_SG, y_SG, t)
        if forces is None:
            value.set_value(_NO_FORCES)
            return
        reaction = None if forces.reaction_S is None else forces.reaction_S @ self._R_WS6.T
        value.set_value(_AirForces(forces.total, forces.gen, reaction, forces.moment))

    def _calc_generalized(self, context: Context, output: BasicVector) -> None:
        air = cast(_AirForces, self._cache.Eval(context))
        v = self._gen_buffer  # zero outside the strips' velocities; SetFromVector copies it
        v[self._v_index] = 0.0 if air.gen is None else air.gen
        output.SetFromVector(v)

    def _reactions(self, context: Context) -> FloatArray | None:
        return cast(_AirForces, self._cache.Eval(context)).reaction

    def _gripper_forces(self, w: FloatArray | None) -> list:
        forces: list = []
        if w is None:
            return forces
        for k in np.flatnonzero(w.any(axis=1)).tolist():
            ef = self._gripper_templates[k]
            ef.F_Bq_W = SpatialForce(w[k, :3], w[k, 3:])
            forces.append(ef)
        return forces

    def _calc_gripper_force(self, context: Context, output: AbstractValue) -> None:
        output.set_value(self._gripper_forces(self._reactions(context)))

    def _calc_forces(self, context: Context, output: AbstractValue) -> None:
        air = cast(_AirForces, self._cache.Eval(context))
        if air.total is None:
            output.set_value([])
            return
        flat = air.total.ravel()
        total = np.column_stack((flat.real, flat.imag))
        moment = cast(FloatArray, air.moment).ravel()  # set with total (``_calc_cache``)
        active = np.flatnonzero((np.abs(total).sum(axis=1) > 0.0) | (moment != 0.0))
        f_W = total[active, 0:1] * self._ex + total[active, 1:2] * self._ez
        # the suction's moment about each link centre is about -y_S
        tau_W = -moment[active, None] * self._ey
        forces = []
        for k, i in enumerate(active):
            ef = self._templates[i]
            ef.F_Bq_W = SpatialForce(tau_W[k], f_W[k])
            forces.append(ef)
        output.set_value(forces + self._gripper_forces(air.reaction))


class _AirForces(NamedTuple):
    """The cached air forces: per strip and link (K, N), complex x + i z in S (None: air off),
    the strips' generalized forces (K, nq; instance order), the grippers' reaction wrenches
    in W [tau; f] about their origins (K, 6; None: no suction) and the suction's moments about
    the link centres, about -y_S (K, N)."""

    total: NDArray[np.complex128] | None
    gen: FloatArray | None
    reaction: FloatArray | None
    moment: FloatArray | None


_NO_FORCES = _AirForces(None, None, None, None)


def _batch(strip: Strip | Sequence[Strip], gripper_body: RigidBody | Sequence[RigidBody],
           seed: int | Sequence[int]) -> tuple[list[Strip], list[RigidBody], list[int]]:
    """The K strips, grippers and seeds of a batch (K = 1 for single arguments), checked."""
    strips = [strip] if isinstance(strip, Strip) else list(strip)
    bodies = [gripper_body] if isinstance(gripper_body, RigidBody) else list(gripper_body)
    seeds = [int(seed)] if isinstance(seed, (int, np.integer)) else [int(x) for x in seed]
    if not strips or not (len(strips) == len(bodies) == len(seeds)):
        raise ValueError("strip, gripper_body and seed must give the same number (>= 1)")
    s0 = strips[0]
    for st in strips[1:]:
        if not np.array_equal(st.lengths_m, s0.lengths_m) or st.thickness_m != s0.thickness_m:
            raise ValueError("the strips of a batch must have the same links and thickness")
    return strips, bodies, seeds


__all__ = ["PneumaticConstants", "PneumaticGripper", "calibrated_constants"]
