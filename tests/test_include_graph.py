"""The C++ headers' #include graph (cpp/include/cdpr and cpp/src): no cycle, and the folders
flow one way, core -> model -> kinematics -> tension -> tda -> sim (docs/architecture.md): a file
includes headers of its own folder or of folders before it, never after."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "cpp"
INCLUDE = ROOT / "include"
LAYERS = ["core", "model", "kinematics", "tension", "tda", "workspace", "sim"]
_INCLUDE = re.compile(r'^\s*#\s*include\s+"(cdpr/[^"]+)"', re.M)


def _includes(path: Path) -> list[str]:
    return _INCLUDE.findall(path.read_text())


def _layer(name: str) -> int:
    """The layer of a header named cdpr/<folder>/...; its folder must be one of LAYERS."""
    folder = name.split("/")[1]
    assert folder in LAYERS, f"{name}: not in a layer folder ({', '.join(LAYERS)})"
    return LAYERS.index(folder)


def _graph() -> dict[str, list[str]]:
    return {str(h.relative_to(INCLUDE)): _includes(h) for h in sorted(INCLUDE.rglob("*.hpp"))}


def test_every_included_header_exists():
    graph = _graph()
    sources = [*INCLUDE.rglob("*.hpp"), *(ROOT / "src").rglob("*.cpp")]
    missing = [(str(f.relative_to(ROOT)), i) for f in sources for i in _includes(f) if i not in graph]
    assert not missing, missing


def test_no_include_cycle():
    graph = _graph()
    state: dict[str, int] = {}  # 1: on the current path, 2: done

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in graph.get(node, []):
            if state.get(nxt) == 1:
                cycle = path[path.index(nxt):] + [nxt] if nxt in path else [node, nxt]
                raise AssertionError("include cycle: " + " -> ".join(cycle))
            if nxt not in state:
                visit(nxt, path + [nxt])
        state[node] = 2

    for node in graph:
        if node not in state:
            visit(node, [node])


def test_folders_flow_one_way():
    backwards = []
    for folder in ("include/cdpr", "src"):
        for f in sorted((ROOT / folder).rglob("*.[hc]pp")):
            own = _layer("cdpr/" + str(f.relative_to(ROOT / folder)))
            backwards += [(str(f.relative_to(ROOT)), i) for i in _includes(f) if _layer(i) > own]
    assert not backwards, f"includes against the flow {' -> '.join(LAYERS)}: {backwards}"


def test_a_cycle_is_detected(monkeypatch):
    fake = {"cdpr/core/a.hpp": ["cdpr/core/b.hpp"], "cdpr/core/b.hpp": ["cdpr/core/a.hpp"]}
    monkeypatch.setattr(__import__(__name__), "_graph", lambda: fake)
    try:
        test_no_include_cycle()
    except AssertionError as e:
        assert "include cycle" in str(e)
    else:
        raise AssertionError("the cycle a -> b -> a was not reported")
