"""The walls between the layers, read from the import statements of every module (nothing is run).

* Nothing below the faces imports a face: the planner and everything under it never import
  ``envs/``, ``rl/``, the CLI, the API, the top-level ``agents/`` scripts or the package root
  (which imports the API).
* The training package ``rl/`` is imported by nobody but itself, the ``agents/`` scripts and the
  CLI's ``train`` and ``evaluate`` commands: ``plan()``, the env and the registry load
  policies through ``envs/policy.py``.
* ``geometry/`` and ``grid/`` import nothing from the layers above them (the problem, the
  individual, the operators, RRT* and the population, the phases, the planner ...).
* The resolver of defaults (``defaults.py``) and the policy cards it reads (``cards.py``) sit
  below the faces: neither they nor anything they import, however indirectly, is env, RL,
  experiment, CLI or API code (nor the registry of algorithms, which runs agents).
* The components that ``config.py`` assembles into ``PlannerConfig`` (the operators, RRT* and the
  other initialisers, the phases and the ablations' phases) never import the assembled
  configuration, nor anything above it: each declares its own knobs.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "habc_gym"

#: Faces: the modules a lower layer must never import (a package covers its submodules), and the
#: package root, which imports the API.
FACES = ("habc_gym.envs", "habc_gym.rl", "habc_gym.experiments", "habc_gym.cli", "habc_gym.api", "habc_gym.__main__",
         "agents")
#: Modules at the faces' level besides them, allowed to import them: the registry of algorithms
#: (its learned-policy entry runs an agent).
FACE_LEVEL = (*FACES, "habc_gym.algorithms")
#: The resolver of every face's defaults and the card reading it needs: below the faces.
RESOLVER = ("habc_gym.defaults", "habc_gym.cards")
#: The components ``config.py`` assembles (every package and module of its ``OWNERS``), and
#: what sits above them: the assembled configuration, its resolver, the planner.
COMPONENTS = ("habc_gym.operators", "habc_gym.init", "habc_gym.phases")
ASSEMBLY = ("habc_gym.config", "habc_gym.defaults", "habc_gym.cards", "habc_gym.planner", *FACE_LEVEL)
#: The modules that may import the training package: itself and the CLI (whose train and evaluate
#: commands run it; its other commands load policies through ``habc_gym.envs.policy``).
RL_USERS = ("habc_gym.rl", "habc_gym.cli")
#: What geometry/ and grid/ sit below: everything from the problem up.
ABOVE_GEOMETRY = ("habc_gym.problem", "habc_gym.objective", "habc_gym.individual", "habc_gym.operators",
                  "habc_gym.init", "habc_gym.phases", "habc_gym.planner", "habc_gym.bound", "habc_gym.config",
                  "habc_gym.budget", "habc_gym.result", "habc_gym.instances", *FACE_LEVEL)


def within(module: str, prefixes: tuple[str, ...]) -> bool:
    """``module`` is the package root, or one of ``prefixes`` or inside one of them."""
    return module == "habc_gym" or any(module == p or module.startswith(p + ".") for p in prefixes)


def module_name(path: Path) -> str:
    parts = path.relative_to(REPO).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def is_module(name: str) -> bool:
    where = REPO / Path(*name.split("."))
    return (where / "__init__.py").is_file() or where.with_suffix(".py").is_file()


def imports_of(source: str, name: str, package: bool = False) -> set[str]:
    """Every module the import statements of module ``name`` name (lazy imports inside functions
    too, relative ones resolved); ``from P import x`` names ``P.x`` when that is a module, else ``P``."""
    here = name if package else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = here.split(".")
                anchor = ".".join(parts[: len(parts) - node.level + 1])
                base = f"{anchor}.{base}" if base else anchor
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                found.add(sub if is_module(sub) else base)
    return found


def imports(path: Path) -> set[str]:
    return imports_of(path.read_text(encoding="utf-8"), module_name(path), path.name == "__init__.py")


def package_modules() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def module_path(name: str) -> Path | None:
    """The file of a package module, or None for anything else (numpy, a name inside a module)."""
    where = REPO / Path(*name.split("."))
    if (where / "__init__.py").is_file():
        return where / "__init__.py"
    return where.with_suffix(".py") if where.with_suffix(".py").is_file() else None


def imported_closure(name: str) -> set[str]:
    """Every package module that ``name`` imports, directly or through others (lazy imports too)."""
    seen: set[str] = set()
    todo = [name]
    while todo:
        path = module_path(todo.pop())
        if path is None:
            continue
        for dep in imports(path):
            if dep.startswith("habc_gym") and dep not in seen and module_path(dep) is not None:
                seen.add(dep)
                todo.append(dep)
    return seen


def test_the_import_reader_sees_every_kind_of_import() -> None:
    source = """
import numpy as np
import habc_gym.envs.spaces
from habc_gym import _paths, plan
from . import kernels
from ..grid.gridmap import GridMap

def later():
    from habc_gym.api import resolve_map
"""
    got = imports_of(source, "habc_gym.geometry.model")
    assert got == {"numpy", "habc_gym.envs.spaces", "habc_gym._paths", "habc_gym", "habc_gym.geometry.kernels",
                   "habc_gym.grid.gridmap", "habc_gym.api"}
    assert imports_of("from . import distance", "habc_gym.geometry", package=True) == {"habc_gym.geometry.distance"}
    assert within("habc_gym.envs.spaces", FACES) and within("habc_gym", FACES)
    assert not within("habc_gym.envsx", FACES) and not within("habc_gym.geometry", FACES)


BELOW_FACES = [p for p in package_modules() if not within(module_name(p), FACE_LEVEL)]
BOTTOM = [p for p in package_modules() if module_name(p).startswith(("habc_gym.geometry", "habc_gym.grid"))]


def test_the_layers_are_found() -> None:
    names = {module_name(p) for p in BELOW_FACES}
    assert {"habc_gym.planner", "habc_gym.problem", "habc_gym.geometry.kernels", "habc_gym.grid"} <= names
    assert not names & {"habc_gym", "habc_gym.api", "habc_gym.cli", "habc_gym.envs"}
    assert {"habc_gym.geometry.kernels", "habc_gym.grid.io"} <= {module_name(p) for p in BOTTOM}


@pytest.mark.parametrize("path", BELOW_FACES, ids=module_name)
def test_nothing_below_the_faces_imports_a_face(path: Path) -> None:
    bad = sorted(m for m in imports(path) if within(m, FACE_LEVEL))
    assert not bad, f"{module_name(path)} (below the faces) imports {bad}"


@pytest.mark.parametrize("path", [p for p in package_modules() if not within(module_name(p), RL_USERS)],
                         ids=module_name)
def test_nothing_but_the_training_commands_imports_rl(path: Path) -> None:
    bad = sorted(m for m in imports(path) if m == "habc_gym.rl" or m.startswith("habc_gym.rl."))
    assert not bad, f"{module_name(path)} imports the training package: {bad}"


def _functions_importing_rl(path: Path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for inner in ast.walk(node):
                if isinstance(inner, ast.ImportFrom) and (inner.module or "").startswith("habc_gym.rl"):
                    found.add(node.name)
    return found


def test_the_cli_imports_rl_only_to_run_its_training_commands() -> None:
    tree = ast.parse((PACKAGE / "cli.py").read_text(encoding="utf-8"))
    top = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
    assert not any("habc_gym.rl" in ast.unparse(n) for n in top)
    assert _functions_importing_rl(PACKAGE / "cli.py") <= {"main"}
    main = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "main")
    dispatch = next(n for n in ast.walk(main) if isinstance(n, ast.If) and "_RL_COMMANDS" in ast.unparse(n.test))
    assert all("habc_gym.rl" not in ast.unparse(n) for n in main.body if n is not dispatch)


def test_plan_and_the_env_do_not_name_the_training_package() -> None:
    """The same wall as ``grep -rn "habc_gym.rl" habc_gym/api.py habc_gym/envs``: not even a docstring."""
    files = [PACKAGE / "api.py", *sorted((PACKAGE / "envs").rglob("*.py"))]
    texts = {str(f.relative_to(REPO)): f.read_text(encoding="utf-8") for f in files}
    bad = [name for name, text in texts.items() if "habc_gym.rl" in text or "from habc_gym import rl" in text]
    assert not bad


@pytest.mark.parametrize("path", BOTTOM, ids=module_name)
def test_geometry_and_grid_import_nothing_from_above(path: Path) -> None:
    bad = sorted(m for m in imports(path) if within(m, ABOVE_GEOMETRY))
    assert not bad, f"{module_name(path)} imports {bad} from a layer above geometry/ and grid/"


def test_the_closure_follows_imports_through_other_modules() -> None:
    got = imported_closure("habc_gym.api")
    assert {"habc_gym.defaults", "habc_gym.config", "habc_gym.problem", "habc_gym.geometry.kernels"} <= got
    assert "habc_gym.envs.policy" in got  # api.plan loads a learned policy (lazily)


@pytest.mark.parametrize("name", RESOLVER)
def test_the_resolver_loads_no_env_or_rl_code(name: str) -> None:
    assert module_path(name) is not None
    bad = sorted(m for m in imported_closure(name) if within(m, FACE_LEVEL) and m != "habc_gym")
    assert not bad, f"{name} loads {bad}, which sit at the faces' level"


@pytest.mark.parametrize("path", [p for p in package_modules() if within(module_name(p), COMPONENTS)
                                  and module_name(p) != "habc_gym"], ids=module_name)
def test_a_component_never_imports_the_assembled_configuration(path: Path) -> None:
    bad = sorted(m for m in imports(path) if within(m, ASSEMBLY) and m != "habc_gym")
    assert not bad, f"{module_name(path)} (a component config.py assembles) imports {bad}"


def test_the_components_cover_what_config_assembles() -> None:
    """Every package module ``config.py`` imports is a component of :data:`COMPONENTS` or sits below them."""
    below = ("habc_gym._yaml", "habc_gym.errors", "habc_gym.objective", "habc_gym.params", "habc_gym.problem",
             "habc_gym.individual", "habc_gym.geometry", "habc_gym.grid", "habc_gym._checks", "habc_gym._paths",
             "habc_gym.budget")
    direct = {m for m in imports(PACKAGE / "config.py") if m.startswith("habc_gym.")}
    assert direct and all(within(m, COMPONENTS + below) for m in direct), sorted(direct)
    components = {module_name(p) for p in package_modules() if within(module_name(p), COMPONENTS)}
    assert "habc_gym.phases.ablations" in components
