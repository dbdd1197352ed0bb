"""The package's shape (docs/architecture.md): imports flow one way (model -> tension -> sim ->
plots, cli, reproduce), `import cdpr` loads neither matplotlib nor mujoco, and the package's
public modules import under their short names."""

import ast
import importlib
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import cdpr

PACKAGE = Path(cdpr.__file__).resolve().parent


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    modules = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    modules["cdpr._core"] = Path(cdpr._core.__file__)  # the compiled core: imports nothing of the package
    return modules


def import_graph() -> dict[str, set[str]]:
    """Module -> the package's modules it imports, at any depth of the file (a function's lazy
    import counts)."""
    modules = _modules()
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        if path.suffix != ".py":
            graph[name] = set()
            continue
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        edges = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, (ast.Import, ast.ImportFrom)):
                continue
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                base = node.module or ""
                if node.level:  # relative: from . import x, from .y import z
                    base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
            edges |= {t for t in targets if t in modules and t != name}
        graph[name] = edges
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(u: str) -> list[str] | None:
        state[u] = 1
        stack.append(u)
        for v in sorted(graph[u]):
            if state.get(v) == 1:
                return stack[stack.index(v):] + [v]
            if v not in state and (found := visit(v)):
                return found
        stack.pop()
        state[u] = 2
        return None

    for u in sorted(graph):
        if u not in state and (found := visit(u)):
            return found
    return None


def test_the_import_graph_has_no_cycle():
    graph = import_graph()
    assert len(graph) > 20 and "cdpr.tension.solve" in graph["cdpr.sim.settings"]  # the graph is read at all
    assert _cycle(graph) is None, " -> ".join(_cycle(graph))


def test_the_cycle_check_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


LAYERS = ["cdpr._core", "cdpr._checks", "cdpr.model", "cdpr.tension", "cdpr.analysis", "cdpr.sim", "cdpr.studies"]


def _layer(module: str) -> int | None:
    for k, prefix in enumerate(LAYERS):
        if module == prefix or module.startswith(prefix + "."):
            return k
    return None


def test_imports_flow_down_the_layers():
    """model imports no tension or sim module, tension no sim module (the core below all)."""
    upward = [(a, b) for a, deps in import_graph().items() for b in deps
              if _layer(a) is not None and _layer(b) is not None and _layer(b) > _layer(a)]
    assert upward == []


def test_io_imports_only_the_model():
    """cdpr.io (importers and the YAML writer) sits beside tension, on the model alone."""
    graph = import_graph()
    io = {a: deps for a, deps in graph.items() if a == "cdpr.io" or a.startswith("cdpr.io.")}
    assert "cdpr.io.caspr" in io
    allowed = ("cdpr._core", "cdpr._checks", "cdpr.model", "cdpr.io")
    outside = [(a, b) for a, deps in io.items() for b in deps
               if not any(b == p or b.startswith(p + ".") for p in allowed)]
    assert outside == []


def test_import_cdpr_loads_neither_matplotlib_nor_mujoco():
    code = "import sys, cdpr; print(sorted(m for m in ('matplotlib', 'mujoco') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"  # (an editable install may print its rebuild first)


def test_public_modules_import_under_their_short_names():
    # cdpr.trajectory, cdpr.patterns and cdpr.tuning are the package's attributes and import
    # statements' modules alike, without a warning; the layout's old paths are gone (0.2.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        from cdpr.trajectory import line
        from cdpr.patterns import rows
        from cdpr.tuning import __name__ as tuning_name
    assert line is cdpr.trajectory.line and rows is cdpr.patterns.rows and tuning_name == cdpr.tuning.__name__
    for old in ("cdpr.robot", "cdpr.sim_result", "cdpr.controller"):
        with pytest.raises(ModuleNotFoundError):
            importlib.import_module(old)
    assert not hasattr(cdpr.Robot, "feasible_polygon") and not hasattr(cdpr.TdaSolution, "dpd")


def test_the_command_line_parser_loads_neither_matplotlib_nor_xarray():
    """Every command builds the parser: it must stay light (matplotlib and xarray load only where
    a command draws a figure or runs a study)."""
    code = ("import sys, cdpr.cli; cdpr.cli.build_parser(); "
            "print(sorted(m for m in ('matplotlib', 'xarray', 'dask', 'mujoco') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"


# ---- the robot followed through simulate ------------------------------------------------------
def modules_receiving(obj, call) -> list[str]:
    """The package's modules whose functions receive ``obj`` as an argument (not as ``self``: the
    robot's own methods answer about it where it lives) while ``call()`` runs, in the order of the
    calls, a module called again straight after itself counted once."""
    visits: list[str] = []

    def profile(frame, event, arg):
        if event != "call":
            return
        module = frame.f_globals.get("__name__", "")
        if module != "cdpr" and not module.startswith("cdpr."):
            return
        code = frame.f_code
        arguments = code.co_varnames[:code.co_argcount + code.co_kwonlyargcount]
        if any(frame.f_locals.get(a) is obj for a in arguments if a != "self") and visits[-1:] != [module]:
            visits.append(module)

    previous = sys.getprofile()
    sys.setprofile(profile)
    try:
        call()
    finally:
        sys.setprofile(previous)
    return visits


def returns_to_a_module_left(visits: list[str]) -> int:
    """How many times the sequence comes back to a module it had left."""
    return sum(1 for k, module in enumerate(visits) if module in visits[:k])


def test_the_return_count_counts_returns():
    assert returns_to_a_module_left([]) == 0
    assert returns_to_a_module_left(["a", "b", "c"]) == 0
    assert returns_to_a_module_left(["a", "b", "a", "c", "b", "a"]) == 3


def test_the_tracer_sees_the_modules_a_robot_passes():
    """Two solves through cdpr.solve (tension/solve.py) with a model call between them: the robot
    goes tension -> model -> tension, one return."""
    robot = cdpr.load_robot("rowc")
    wrench = np.zeros(6)

    def call():
        cdpr.solve(robot, robot.home_pose, wrench)
        cdpr.model.robot.checked_robot(robot)
        cdpr.solve(robot, robot.home_pose, wrench)

    visits = modules_receiving(robot, call)
    assert visits[0] == "cdpr.tension.solve" and "cdpr.model.robot" in visits
    assert returns_to_a_module_left(visits) >= 1


def test_the_robot_comes_back_to_a_module_at_most_five_times_in_simulate():
    """Issue 25's check: followed through cdpr.simulate (ROWC, a short hold, SimulationSettings),
    the robot comes back to a module it had left at most 5 times."""
    robot = cdpr.load_robot("rowc")
    path = cdpr.trajectory.hold(robot.home_pose, 0.05)
    visits = modules_receiving(robot, lambda: cdpr.simulate(robot, path, settings=cdpr.SimulationSettings()))
    assert visits[0] == "cdpr.sim.simulate"
    assert returns_to_a_module_left(visits) <= 5, visits
