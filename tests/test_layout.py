"""The package's shape (docs/architecture.md): imports flow one way (model -> tension -> sim ->
plots, cli, reproduce), `import cdpr` loads neither matplotlib nor mujoco, and the module paths
before this layout still import, with a DeprecationWarning."""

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
    import counts), except the lines marked "deprecated path" (a shim that goes with its release)."""
    modules = _modules()
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        if path.suffix != ".py":
            graph[name] = set()
            continue
        lines = path.read_text().splitlines()
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        edges = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, (ast.Import, ast.ImportFrom)) or "deprecated path" in lines[node.lineno - 1]:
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


def test_old_module_paths_warn_and_give_the_same_objects():
    from cdpr.model.robot import Robot
    from cdpr.sim.simulate import simulate

    with pytest.warns(DeprecationWarning, match=r"cdpr.robot is deprecated .* from cdpr.model.robot"):
        from cdpr.robot import Robot as old
    assert old is Robot
    with pytest.warns(DeprecationWarning, match="cdpr.solve is deprecated"):
        from cdpr.solve import TensionDistribution
    assert TensionDistribution is cdpr.TensionDistribution
    importlib.import_module("cdpr.simulate")  # the old module path must not replace the function
    assert cdpr.simulate is simulate
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the public module names stay, without a warning
        from cdpr.trajectory import line
        from cdpr.patterns import rows
    assert line is cdpr.trajectory.line and rows is cdpr.patterns.rows


def test_robot_feasible_set_is_deprecated_and_the_same():
    robot = cdpr.load_robot("rowc")
    w = [0.0, 12.5, 0.0, 0.0, 0.0, 0.0]
    with pytest.warns(DeprecationWarning, match=r"cdpr.feasible_polygon\(robot, pose, wrench\)"):
        old = robot.feasible_polygon(robot.home_pose, w)
    np.testing.assert_array_equal(old.vertices, cdpr.feasible_polygon(robot, robot.home_pose, w).vertices)
    with pytest.warns(DeprecationWarning, match="Robot.feasible_set is deprecated"):
        robot.feasible_set(robot.home_pose, w)


def test_renamed_python_names_warn_and_agree():
    """Python words for the paper's symbols (the C++ core keeps dpd, dwe, lam): the old names
    still work until 0.3, with a DeprecationWarning, and give the same numbers."""
    robot = cdpr.load_robot("rowc")
    w = np.array([0.0, 12.5, 0.0, 0.0, 0.0, 0.0])
    sol = cdpr.solve(robot, robot.home_pose, w, "sotda", nu=0.5, small_wrench=2 * w)
    with pytest.warns(DeprecationWarning, match="option 'dwe' is deprecated"):
        old = cdpr.solve(robot, robot.home_pose, w, "sotda", nu=0.5, dwe=2 * w)
    np.testing.assert_array_equal(old.tensions, sol.tensions)
    for name, new in (("dpd", "directional_displacement"), ("dpd_so", "directional_displacement_so"),
                      ("lam_so", "point_so"), ("lam_bary", "point_bary")):
        with pytest.warns(DeprecationWarning, match=f"TdaSolution.{name} is deprecated"):
            np.testing.assert_array_equal(getattr(sol, name), getattr(sol, new))
    with pytest.warns(DeprecationWarning, match="SotdaCandidates.dpd"):
        np.testing.assert_array_equal(sol.candidates.dpd, sol.candidates.directional_displacements)
    with pytest.raises(ValueError, match="small_wrench: given twice"), pytest.warns(DeprecationWarning):
        cdpr.solve(robot, robot.home_pose, w, "sotda", dwe=w, small_wrench=w)
    assert "small_wrench" in cdpr.method_options("sotda") and "dwe" not in cdpr.method_options("sotda")


def test_the_command_line_parser_loads_neither_matplotlib_nor_xarray():
    """Every command builds the parser: it must stay light (matplotlib and xarray load only where
    a command draws a figure or runs a study)."""
    code = ("import sys, cdpr.cli; cdpr.cli.build_parser(); "
            "print(sorted(m for m in ('matplotlib', 'xarray', 'dask', 'mujoco') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"
