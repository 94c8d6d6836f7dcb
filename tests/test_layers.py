"""The package is layered: each layer imports only the layers before it (an ast walk)."""

import ast
from pathlib import Path

import afbdsc_nlink as A

PACKAGE = Path(A.__file__).parent

#: In import order. A module belongs to the first layer whose prefix matches its dotted name
#: (relative to the package); the package's own ``__init__`` is the facade over all of them.
LAYERS: list[tuple[str, tuple[str, ...]]] = [
    (
        "base",
        (
            "errors",
            "_describe",
            "_html",
            "_log",
            "_memory",
            "_outputs",
            "_signals",
            "_validate",
            "_version",
            "progress",
            "registry",
        ),
    ),
    ("model", ("model",)),
    ("fuzzy", ("fuzzy",)),
    ("control", ("control",)),
    ("results", ("results",)),
    ("sim", ("sim",)),
    ("runs", ("scenario", "scenario_checks", "runs", "tracking")),
    ("study", ("study",)),
    ("tuning", ("tuning",)),
    ("views", ("views",)),
    ("theorem", ("theorem",)),
    ("paper", ("paper",)),
    ("cli", ("cli", "__main__")),
]

#: Imports that go up on purpose, inside a function, each a lazy view a result offers.
ALLOWED_UPWARD = {
    ("results.result", "views.meshcat"),
    ("results.result", "views.plots"),
    ("study.study", "views.study"),
}


def layer_of(dotted: str) -> int:
    for index, (_, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            if dotted == prefix or dotted.startswith(prefix + "."):
                return index
    raise AssertionError(f"module {dotted!r} is in no layer; add it to LAYERS")


def modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).with_suffix("")
        parts = list(rel.parts)
        if parts == ["__init__"]:
            continue
        is_package = parts[-1] == "__init__"
        if is_package:
            parts = parts[:-1]
        yield ".".join(parts), is_package, path


def imported(dotted: str, is_package: bool, path: Path):
    """Dotted names (relative to the package) that a module imports from the package."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = dotted.split(".") if is_package else dotted.split(".")[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level == 0:
                if node.module and node.module.startswith("afbdsc_nlink."):
                    yield node.module.removeprefix("afbdsc_nlink."), node
                continue
            base = here[: len(here) - (node.level - 1)] if node.level > 1 else here
            target = ".".join([*base, *(node.module.split(".") if node.module else [])])
            if node.module is None:  # from . import x
                for alias in node.names:
                    yield ".".join([*base, alias.name]), node
            elif target:
                yield target, node
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("afbdsc_nlink."):
                    yield alias.name.removeprefix("afbdsc_nlink."), node


def test_every_module_belongs_to_a_layer():
    for dotted, _, _ in modules():
        layer_of(dotted)


def test_each_layer_imports_only_the_layers_before_it():
    bad = []
    for dotted, is_package, path in modules():
        mine = layer_of(dotted)
        for target, node in imported(dotted, is_package, path):
            if not target or target in ("_version",):
                continue
            theirs = layer_of(target)
            if theirs > mine and (dotted, target) not in ALLOWED_UPWARD:
                bad.append(f"{dotted} (layer {LAYERS[mine][0]}) imports {target} "
                           f"(layer {LAYERS[theirs][0]}) at line {node.lineno}")  # fmt: skip
    assert not bad, "\n".join(bad)


def test_the_upward_exception_is_lazy():
    # result.animate() and .plot(), study.plot_*() import the view inside the method only.
    for dotted, _ in ALLOWED_UPWARD:
        path = PACKAGE.joinpath(*dotted.split(".")).with_suffix(".py")
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in tree.body:
            if isinstance(node, ast.ImportFrom):
                assert "views" not in (node.module or ""), f"{dotted} imports a view at top level"


def test_no_private_numpy_imports():
    for _, _, path in modules():
        text = path.read_text(encoding="utf-8")
        assert "numpy._core" not in text and "numpy.core" not in text, path


def _module_names():
    """Dotted names (relative to the package) of every module, packages included."""
    return {dotted for dotted, _, _ in modules()}


def import_graph():
    """Module -> the package's modules it imports, at module level or inside a function.

    ``from .pkg import name`` is an edge to ``pkg.name`` if that is a module, else to ``pkg``.
    Imports under ``if TYPE_CHECKING:`` are left out: they never run.
    """
    names = _module_names()
    graph: dict[str, set[str]] = {}
    for dotted, is_package, path in modules():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        skipped = {  # the lines of the `if TYPE_CHECKING:` blocks
            line
            for node in ast.walk(tree)
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
            for stmt in node.body
            for line in range(stmt.lineno, (stmt.end_lineno or stmt.lineno) + 1)
        }
        edges = graph.setdefault(dotted, set())
        for target, node in imported(dotted, is_package, path):
            if node.lineno in skipped or not target:
                continue
            while target and target not in names:  # an attribute of a module: that module
                target = target.rpartition(".")[0]
            if target and target != dotted:
                edges.add(target)
    return graph


def find_cycle(graph):
    """One import circle as a list of modules (first == last), or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node):
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return [*path[path.index(nxt) :], nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        path.pop()
        state[node] = 2
        return None

    for start in sorted(graph):
        if start not in state:
            found = visit(start)
            if found:
                return found
    return None


def test_the_cycle_finder_finds_a_function_level_circle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_no_import_circle_inside_the_package():
    # Function-level imports count: a circle there only moves the failure to call time.
    cycle = find_cycle(import_graph())
    assert cycle is None, "import circle: " + " -> ".join(cycle)
