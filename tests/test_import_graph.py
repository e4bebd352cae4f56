"""The import graph of the four packages is layered: crane_gym < baselines < agents < crane_lab.

A package imports only itself and the packages below it -- at module level or inside a
function alike -- so the environment library imports neither the controllers nor the agents,
and nothing imports the applications in ``crane_lab``. The check parses every ``.py`` file
with :mod:`ast` (nothing is imported), so a lazy import that never runs in the tests is
caught too."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: The packages, lowest first: each may import only those before it (and itself).
LAYERS = ("crane_gym", "baselines", "agents", "crane_lab")


def _package_of(path: Path) -> list[str]:
    """Dotted package of ``path`` (a file below ``ROOT``), as a list of names."""
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return parts[:-1]  # a module's package; for ``__init__.py``, the package it initializes


def imported_modules(source: str, path: Path) -> list[tuple[int, str, str]]:
    """``(line, module, statement)`` for each import in ``source`` (the file at ``path``):
    ``import`` and ``from ... import`` statements anywhere in the file, relative ones resolved,
    and ``importlib.import_module`` / ``__import__`` calls with a literal module name."""
    found: list[tuple[int, str, str]] = []
    for node in ast.walk(ast.parse(source, filename=str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name, ast.unparse(node)) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                package = _package_of(path)
                base = package[: len(package) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            found.append((node.lineno, module, ast.unparse(node)))
        elif isinstance(node, ast.Call) and node.args:
            func = node.func
            name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
            arg = node.args[0]
            if name in ("import_module", "__import__") and isinstance(arg, ast.Constant):
                if isinstance(arg.value, str):
                    found.append((node.lineno, arg.value, ast.unparse(node)))
    return sorted(found)


def layering_violations(package: str, files: list[Path]) -> list[str]:
    """``file:line: statement`` for each import in ``files`` (all of ``package``) of a
    package at or above ``package``'s layer other than itself."""
    forbidden = set(LAYERS[LAYERS.index(package) + 1 :])
    violations = []
    for path in files:
        for line, module, statement in imported_modules(path.read_text(encoding="utf-8"), path):
            top = module.split(".")[0]
            if top in forbidden:
                violations.append(f"{path.relative_to(ROOT)}:{line}: `{statement}` imports {top}")
    return violations


def _files(package: str) -> list[Path]:
    return sorted((ROOT / package).rglob("*.py"))


@pytest.mark.parametrize("package", LAYERS)
def test_package_imports_only_the_packages_below_it(package):
    files = _files(package)
    assert files, f"no .py files under {package}/"
    allowed = ", ".join(LAYERS[: LAYERS.index(package) + 1])
    violations = layering_violations(package, files)
    assert not violations, (
        f"{package} may import only {allowed} (layering {' < '.join(LAYERS)}):\n" + "\n".join(violations)
    )


def test_the_check_sees_lazy_relative_and_dynamic_imports(tmp_path, monkeypatch):
    monkeypatch.setattr(f"{__name__}.ROOT", tmp_path)
    source = (
        "import numpy\n"
        "from crane_gym.metrics import summarize\n"
        "def f():\n"
        "    from agents.train import train\n"
        "    import importlib\n"
        "    return importlib.import_module('crane_lab.cli')\n"
        "from ..agents import pretrained\n"
    )
    path = tmp_path / "baselines" / "sub" / "mod.py"
    path.parent.mkdir(parents=True)
    path.write_text(source)
    assert layering_violations("baselines", [path]) == [
        f"{Path('baselines/sub/mod.py')}:4: `from agents.train import train` imports agents",
        f"{Path('baselines/sub/mod.py')}:6: `importlib.import_module('crane_lab.cli')` imports crane_lab",
    ]
    # The relative import resolves inside the package (baselines.agents), not to the top level.
    assert (7, "baselines.agents", "from ..agents import pretrained") in imported_modules(source, path)
