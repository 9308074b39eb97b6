import subprocess
import sys

import pytest

from mpsimplicit import cases
from mpsimplicit.cli import main
from mpsimplicit.parameters import ConfigError


@pytest.mark.parametrize("overrides,match", [
    ({"l0": 0.0}, "l0"), ({"l0": -1}, "l0"),
    ({"re_density": 0.9}, "re_density"),
    ({"column_width": 0.7}, "column_width"),
    ({"column_height": 1.0}, "column_height"),
    ({"source": "magic"}, "source"),
    ({"bogus": 1}, "unknown parameter 'bogus'"),
    ({"t_end": "soon"}, "t_end"),
])
def test_bad_input_named(overrides, match):
    with pytest.raises(ConfigError, match=match):
        cases.build("dam-break", **overrides)


def test_unknown_case():
    with pytest.raises(ConfigError, match="unknown case"):
        cases.build("tsunami")


def test_body_force_dimension_checked():
    with pytest.raises(ConfigError, match="body_force"):
        cases.build("dam-break", body_force=[0, 0, -9.81])


def test_derived_values_conflict_or_not():
    """A case's geometry sets gravity along the slope: another gravity is refused, the
    parameter's default (what a configuration written out in full holds) is not."""
    sloped = cases.configure("incline")["body_force"]
    assert sloped[0] > 1.0
    assert cases.configure("incline", {"body_force": [0.0, -9.81]})["body_force"] == sloped
    with pytest.raises(ConfigError, match="conflicts with case 'incline'"):
        cases.configure("incline", {"body_force": [0.0, -5.0]})
    zones = cases.configure("porous_channel")["porous_zones"]
    assert zones and cases.configure("porous_channel", {"porous_zones": []})[
        "porous_zones"] == zones


@pytest.mark.parametrize("argv", [
    ["run", "dam-break", "--out", "OUT", "--set", "l0=-1"],
    ["run", "nope", "--out", "OUT"],
    ["run", "dam-break", "--out", "OUT", "--set", "l0"],
    ["run", "dam-break", "--out", "OUT", "--set", "colour=blue"],
])
def test_cli_exit_2_one_line(argv, tmp_path):
    argv = [a if a != "OUT" else str(tmp_path) for a in argv]
    p = subprocess.run([sys.executable, "-m", "mpsimplicit", *argv], capture_output=True,
                       text=True)
    assert p.returncode == 2
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("mpsimplicit: error:")
    assert "Traceback" not in p.stderr


def test_cli_list(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "dam-break" in out and "hydrostatic" in out
    assert main(["list", "dam-break"]) == 0
    assert "column_width" in capsys.readouterr().out


def test_parameter_docs_in_sync():
    """docs/parameters.md is generated; regenerate with
    `python -m mpsimplicit.reference > docs/parameters.md`."""
    from pathlib import Path

    from mpsimplicit.reference import markdown

    doc = Path(__file__).resolve().parent.parent / "docs" / "parameters.md"
    assert doc.read_text() == markdown()


def test_model_rejects_unknown_solver_key():
    from mpsimplicit.model import Model

    model, _ = cases.build("hydrostatic", l0=0.05)
    with pytest.raises(ConfigError, match="unknown parameter 'l00'"):
        Model(model.state, model.boundaries, {"l00": 0.01})
