"""The house rules of the code, checked on the source (docs/architecture.md explains them).

- Layers: every module of ``dexlift`` sits in one layer, and imports only from its own layer
  or the ones below it (function-level imports included); the module import graph has no loop.
- Small rooms: no module over ``MAX_MODULE_LINES`` lines, no function over
  ``MAX_FUNCTION_LINES`` lines.
- No private name (``_x``) imported from another module.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SUBPACKAGES = {"cell": "dexlift.cell", "planning": "dexlift.planning", "models": "dexlift.models"}
MAX_MODULE_LINES = 400
MAX_FUNCTION_LINES = 80

LAYERS: list[tuple[str, list[str]]] = [
    ("shared definitions", [
        "dexlift.planning.errors", "dexlift.planning.materials", "dexlift.planning.geometry",
        "dexlift.planning.methods", "dexlift.models", "dexlift.cell.io",
    ]),
    ("catenary and paths", [
        "dexlift.planning.catenary", "dexlift.planning.paths", "dexlift.planning.time_law",
    ]),
    ("cell model", [
        "dexlift.cell.packages", "dexlift.cell.robot", "dexlift.cell.scenario_settings",
        "dexlift.cell.scenario",
        "dexlift.cell.station", "dexlift.cell.strip", "dexlift.cell.ft_sensor",
        "dexlift.cell.air_laws", "dexlift.cell.numpy_rules", "dexlift.cell.air_kernel",
        "dexlift.cell.air_forces", "dexlift.cell.face_heights", "dexlift.cell.air_field",
        "dexlift.cell.pneumatic",
        "dexlift.cell.ik", "dexlift.cell.lift_paths", "dexlift.cell.air_use",
        "dexlift.cell.flutter_beam", "dexlift.cell.flutter",
    ]),
    ("joint planning", [
        "dexlift.planning.joint_plan", "dexlift.planning.verify", "dexlift.planning.lift_plan",
        "dexlift.planning.export", "dexlift.planning.joint_trajectory", "dexlift.planning.splines",
        "dexlift.planning.segment_kto",
    ]),
    ("simulation", [
        "dexlift.cell.rig", "dexlift.cell.breakaway", "dexlift.cell.grip_stiction",
        "dexlift.cell.grip_log",
        "dexlift.cell.carriers",
        "dexlift.cell.robot_carrier",
        "dexlift.cell.schedule", "dexlift.cell.judge", "dexlift.cell.samples",
        "dexlift.cell.parking", "dexlift.cell.kernel", "dexlift.cell.lift_result",
        "dexlift.cell.lift_sim",
        "dexlift.cell.lift_batch", "dexlift.cell.cell_sim", "dexlift.cell.calibration",
    ]),
    ("study", ["dexlift.cell.quasi_static", "dexlift.cell.study_trials",
               "dexlift.cell.pressure_study", "dexlift.cell.executors",
               "dexlift.cell.sensitivity"]),
    ("replays and plots", [
        "dexlift.cell.replay", "dexlift.cell.lift_replay", "dexlift.cell.force_plots",
        "dexlift.cell.air_plots",
        "dexlift.cell.replay_frames", "dexlift.cell.force_arrow",
        "dexlift.planning.figures",
    ]),
    ("command line", ["dexlift.cell.cli"]),
]


def _modules() -> dict[str, Path]:
    out = {}
    for folder, package in SUBPACKAGES.items():
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT / folder).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            out[".".join([package, *parts])] = path
    return out


MODULES = _modules()


def _layer(module: str) -> int:
    for i, (_, names) in enumerate(LAYERS):
        if any(module == n or module.startswith(n + ".") for n in names):
            return i
    if module in SUBPACKAGES.values():
        return -1  # a subpackage's empty __init__
    raise AssertionError(f"{module} is in no layer: add it to LAYERS (and docs/architecture.md)")


def _imports(path: Path, module: str) -> list[tuple[str, list[str]]]:
    """(imported dexlift module, names imported from it) for every import in the file."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0 \
                and node.module.startswith("dexlift"):
            names = [a.name for a in node.names]
            subs = [f"{node.module}.{n}" for n in names if f"{node.module}.{n}" in MODULES]
            if subs:
                out += [(s, []) for s in subs]
            else:
                out.append((node.module, names))
        elif isinstance(node, ast.Import):
            out += [(a.name, []) for a in node.names if a.name.startswith("dexlift")]
    return out


def test_every_module_has_a_layer():
    for module in MODULES:
        _layer(module)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_go_downwards_only(module):
    mine = _layer(module)
    for imported, _ in _imports(MODULES[module], module):
        assert imported in MODULES, f"{module} imports {imported}, which does not exist"
        theirs = _layer(imported)
        assert theirs <= mine, (f"{module} ({LAYERS[mine][0]}) imports {imported} "
                                f"({LAYERS[theirs][0]}): an upward import")


def test_no_import_loop():
    graph = {m: {i for i, _ in _imports(p, m) if i != m} for m, p in MODULES.items()}
    state: dict[str, int] = {}

    def visit(m: str, trail: list[str]) -> None:
        if state.get(m) == 2:
            return
        assert state.get(m) != 1, "import loop: " + " -> ".join([*trail, m])
        state[m] = 1
        for n in sorted(graph.get(m, ())):
            visit(n, [*trail, m])
        state[m] = 2

    for m in sorted(graph):
        visit(m, [])


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_private_name_imported_from_another_module(module):
    for imported, names in _imports(MODULES[module], module):
        private = [n for n in names if n.startswith("_") and not n.startswith("__")]
        assert not private, f"{module} imports private {private} from {imported}"


@pytest.mark.parametrize("module", sorted(MODULES))
def test_rooms_are_small(module):
    path = MODULES[module]
    text = path.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= MAX_MODULE_LINES, f"{path}: {len(text.splitlines())} lines"
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            n = node.end_lineno - node.lineno + 1  # type: ignore[operator]
            assert n <= MAX_FUNCTION_LINES, f"{path}:{node.lineno} {node.name}: {n} lines"


def test_one_method_table():
    """The methods A-D are decoded in one place (``planning/methods.py``): no other module has
    a mapping literal keyed by the method letters."""
    letters = {"A", "B", "C", "D"}
    for module, path in MODULES.items():
        if module == "dexlift.planning.methods":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Dict):
                keys = {k.value for k in node.keys if isinstance(k, ast.Constant)}
                assert not letters <= keys, f"{path}:{node.lineno} decodes the methods again"
