import json

import h5py
import numpy as np
import pytest

import mpsimplicit
from mpsimplicit import cases
from mpsimplicit.compare import compare_variants, roughness
from mpsimplicit.parameters import ConfigError
from mpsimplicit.pressure.weakly_compressible import tait


def test_tait_equation_of_state():
    n0 = 6.5
    assert tait(np.array([n0]), n0, 1000.0, 20.0, 7.0)[0] == 0.0
    p = tait(np.array([1.01 * n0]), n0, 1000.0, 20.0, 7.0)[0]
    assert abs(p - 1000 * 400 / 7 * (1.01**7 - 1)) < 1e-9
    # small compression: p ~ rho c0^2 (n/n0 - 1)
    assert abs(tait(np.array([1.0001 * n0]), n0, 1000.0, 20.0, 7.0)[0] - 40.0) < 0.02


@pytest.mark.parametrize("overrides,match", [
    ({"pressure": "explicit"}, "pressure"),
    ({"pressure": "weakly_compressible", "eos_gamma": 0.0}, "eos_gamma"),
    ({"pressure": "weakly_compressible", "sound_speed": 1.0}, "sound_speed"),
    ({"pressure": "weakly_compressible", "sound_speed_factor": 0.5}, "sound_speed_factor"),
])
def test_bad_input(overrides, match):
    with pytest.raises(ConfigError, match=match):
        cases.build("dam-break", **overrides)


def test_acoustic_time_step_and_sound_speed():
    model, _ = cases.build("dam-break", pressure="weakly_compressible")
    c0 = 10 * np.sqrt(2 * 9.81 * 0.292)
    assert abs(model.pressure.c0(model) - c0) < 1e-9
    assert abs(model.time_step() - 0.2 * model.l0 / c0) < 1e-15


def test_hydrostatic_weakly_compressible_holds_the_water():
    sim = mpsimplicit.run("hydrostatic", pressure="weakly_compressible", l0=0.03, t_end=0.3)
    s = sim.model.state
    f = s.kind == 0
    assert s.x[f, 1].min() > 0 and sim.steps > 1000
    floor = (s.kind == 1) & (np.abs(s.x[:, 1] + 0.015) < 1e-9)
    assert 0.7 < s.p[floor].mean() / (1000 * 9.81 * 0.3) < 1.3


def test_roughness_of_smooth_and_noisy_series():
    t = np.linspace(0, 1, 200)
    assert roughness(t) < 1e-12
    noisy = t + 0.1 * (-1.0) ** np.arange(t.size)
    assert 0.05 < roughness(noisy) < 0.1


def test_compare_report_matches_independent_recomputation(tmp_path):
    rep = compare_variants("hydrostatic", tmp_path, l0=0.03, t_end=0.1,
                           output_interval=0.02)
    data = json.loads((tmp_path / "compare.json").read_text())
    assert data == json.loads(json.dumps(rep))
    for name in ("report.md", "pressure_profile.png"):
        assert (tmp_path / name).stat().st_size > 0
    for variant in ("implicit", "weakly_compressible"):
        # pressure noise straight from the HDF5 file, with h5py and numpy only
        noises = []
        main = tmp_path / variant / "hydrostatic.h5"
        with h5py.File(main, "r") as f:
            folder = main.parent / f.attrs["frames_folder"]
            times = f["frames"]["time"]
            steps = f["diagnostics"]["dt"].size
        for k, t in enumerate(times):
            if t < 0.05 - 1e-12:
                continue
            with h5py.File(folder / f"{k:06d}.h5", "r") as g:
                fl = g["kind"][()] == 0
                err = g["p"][()][fl] - 1000 * 9.81 * (0.3 - g["x"][()][fl, 1])
            noises.append(np.std(err) / (1000 * 9.81 * 0.3))
        m = data["variants"][variant]
        assert abs(m["pressure_noise"] - np.mean(noises)) < 1e-12
        assert m["steps"] == steps
    r = data["ratios_wc_over_implicit"]
    assert r["steps"] > 1


def test_compare_dam_break_smoke(tmp_path):
    rep = compare_variants("dam-break", tmp_path, l0=0.146 / 12, t_end=0.05,
                           output_interval=0.01)
    for v in rep["variants"].values():
        assert np.isfinite(v["front_rrmse_experiment"]) and len(v["probe_p"]) >= 5
    assert (tmp_path / "front.png").exists() and (tmp_path / "probe_pressure.png").exists()
