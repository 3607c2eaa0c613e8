"""The package's structure, as docs/architecture.md draws it: layers that import only downwards, no
import cycle, and imports inside functions only for the optional dependencies, each with its
reason. Read from the source (``ast``), so these checks run nothing of floewarp."""

import ast
import collections
import sys
from pathlib import Path

import pytest

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]

#: The layers of docs/architecture.md, lowest first. A module imports only from layers below its
#: own; inside a layer only within its own subpackage (``kernels``, ``sweep``), and without cycles.
LAYERS = [
    ("facts and foundations", {"version", "paper", "schema", "status", "dispersion", "measures", "validity", "options", "hydrodynamics",
                               "device", "kernels", "kernels.waves", "kernels.sliding", "kernels.contact", "kernels.integrators",
                               "kernels.rafting", "kernels.two_disk", "kernels.chain", "kernels.chain_state",
                               "kernels.chain_sea", "kernels.chain_pair", "kernels.chain_flight", "kernels.chain_contacts",
                               "kernels.chain_rafting", "kernels.chain_clusters", "kernels.chain_statistics",
                               "kernels.precision", "kernels.build_options", "kernels.float32",
                               "kernels.float32.precision", "kernels.float32.build_options"}),
    ("physics on physics", {"pair_hydrodynamics"}),
    ("inputs and outputs", {"cases", "sea", "tables", "input_files", "measurement_files", "detection"}),
    ("engines", {"engine", "chains"}),
    ("figures", {"figures"}),
    ("applications", {"calibration", "experiments", "attenuation"}),
    ("applications of applications", {"validation", "sweep", "sweep.config", "sweep.runner", "sweep.statistics",
                                      "sweep.store"}),
    ("subcommands", {"commands", "commands.reporting", "commands.analyze", "commands.attenuate", "commands.calibrate",
                     "commands.chain", "commands.devices", "commands.simulate", "commands.sweep", "commands.validate"}),
    ("entry points", {"cli", ""}),
]
#: What the command line imports before it knows the subcommand: the flags' records and the
#: subcommands' light package (so that --help answers at once); a subcommand's module is imported
#: by ``cli.main`` when it runs.
CLI_IMPORTS = {"commands", "detection", "options"}
#: The only modules that may be imported inside a function: optional dependencies, not installed by
#: ``pip install .`` (each import names its extra or reason in a comment on its line).
OPTIONAL = {"scipy", "dask", "numba", "capytaine", "scipy_reference"}


def _modules():
    """{module name relative to floewarp ("" for the package itself): path}."""
    found = {}
    for path in sorted((ROOT / "floewarp").rglob("*.py")):
        parts = path.relative_to(ROOT / "floewarp").with_suffix("").parts
        found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    for path in sorted((ROOT / "kernels").glob("*.py")):
        found["kernels" if path.stem == "__init__" else f"kernels.{path.stem}"] = path
    return found


def _imports(name, path, modules):
    """(target module, line, inside a function) of each import of floewarp's own modules in ``path``."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []

    def visit(node, in_function):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.ImportFrom) and child.level:
                base = package.split(".") if package else []
                base = base[:len(base) - (child.level - 1)]
                module = ".".join(base + ([child.module] if child.module else []))
                for alias in child.names:
                    target = f"{module}.{alias.name}".lstrip(".")
                    target = target if target in modules else module
                    if target in modules and target != name:
                        found.append((target, child.lineno, in_function))
            visit(child, in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)))

    visit(ast.parse(path.read_text()), False)
    return found


def _layer_of(name):
    for rank, (_, members) in enumerate(LAYERS):
        if name in members:
            return rank
    raise AssertionError(f"module floewarp.{name} is in no layer of docs/architecture.md: add it to LAYERS")


def test_every_import_goes_down_the_layers_and_none_closes_a_cycle():
    """Each module imports from lower layers only (or within its own subpackage), and the import
    graph of the package, imports inside functions included, has no cycle."""
    modules = _modules()
    graph = collections.defaultdict(set)
    wrong = []
    for name, path in modules.items():
        for target, line, _ in _imports(name, path, modules):
            graph[name].add(target)
            same_package = name.split(".")[0] == target.split(".")[0] and "." in name + target
            if _layer_of(target) > _layer_of(name) or (_layer_of(target) == _layer_of(name) and not same_package):
                wrong.append(f"floewarp.{name}:{line} imports floewarp.{target} ({LAYERS[_layer_of(target)][0]})")
    assert not wrong, "imports against the layering:\n" + "\n".join(wrong)

    state = {}

    def cycle_from(node, trail):
        state[node] = "open"
        for target in graph[node]:
            if state.get(target) == "open":
                return trail + [node, target]
            if target not in state:
                found = cycle_from(target, trail + [node])
                if found:
                    return found
        state[node] = "done"
        return None

    for name in modules:
        if name not in state:
            cycle = cycle_from(name, [])
            assert cycle is None, "import cycle: " + " -> ".join(f"floewarp.{m}" for m in cycle)


@pytest.mark.parametrize("folder", ["floewarp", "kernels", "studies"])
def test_imports_inside_functions_are_optional_dependencies_with_a_reason(folder):
    """An import inside a function hides a dependency (and once hid three import cycles): the only
    ones left are of optional packages, each with a comment on its line saying why."""
    offending = []
    for path in sorted((ROOT / folder).rglob("*.py")):
        lines = path.read_text().splitlines()

        def visit(node, in_function):
            for child in ast.iter_child_nodes(node):
                if isinstance(child, (ast.Import, ast.ImportFrom)) and in_function:
                    names = [child.module or ""] if isinstance(child, ast.ImportFrom) else [a.name for a in child.names]
                    optional = all(n.split(".")[0] in OPTIONAL for n in names) and not getattr(child, "level", 0)
                    if not optional or "#" not in lines[child.lineno - 1]:
                        offending.append(f"{path.relative_to(ROOT)}:{child.lineno}: {lines[child.lineno - 1].strip()}")
                visit(child, in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)))

        visit(ast.parse("\n".join(lines)), False)
    assert not offending, "imports inside functions:\n" + "\n".join(offending)


def test_the_command_line_imports_a_subcommand_only_to_run_it():
    """floewarp.cli imports, at its top, only the flags' records (options, detection) and the light
    commands package; floewarp.commands itself imports nothing of floewarp. Run-time imports
    (importlib) happen in two places only: the package's PEP 562 lazy names and cli.main, which
    imports the subcommand it runs. Every subcommand has its module."""
    modules = _modules()
    assert {target for target, _, _ in _imports("cli", modules["cli"], modules)} <= CLI_IMPORTS
    assert not _imports("commands", modules["commands"], modules)
    dynamic = []
    for name, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Attribute) and node.attr == "import_module":
                dynamic.append(name)
    assert sorted(dynamic) == ["", "", "cli", "cli"], dynamic  # __getattr__: a name and a submodule
    from floewarp.cli import build_parser

    subcommands = build_parser()._subparsers._group_actions[0].choices
    assert {f"commands.{name}" for name in subcommands} <= set(modules)


def test_every_subpackage_is_installed():
    """Each folder of floewarp/ with an __init__.py is a package pyproject.toml installs: a new
    subpackage missing there imports in an editable checkout and fails on `pip install .`."""
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {"floewarp." + ".".join(path.parent.relative_to(ROOT / "floewarp").parts)
             for path in (ROOT / "floewarp").rglob("__init__.py")}
    found = {name.rstrip(".") for name in found}
    assert found <= listed, sorted(found - listed)


def test_every_mutation_still_finds_its_line():
    """studies/mutation_check.py applies each mutation by replacing a line that must occur exactly
    once in its file: a change to that line (a rename, a split module) leaves the mutation unable
    to run, so the check it stands for would quietly stop. Each one still finds its line, and
    names tests that exist."""
    sys.path.insert(0, str(ROOT / "studies"))
    from mutation_check import MUTATIONS

    stale = [(m.name, m.path) for m in MUTATIONS if (ROOT / m.path).read_text().count(m.old) != 1]
    assert not stale, stale
    missing = sorted({test.split("::")[0] for m in MUTATIONS for test in m.tests
                      if not (ROOT / test.split("::")[0]).exists()})
    assert not missing, missing
    assert len({m.name for m in MUTATIONS}) == len(MUTATIONS)
