"""The layers of app/ (pyproject.toml's import-linter contracts) hold, and no module of app/
imports itself back through others: the layers are a stack, and no import goes round a circle."""

from __future__ import annotations

import ast

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from conftest import ROOT

APP = ROOT / "app"
CONTRACTS = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
# Imports the layers contract lets through while another branch removes them: the circle
# check allows the same ones, and nothing more.
IGNORED = {tuple(part.strip() for part in line.split("->"))
           for contract in CONTRACTS["contracts"] for line in contract.get("ignore_imports", ())}


def test_the_import_linter_contracts_are_kept():
    from importlinter.cli import lint_imports  # the dev extra (make setup installs it)

    assert lint_imports(config_filename=str(ROOT / "pyproject.toml"), no_cache=True,
                        no_logo=True) == 0, "a layer imports from one above it (see above)"


def module_names() -> dict[str, ast.Module]:
    """Every module of app/ by dotted name, parsed."""
    modules = {}
    for path in sorted(APP.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        modules[name] = ast.parse(path.read_text(), str(path))
    return modules


def imports(name: str, tree: ast.Module, known) -> set[str]:
    """The modules of app/ that `name` imports, anywhere in it (a function's import runs as
    surely as the file's, only later); `if TYPE_CHECKING:` blocks aside."""
    checking_only = {id(node) for block in ast.walk(tree) if isinstance(block, ast.If)
                     and "TYPE_CHECKING" in ast.unparse(block.test)
                     for node in ast.walk(block)}
    found = set()
    for node in ast.walk(tree):
        if id(node) in checking_only:
            continue
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            targets = [f"{node.module}.{alias.name}" for alias in node.names]
            targets = [t if t in known else node.module for t in targets]
        else:
            continue
        for target in targets:
            while target and target not in known:  # a name in a module: the module
                target = target.rpartition(".")[0]
            if target and target != name and (name, target) not in IGNORED:
                found.add(target)
    return found


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import circles of `graph`: each a path that comes back to where it started
    (depth-first search; one circle per back edge met)."""
    found, state, path = [], {}, []

    def visit(module):
        state[module], path[len(path):] = "open", [module]
        for target in sorted(graph[module]):
            if state.get(target) == "open":
                found.append(path[path.index(target):] + [target])
            elif target not in state:
                visit(target)
        state[module] = "done"
        path.pop()

    for module in sorted(graph):
        if module not in state:
            visit(module)
    return found


def test_no_module_of_app_imports_itself_back():
    modules = module_names()
    graph = {name: imports(name, tree, modules) for name, tree in modules.items()}
    assert circles(graph) == [], "import circles: " + "; ".join(
        " -> ".join(circle) for circle in circles(graph))


def test_the_circle_check_finds_a_circle():
    """The search itself: a graph with a circle three long, and one without."""
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == [["a", "b", "c", "a"]]
    assert circles({"a": {"b", "c"}, "b": {"c"}, "c": set()}) == []
