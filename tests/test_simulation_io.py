import h5py
import numpy as np
import pytest

import mpsimplicit
from mpsimplicit import cases
from mpsimplicit.boundaries import Outflow, wrap
from mpsimplicit.io import read
from mpsimplicit.model import BlowUpError
from mpsimplicit.physics.interface import StepContext
from mpsimplicit.simulation import Simulation


def test_run_writes_readable_file(tmp_path):
    res = mpsimplicit.run("hydrostatic", out=tmp_path, l0=0.03, t_end=0.02,
                          output_interval=0.01)
    assert res.status == "finished"
    assert len(res) >= 3 and res.times[0] == 0.0 and res.times[-1] >= 0.02 - 1e-12
    fr = res[-1]
    assert fr.x.shape[1] == 2 and fr.p.shape == (fr.x.shape[0],)
    assert set(np.unique(fr.kind)) <= {0, 1, 2}
    assert res.config["l0"] == 0.03 and res.case == "hydrostatic"
    assert res.package_version == mpsimplicit.__version__
    d = res.diagnostics
    assert d["time"].size == d["cg_iterations"].size >= 1
    assert np.all(d["cg_converged"] == 1)
    with h5py.File(tmp_path / "hydrostatic.h5") as f:   # readable without the package
        assert f["kinds"].attrs["wall"] == 1
        assert np.array_equal(f["diagnostics"]["dt"], d["dt"])
        assert f["frames"]["time"][0] == 0.0 and f["frames"].shape == (len(res),)
        folder = tmp_path / f.attrs["frames_folder"]
    n = res[0].x.shape[0]
    with h5py.File(folder / "000000.h5") as g:
        assert g["x"].attrs["unit"] == "m" and g["x"].shape[0] == n


def test_blow_up_stops_with_diagnostic_and_file_readable(tmp_path):
    model, config = cases.build("hydrostatic", l0=0.03, t_end=1.0)
    model.boundaries.domain_lo = np.array([-0.5, 0.1])    # the floor water is "outside"
    sim = Simulation(model, 1.0, 0.01, path=tmp_path / "r.h5", case="hydrostatic",
                     config=config)
    with pytest.raises(BlowUpError, match=r"step 1, t = .* left the domain"):
        sim.run()
    res = read(tmp_path / "r.h5")
    assert res.status.startswith("blow-up")
    assert len(res) == 2


def test_nan_detected():
    model, _ = cases.build("hydrostatic", l0=0.03)
    model.state.u[-1, 0] = np.nan
    with pytest.raises(BlowUpError, match="non-finite"):
        model.check_health(7, 0.5)


def test_periodic_wrap():
    x = np.array([[1.02, 0.5], [-0.01, 0.2]])
    wrap(x, np.array([1.0, 0.0]), np.zeros(2))
    assert np.allclose(x, [[0.02, 0.5], [0.99, 0.2]])


def test_outflow_removes_and_counts():
    model, _ = cases.build("dam-break", l0=0.146 / 10)
    model.boundaries.conditions = [Outflow(axis=0, position=0.1)]
    n_fluid = int((model.state.kind == 0).sum())
    ids_before = set(model.state.id.tolist())
    k = model.boundaries.after_step(StepContext(model, 1e-3))
    assert k > 0 and model.boundaries.removed == k
    assert int((model.state.kind == 0).sum()) == n_fluid - k
    assert np.all(model.state.x[model.state.kind == 0, 0] <= 0.1)
    assert set(model.state.id.tolist()) < ids_before
    src = model.state.dummy_source[model.state.kind == 2]
    assert np.all(model.state.kind[src] == 1)      # dummy links remapped to walls
    model.step(model.time_step())                  # neighbours rebuilt, runs on
