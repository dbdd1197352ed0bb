"""Every public function of the package has a numpy-style docstring: a Parameters section when it
takes parameters, a Returns section when it returns something, and an Examples section with at
least one doctest line (test_docs runs the examples).

Checked: the functions (and classes) reachable from the public modules' ``__all__`` (their public
names when there is none) and the public methods of the main classes. Properties are exempt;
exception classes and plain result dataclasses need no Examples. (Raises sections are written
where a body raises; that is for a reader of the code to judge, not checked here.)
"""

import dataclasses
import importlib
import inspect
import re

MODULES = ["cdpr", "cdpr.analysis", "cdpr.studies", "cdpr.plots", "cdpr.io", "cdpr.mujoco", "cdpr.sim.trajectory",
           "cdpr.sim.tuning", "cdpr.explore", "cdpr.model.patterns", "cdpr.model.pose"]
CLASSES = ["cdpr.Robot", "cdpr.TensionDistribution", "cdpr.studies.Study", "cdpr.analysis.Workspace",
           "cdpr.sim.result.SimulationResult"]
# Plain result dataclasses: what a function returns, built by the package, not by its callers.
RESULTS = {"cdpr.analysis.boundary.Boundary", "cdpr.analysis.workspace.Workspace",
           "cdpr.model.robot.ForwardGeometryResult", "cdpr._core.ControllerOutput",
           "cdpr.sim.path_check.PathCheck", "cdpr.sim.result.Event", "cdpr.sim.tuning.ZieglerNichols",
           "cdpr.studies.run.StudyResult", "cdpr.tension.results.FeasibleSet",
           "cdpr.tension.results.PathSolution", "cdpr.tension.results.SotdaCandidates",
           "cdpr.tension.results.SotdaDetails", "cdpr.tension.results.TdaSolution"}


def sections(doc: str) -> dict[str, str]:
    """The numpy-style sections of a docstring (a title line underlined with dashes), by title."""
    lines = doc.splitlines()
    starts = [(i, lines[i].strip()) for i in range(len(lines) - 1)
              if lines[i].strip() and re.fullmatch(r"-{3,}", lines[i + 1].strip())
              and len(lines[i + 1].strip()) >= len(lines[i].strip())]
    out = {}
    for k, (i, title) in enumerate(starts):
        end = starts[k + 1][0] if k + 1 < len(starts) else len(lines)
        out[title] = "\n".join(lines[i + 2:end])
    return out


def _name(obj) -> str:
    return f"{obj.__module__}.{obj.__qualname__}"


def _public(module) -> list[str]:
    names = getattr(module, "__all__", None)
    if names is not None:
        return list(names)
    return [n for n, v in vars(module).items() if not n.startswith("_") and getattr(v, "__module__", None) == module.__name__]


def _methods(cls) -> list:
    out = []
    for name in dir(cls):
        if name.startswith("_") or isinstance(inspect.getattr_static(cls, name), property):
            continue
        obj = getattr(cls, name)
        if (inspect.isfunction(obj) or inspect.ismethod(obj)) and obj.__module__.startswith("cdpr"):
            out.append(obj)
    return out


def targets() -> dict[str, tuple[object, str]]:
    """Every checked function, method and class by its qualified name, with where it was reached."""
    found: dict[str, tuple[object, str]] = {}
    for module_name in MODULES:
        module = importlib.import_module(module_name)
        for name in _public(module):
            obj = getattr(module, name)
            if inspect.isfunction(obj) or inspect.isclass(obj):
                found.setdefault(_name(obj), (obj, f"{module_name}.{name}"))
    for path in CLASSES:
        module_name, class_name = path.rsplit(".", 1)
        cls = getattr(importlib.import_module(module_name), class_name)
        for method in _methods(cls):
            found.setdefault(_name(method), (method, f"{path}.{method.__name__}"))
    return found


def _takes_parameters(fn) -> bool:
    return any(p not in ("self", "cls") for p in inspect.signature(fn).parameters)


def _returns_something(fn) -> bool:
    annotation = inspect.signature(fn).return_annotation
    return annotation not in (None, "None")  # (unannotated: counted as returning something)


def required(obj) -> list[str]:
    """The sections ``obj``'s docstring must have."""
    if inspect.isclass(obj):
        exempt = issubclass(obj, BaseException) or _name(obj) in RESULTS
        own_init = "__init__" in vars(obj) or dataclasses.is_dataclass(obj)
        need = ["Parameters"] if own_init and not _name(obj) in RESULTS and _takes_parameters(obj) else []
        return need if exempt else need + ["Examples"]
    need = ["Parameters"] if _takes_parameters(obj) else []
    if _returns_something(obj):
        need.append("Returns")
    return need + ["Examples"]


def missing(obj) -> list[str]:
    found = sections(inspect.getdoc(obj) or "")
    out = [s for s in required(obj) if s not in found]
    if "Examples" in found and not re.search(r"^\s*>>> ", found["Examples"], flags=re.M):
        out.append("Examples (no '>>> ' line)")
    return out


def test_section_parsing():
    doc = "Title.\n\nReturns the figure.\n\nParameters\n----------\nx : int\n\nExamples\n--------\n>>> 1\n1\n"
    found = sections(doc)
    assert list(found) == ["Parameters", "Examples"] and found["Parameters"].strip() == "x : int"


def test_the_checked_functions_are_the_public_ones():
    names = set(targets())
    for name in ("cdpr.tension.solve.solve", "cdpr.model.robot.Robot.replace", "cdpr.model.patterns.dof",
                 "cdpr.sim.result.SimulationResult.to_csv", "cdpr.studies.config.Study.fingerprint",
                 "cdpr.plots.workspace_cloud", "cdpr.mujoco.to_mjcf", "cdpr.explore.api.Explorer"):
        assert name in names
    assert not any(n.rsplit(".", 1)[-1].startswith("_") for n in names)
    assert "cdpr.sim.result.SimulationResult.n_ticks" not in names  # a property
    assert len(names) >= 100


def test_every_public_function_has_a_numpy_docstring():
    problems = [f"{name} (as {where}): missing {', '.join(gaps)}"
                for name, (obj, where) in sorted(targets().items()) if (gaps := missing(obj))]
    assert not problems, f"{len(problems)} docstrings lack sections:\n" + "\n".join(problems)
