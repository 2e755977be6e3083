"""The typed scenario of a dexlift run, loaded with Drake's ``yaml_load_typed``.

A scenario says which cell is built and how it is used: the material, the gripper (G1/G2), the
TCP, the strip's placement on the table, the working arm, planning and simulation settings and
the random seed. Named scenarios live in one YAML file (``models/cell/scenarios.yaml`` ships
``default`` and a few variants); a command line picks one with ``--scenario FILE`` and
``--scenario-name NAME`` and overrides any field with ``--scenario-text 'YAML'`` (Drake's
``hardware_sim`` idiom). The resolved scenario is written next to every result
(``save_resolved``), so a result says how it was made.

Every field is checked against the schema before it is loaded, so a bad file gets one line that
names the field (``scenario placement.x_m: expected a number, got 'abc'``).
"""


import copy
import dataclasses as dc
import math
import typing
from pathlib import Path
from typing import Any

import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig

from dexlift.cell.air_laws import PneumaticConstants, calibrated_constants
from dexlift.cell.io import write_text
from dexlift.cell.scenario_settings import (
    DISCRETE_CONTACT_APPROXIMATIONS,
    FIELD_RANGES,
    LENGTH_RANGE_M,
    MAX_TIME_STEP_S,
    SEED_RANGE,
    Placement,
    PlanningSettings,
    SimulationSettings,
    default_plant_config,
    validate_fine_links,
)
from dexlift.models import MODELS_DIR
from dexlift.planning.errors import InputError, parse_yaml
from dexlift.planning.geometry import (
    COVERING_TOP_Z_M,
    StripPlacement,
)
from dexlift.planning.materials import Material, load_material_file, material
from dexlift.planning.methods import TCP_OF_TRAJECTORY, trajectory_of
from dexlift.planning.paths import EDGE_OFFSET_M, GripperGeometry

SCENARIOS_FILE = MODELS_DIR / "cell" / "scenarios.yaml"
"""The shipped named scenarios."""

EDGE_OFFSET_RANGE_M = (0.0, 0.05)
"""Accepted C (``edge_offset_m``, m): up to half the strip's 0.10 m fine region at its gripped
edge (``cell.strip``), where the face must lie."""
BENDING_SCALE_MAX = 10.0
"""The largest accepted ``bending_rigidity_scale``."""

COVERING_X_RANGE_M = (0.25, 1.05)
COVERING_Y_RANGE_M = (-1.00, 0.20)
"""The covering's extent in the world (m): the 1.2 x 0.8 m table of models/table turned 90 deg
about z and centred at (0.65, -0.40) by models/cell/cell.dmd.yaml."""


@dc.dataclass
class Scenario:
    """A dexlift scenario (see the module docstring).

    Attributes:
        material: a material number of the paper's Table 1 (1-4); ignored if material_file.
        material_file: a user material YAML file ("" = use ``material``); the command line
            records it as an absolute path.
        strip_length_m: the strip's full length (m); 0 = the material's (0.5 m for Table 1).
        gripper: ``G1`` (classic grid) or ``G2`` (rounded grid).
        tcp: ``auto`` (T1 classic, T2 shifted), ``classic`` or ``shifted``.
        working_arm: ``right`` or ``left``; the other arm stays parked.
        placement: the strip on the covering.
        planning: planning settings.
        simulation: simulation settings.
        random_seed: seed of every randomised part.
        plant_config: the simulated plant's configuration (Drake's ``MultibodyPlantConfig``:
            time step, contact model, discrete contact approximation), as in Drake's
            hardware_sim; the planner's plant is continuous.
        directives: model directives (package URIs) composing the cell without its tool.
        air_constants: air-law constants (``cell.air_laws.PneumaticConstants`` fields) replaced
            by name, over the calibrated ones (default none; the sensitivity study records its
            changed estimates, and the constants it recalibrated with them, here).
        edge_offset_m: C, from the strip's gripped edge to the face (m; paper Fig. 3): an
            estimate, 5 mm (``planning.paths.EDGE_OFFSET_M``); it sets the catenary length
            L = strip - C - D of both paths.
        bending_rigidity_scale: a factor on the material's bending rigidity (1: the material's
            own; the sensitivity study varies it), in (0, 10].
    """

    material: int = 4
    material_file: str = ""
    strip_length_m: float = 0.0
    gripper: str = "G2"
    tcp: str = "auto"
    working_arm: str = "right"
    placement: Placement = dc.field(default_factory=Placement)
    planning: PlanningSettings = dc.field(default_factory=PlanningSettings)
    simulation: SimulationSettings = dc.field(default_factory=SimulationSettings)
    random_seed: int = 0
    plant_config: MultibodyPlantConfig = dc.field(default_factory=default_plant_config)
    directives: list[str] = dc.field(default_factory=lambda: ["package://dexlift/cell/cell.dmd.yaml"])
    air_constants: dict[str, float] = dc.field(default_factory=dict)
    edge_offset_m: float = EDGE_OFFSET_M
    bending_rigidity_scale: float = 1.0

    @property
    def tool_directives(self) -> str:
        """The directives of the tool (Nano17 + gripper) on the working arm."""
        return f"package://dexlift/cell/tool_{self.working_arm}_{self.gripper.lower()}.dmd.yaml"

    def __getstate__(self) -> dict:
        """Picklable (for process pools and Dask): the plant config as its fields."""
        state = dict(self.__dict__)
        config = self.plant_config
        state["plant_config"] = {f.name: getattr(config, f.name) for f in config.__fields__}
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state, plant_config=MultibodyPlantConfig(**state["plant_config"]))

    def air(self) -> PneumaticConstants:
        """The air laws' constants of this scenario: the calibrated ones with
        ``air_constants`` applied."""
        return calibrated_constants(**self.air_constants)

    def strip_material(self) -> Material:
        """The strip's material: ``material_file`` if set, else Table 1's ``material``, with
        ``strip_length_m`` as its length when that is > 0 and its bending rigidity times
        ``bending_rigidity_scale``.

        Raises:
            InputError: an unreadable or invalid material file (naming the field).
        """
        m = load_material_file(self.material_file) if self.material_file else material(
            self.material)
        if self.bending_rigidity_scale != 1.0:
            m = dc.replace(m, bending_rigidity_Nm=m.bending_rigidity_Nm
                           * self.bending_rigidity_scale)
        return m if self.strip_length_m <= 0 else dc.replace(m, length_m=self.strip_length_m)

    def material_of(self, number: int | None) -> Material:
        """Table 1's material ``number`` with this scenario's strip length (when it sets one)
        and bending-rigidity scale, or (None) the scenario's own material
        (``strip_material``)."""
        sc = self if number is None else dc.replace(self, material=number, material_file="")
        return sc.strip_material()

    def with_simulation(self, **fields: Any) -> "Scenario":
        """A copy with these ``simulation`` fields replaced, e.g. ``num_links=20``."""
        return dc.replace(self, simulation=dc.replace(self.simulation, **fields))

    def with_planning(self, **fields: Any) -> "Scenario":
        """A copy with these ``planning`` fields replaced."""
        return dc.replace(self, planning=dc.replace(self.planning, **fields))

    def with_plant_config(self, **fields: Any) -> "Scenario":
        """A copy with these ``plant_config`` fields replaced, e.g. ``time_step=1e-3``."""
        config = copy.deepcopy(self.plant_config)
        for name, value in fields.items():
            if not hasattr(config, name):
                raise InputError(f"scenario plant_config.{name}", "a MultibodyPlantConfig field",
                                 detail="unknown field")
            setattr(config, name, value)
        _validate_contact(replaced := dc.replace(self, plant_config=config))
        return replaced

    def strip_placement(self) -> StripPlacement:
        p = self.placement
        return StripPlacement(x_m=p.x_m, y_m=p.y_m, z_m=COVERING_TOP_Z_M, yaw_deg=p.yaw_deg)

    def tcp_for(self, method: str) -> str:
        """The TCP frame a trajectory (T1/T2) or method (A-D) uses: the scenario's ``tcp``, or
        with ``auto`` the trajectory's (``planning.methods``: T1 classic, T2 shifted)."""
        if self.tcp != "auto":
            return self.tcp
        return TCP_OF_TRAJECTORY[trajectory_of(method)]


# ----------------------------------------------------------------------------------------------
# Checking raw YAML against the schema, so that errors name the field.

_CHOICES = {
    "gripper": ("G1", "G2"),
    "tcp": ("auto", "classic", "shifted"),
    "working_arm": ("right", "left"),
}


def _describe(tp: Any) -> str:
    return {int: "an integer", float: "a number", str: "text", bool: "true or false"}.get(
        tp, getattr(tp, "__name__", str(tp)))


def _check(data: Any, schema: type, path: str) -> None:
    if not isinstance(data, dict):
        raise InputError(f"scenario {path or '(top level)'}", "a mapping of fields",
                         type(data).__name__)
    hints = typing.get_type_hints(schema)
    names = [f.name for f in dc.fields(schema)]
    for key, value in data.items():
        where = f"{path}.{key}" if path else str(key)
        if key not in names:
            raise InputError(f"scenario {where}", "one of the fields " + ", ".join(names),
                             detail="unknown field")
        tp = hints[key]
        if dc.is_dataclass(tp):
            _check(value, tp, where)
        else:
            _check_value(value, tp, where)


def _check_value(value: Any, tp: Any, where: str) -> None:
    """One leaf field against its type (other types, such as MultibodyPlantConfig, are left to
    ``yaml_load_typed``)."""
    if typing.get_origin(tp) is dict:
        if not isinstance(value, dict) or not all(
                isinstance(k, str) and isinstance(v, int | float) and not isinstance(v, bool)
                and math.isfinite(v) for k, v in value.items()):
            raise InputError(f"scenario {where}", "a mapping of names to finite numbers", value)
    elif typing.get_origin(tp) is list:
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise InputError(f"scenario {where}", "a list of text", value)
    elif tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float) \
                or not math.isfinite(value):
            raise InputError(f"scenario {where}", "a finite number", value)
    elif tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(f"scenario {where}", "an integer", value)
    elif tp is str and not isinstance(value, str):
        raise InputError(f"scenario {where}", "text", value)
    elif tp is bool and not isinstance(value, bool):
        raise InputError(f"scenario {where}", _describe(tp), value)


def _check_range(field: str, value: float, bounds: tuple[float, float], unit: str) -> None:
    if not (math.isfinite(value) and bounds[0] <= value <= bounds[1]):
        raise InputError(field, f"a value in [{bounds[0]:g}, {bounds[1]:g}]{unit}", value)


def _validate_strip_estimates(scenario: Scenario, strip: Material) -> None:
    """C and the bending-rigidity scale in their ranges; C + D shorter than the strip."""
    _check_range("scenario edge_offset_m", scenario.edge_offset_m, EDGE_OFFSET_RANGE_M, " m")
    gripper = GripperGeometry(edge_offset_m=scenario.edge_offset_m)
    if not gripper.held_length_m < strip.length_m:
        raise InputError("scenario edge_offset_m", f"C below the strip's length less the face's "
                         f"diameter ({strip.length_m:g} - {gripper.diameter_m:g} m)",
                         scenario.edge_offset_m)
    scale = scenario.bending_rigidity_scale
    if not (math.isfinite(scale) and 0.0 < scale <= BENDING_SCALE_MAX):
        raise InputError("scenario bending_rigidity_scale",
                         f"a number in (0, {BENDING_SCALE_MAX:g}]", scale)


def _validate_settings(scenario: Scenario) -> None:
    for name, (lo, hi, unit) in FIELD_RANGES.items():
        group, field = name.split(".")
        _check_range(f"scenario {name}", getattr(getattr(scenario, group), field), (lo, hi), unit)
    validate_fine_links(scenario.simulation.num_links, scenario.simulation.fine_link_m)


AIR_CONSTANT_RANGES: dict[str, tuple[float, float, bool]] = {
    "gamma": (1.0, 2.0, True),
    "rim_opening_weight": (0.0, 1.0, False),
    "g2_redirected_fraction": (0.0, 1.0, False),
    "turbulence_intensity": (0.0, 10.0, False),
    "permeance_ref_m_per_sPa": (0.0, 1.0, False),
    "valve_ramp_s": (0.0, 10.0, False),
    "nozzle_cd": (0.0, 1.0, True),
}
"""(low, high, low end open) of the air-law constants with a bound of their own; every other
one must be a finite number above 0."""


def _validate_contact(scenario: Scenario) -> None:
    """Drake's contact approximation; with the grip's stiction, constraints and sampled ports."""
    config, stiction = scenario.plant_config, scenario.simulation.grip_stiction
    if config.discrete_contact_approximation not in DISCRETE_CONTACT_APPROXIMATIONS:
        raise InputError("scenario plant_config.discrete_contact_approximation",
                         "one of " + ", ".join(DISCRETE_CONTACT_APPROXIMATIONS),
                         config.discrete_contact_approximation)
    if stiction and config.discrete_contact_approximation == "tamsi":
        raise InputError("scenario simulation.grip_stiction", "false with plant_config."
                         "discrete_contact_approximation tamsi (no constraints for the tie)", True)
    if stiction and not config.use_sampled_output_ports:
        raise InputError("scenario plant_config.use_sampled_output_ports", "true with "
                         "simulation.grip_stiction (the tie adds the last step's contacts)", False)


def validate(scenario: Scenario) -> Scenario:
    """Checks the values' ranges; returns the scenario."""
    for key, accepted in _CHOICES.items():
        value = getattr(scenario, key)
        if value not in accepted:
            raise InputError(f"scenario {key}", "one of " + ", ".join(accepted), value)
    if not scenario.material_file and scenario.material not in (1, 2, 3, 4):
        raise InputError("scenario material", "one of 1, 2, 3, 4 (the paper's Table 1)",
                         scenario.material)
    names = [f.name for f in dc.fields(PneumaticConstants)]
    for key, value in scenario.air_constants.items():
        if key not in names:
            raise InputError(f"scenario air_constants.{key}", "one of the air-law constants "
                             + ", ".join(names), detail="unknown constant")
        lo, hi, lo_open = AIR_CONSTANT_RANGES.get(key, (0.0, math.inf, True))
        if not (math.isfinite(value) and (lo < value if lo_open else lo <= value) and value <= hi):
            raise InputError(f"scenario air_constants.{key}",
                             f"a number in {'(' if lo_open else '['}{lo:g}, {hi:g}]", value)
    c = scenario.air()
    if not c.inner_radius_m < c.face_radius_m:
        raise InputError("scenario air_constants.inner_radius_m",
                         f"a radius below the face's ({c.face_radius_m:g} m)", c.inner_radius_m)
    length = scenario.strip_length_m
    if not (length == 0 or LENGTH_RANGE_M[0] <= length <= LENGTH_RANGE_M[1]):
        raise InputError("scenario strip_length_m", f"0 (the material's) or a length in "
                         f"[{LENGTH_RANGE_M[0]:g}, {LENGTH_RANGE_M[1]:g}] m", length)
    # a material file that does not load fails here, naming its field
    _validate_strip_estimates(scenario, scenario.strip_material())
    _validate_settings(scenario)
    config = scenario.plant_config
    if not (math.isfinite(config.time_step) and 0 < config.time_step <= MAX_TIME_STEP_S):
        raise InputError("scenario plant_config.time_step",
                         f"a number in (0, {MAX_TIME_STEP_S:g}] s (a discrete plant)",
                         config.time_step)
    _validate_contact(scenario)
    _check_range("scenario random_seed", scenario.random_seed, SEED_RANGE, "")
    if not scenario.directives:
        raise InputError("scenario directives", "at least one directives file")
    return scenario


def _load_checked(data: Any, defaults: Scenario, where: str) -> Scenario:
    if data is None:
        return defaults
    _check(data, Scenario, "")
    try:
        return yaml_load_typed(schema=Scenario, data=yaml.safe_dump(data), defaults=defaults)
    except (RuntimeError, ValueError, TypeError) as err:  # anything the pre-check missed
        raise InputError(where, "fields matching the Scenario schema",
                         detail=str(err).splitlines()[0]) from None


def load_scenario(
    *, filename: str | Path | None = None, name: str = "default", text: str | None = None
) -> Scenario:
    """Loads scenario ``name`` from ``filename`` (default: the shipped file), then ``text``.

    Args:
        filename: a YAML file mapping scenario names to scenarios, or one resolved scenario
            (``save_resolved``'s ``*.scenario.yaml``: then ``name`` is not used).
        name: which scenario of the file.
        text: YAML overriding any fields of it (e.g. ``"{gripper: G1, placement: {x_m: 0.6}}"``).

    Raises:
        InputError: an unreadable file, broken YAML, an unknown scenario name or field, a value
            of the wrong type or out of range. The message names the field.
    """
    path = Path(filename) if filename is not None else SCENARIOS_FILE
    try:
        raw = parse_yaml(path.read_text(encoding="utf-8"), f"scenario file {path.name}")
    except OSError as err:
        raise InputError("--scenario", "a readable YAML file", str(path),
                         detail=err.strerror or type(err).__name__) from None
    if not isinstance(raw, dict):
        raise InputError(f"scenario file {path.name}", "a mapping of scenario names to scenarios",
                         type(raw).__name__)
    if is_resolved(raw):
        scenario = _load_checked(raw, Scenario(), f"scenario file {path.name}")
    elif name not in raw:
        raise InputError("--scenario-name", "one of " + ", ".join(map(str, raw)), name)
    else:
        scenario = _load_checked(raw[name], Scenario(), f"scenario {name}")
    if text:
        scenario = _load_checked(parse_yaml(text, "--scenario-text"), scenario, "--scenario-text")
    return validate(scenario)


def is_resolved(raw: dict) -> bool:
    """Whether a loaded YAML mapping is one resolved scenario (``save_resolved``'s file: its
    keys are Scenario fields, with ``directives`` among them) rather than named scenarios."""
    names = {f.name for f in dc.fields(Scenario)}
    return "directives" in raw and set(raw) <= names


def dump(scenario: Scenario) -> str:
    """The scenario as YAML (every field, resolved)."""
    return yaml_dump_typed(scenario)


def save_resolved(scenario: Scenario, result_path: str | Path) -> Path:
    """Writes the resolved scenario next to a result: ``<result>.scenario.yaml``."""
    result_path = Path(result_path)
    target = result_path.with_name(result_path.name + ".scenario.yaml")
    return write_text(target, "# resolved dexlift scenario of " + result_path.name + "\n"
                      + dump(scenario))
