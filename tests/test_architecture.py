"""The package's shape, checked: its layers (the import-linter contracts of
pyproject.toml), short functions, and every model and boundary behind its interface."""
import ast
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "mpsimplicit"
#: the longest a function outside the compiled kernels may be, docstring included
MAX_LINES = 60


def _compiled(node) -> bool:
    return any("jit" in ast.unparse(d) for d in node.decorator_list)


def test_no_long_functions():
    long = []
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) \
                    and not _compiled(node):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_LINES:
                    long.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name} ({n})")
    assert not long, f"functions over {MAX_LINES} lines: {long}"


def test_import_layers_hold():
    """``lint-imports`` (import-linter) against the layers declared in pyproject.toml."""
    exe = shutil.which("lint-imports")
    if exe is None:
        pytest.skip("import-linter is not installed (pip install '.[test]')")
    run = subprocess.run([exe, "--config", str(ROOT / "pyproject.toml")], cwd=ROOT,
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]


def test_step_tests_no_option():
    """The step reads as the algorithm: no comparison with an option's name or a model
    class, no ``if`` on a particular model; the models and boundaries take part through
    their hooks."""
    src = (PACKAGE / "time_integration" / "semi_implicit.py").read_text()
    tree = ast.parse(src)
    for node in ast.walk(tree):
        if isinstance(node, ast.Compare):
            consts = [c for c in ast.walk(node) if isinstance(c, ast.Constant)
                      and isinstance(c.value, str)]
            assert not consts, f"line {node.lineno}: compares with {consts[0].value!r}"
        if isinstance(node, ast.Call) and ast.unparse(node.func) == "isinstance":
            raise AssertionError(f"line {node.lineno}: isinstance in the step")


def test_every_registered_model_declares_its_parameters():
    """Each registry line names a class with a NAME equal to its key and parameters of a
    known case-file group; a family's choices are its registry's names."""
    from mpsimplicit.boundaries.registry import BOUNDARIES
    from mpsimplicit.options import SOLVER
    from mpsimplicit.parameters import GROUPS
    from mpsimplicit.physics.registry import FAMILIES
    from mpsimplicit.pressure.registry import PRESSURE

    table = {p.name: p for p in SOLVER}
    for family, (registry, default, _, _) in FAMILIES.items():
        assert table[family].choices == tuple(registry) and default in registry
        for name, cls in registry.items():
            assert cls.NAME == name
            assert all(p.group in GROUPS and p.name in table for p in cls.PARAMETERS)
    assert table["pressure"].choices == tuple(PRESSURE)
    for name, cls in {**PRESSURE, **BOUNDARIES}.items():
        assert cls.NAME == name


def test_a_condition_of_the_users_own_checkpoints_under_its_class_name():
    """A condition defined outside the package (no registry line, no NAME) keeps its
    state through a checkpoint, filed under its class name."""
    import numpy as np

    from mpsimplicit import Boundaries
    from mpsimplicit.boundaries.interface import BoundaryCondition
    from mpsimplicit.particles import fluid_block

    class Tally(BoundaryCondition):
        def __init__(self):
            self.count = 0

        def checkpoint(self):
            return {"count": np.int64(self.count)}

        def restore(self, saved):
            self.count = int(saved["count"])

    first = Tally()
    first.count = 7
    saved = Boundaries([], [-1.0, -1.0], [1.0, 1.0], [first]).checkpoint()
    assert saved["Tally0_count"] == 7
    again = Tally()
    Boundaries([], [-1.0, -1.0], [1.0, 1.0], [again]).restore(saved,
                                                             fluid_block([0.1, 0.1], 0.05))
    assert again.count == 7
