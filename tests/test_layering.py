"""The package's layers (docs/developer.md): a module imports only from its own layer or those below it, and no
chain of imports leads back to where it started. The imports are read from the source (every ``import`` and
``from ... import``, at module level and inside functions; those under ``if TYPE_CHECKING:`` are annotations only,
never executed, and are left out)."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

import ae2ctl

PACKAGE = Path(ae2ctl.__file__).parent

# bottom to top; a name's layer is its first-level module or package under ae2ctl/
LAYERS: tuple[tuple[str, ...], ...] = (
    ("core",),
    ("airframe", "environment"),
    ("sim", "sensors", "control"),
    ("estimation", "guidance"),
    ("analysis",),
    ("scenarios",),
    ("studies",),
    ("batch",),
    ("cli", "api", "roles", "__init__", "__main__"),
)
LAYER_OF = {name: i for i, names in enumerate(LAYERS) for name in names}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__" and len(parts) > 1:
        parts.pop()
    return ".".join(parts)


def _is_type_checking(node: ast.AST) -> bool:
    test = getattr(node, "test", None)
    return isinstance(node, ast.If) and (
        (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING")
        or (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"))


def _imports(path: Path) -> set[str]:
    """The ae2ctl modules a file imports when it runs (a package's name for ``from package import name``
    when name is not itself a module)."""
    module = _module_name(path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if _is_type_checking(node):
            return
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("ae2ctl"))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.startswith("ae2ctl"):
                for alias in node.names:
                    as_module = f"{target}.{alias.name}"
                    found.add(as_module if _exists(as_module) else target)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(ast.parse(path.read_text()))
    found.discard(module)
    return found


def _exists(module: str) -> bool:
    relative = Path(*module.split(".")[1:])
    return (PACKAGE / relative).with_suffix(".py").exists() or (PACKAGE / relative / "__init__.py").exists()


def _graph() -> dict[str, set[str]]:
    return {_module_name(p): _imports(p) for p in sorted(PACKAGE.rglob("*.py"))}


def _layer(module: str) -> int:
    first = module.split(".")[1] if "." in module else "__init__"
    return LAYER_OF[first]


def test_every_first_level_name_has_a_layer():
    names = {p.stem if p.is_file() else p.name for p in PACKAGE.iterdir()
             if (p.suffix == ".py") or (p.is_dir() and (p / "__init__.py").exists())}
    assert names == set(LAYER_OF)


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    """Every import of a module from a layer above its own."""
    return sorted(f"{m} (layer {_layer(m)}) imports {t} (layer {_layer(t)})"
                  for m, targets in graph.items() for t in targets if t != "ae2ctl" and _layer(t) > _layer(m))


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The cycles a depth-first walk of the import graph meets (each as its chain of modules)."""
    cycles: list[list[str]] = []
    state: dict[str, int] = {}  # 1 on the current path, 2 done

    def walk(module: str, path: list[str]) -> None:
        state[module] = 1
        for target in sorted(graph.get(module, ())):
            if target not in graph:
                continue
            if state.get(target) == 1:
                cycles.append(path[path.index(target):] + [target])
            elif target not in state:
                walk(target, path + [target])
        state[module] = 2

    for module in sorted(graph):
        if module not in state:
            walk(module, [module])
    return cycles


@pytest.mark.slow
def test_no_module_imports_from_a_layer_above_its_own():
    assert upward_imports(_graph()) == []


@pytest.mark.slow
def test_no_import_cycle():
    assert import_cycles(_graph()) == []


def test_the_checks_see_an_upward_import_and_a_cycle(tmp_path, monkeypatch):
    """The checks on a package that breaks both rules: a core module importing the scenarios (inside a function),
    which import it back."""
    fake = tmp_path / "ae2ctl"
    (fake / "core").mkdir(parents=True)
    (fake / "scenarios").mkdir()
    for init in (fake / "__init__.py", fake / "core" / "__init__.py", fake / "scenarios" / "__init__.py"):
        init.write_text("")
    (fake / "core" / "types.py").write_text("def f():\n    from ..scenarios.landing import run\n")
    (fake / "scenarios" / "landing.py").write_text("from ..core.types import f\n\n\ndef run():\n    pass\n")
    monkeypatch.setattr(sys.modules[__name__], "PACKAGE", fake)
    graph = _graph()
    assert upward_imports(graph) == ["ae2ctl.core.types (layer 0) imports ae2ctl.scenarios.landing (layer 5)"]
    assert import_cycles(graph) == [["ae2ctl.core.types", "ae2ctl.scenarios.landing", "ae2ctl.core.types"]]
