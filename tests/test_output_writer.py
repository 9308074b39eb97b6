"""The output writer's crash safety and flat cost (#37): the main file NAME.h5 is one of two
copies, appended in turn, so a kill while appending cannot break the file a reader opens."""
import os
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

import mpsimplicit
from mpsimplicit import Simulation, cases, read
from mpsimplicit.io import HDF5Writer
from mpsimplicit.io.checkpoint import read_checkpoint
from mpsimplicit.particles import fluid_block


def _writer(tmp_path, frames=3, steps_per_frame=4):
    state = fluid_block([0.05, 0.05], 0.01)
    w = HDF5Writer(tmp_path / "w.h5", {"l0": 0.01}, "model", 2, "test")
    step = 0
    for _ in range(frames):
        for _ in range(steps_per_frame):
            step += 1
            w.log(time=1e-3 * step, dt=1e-3, cg_iterations=step, cg_residual=1e-9,
                  cg_converged=1, n_unknowns=state.n, n_surface=0, n_particles=state.n,
                  removed=0)
        w.frame(step, 1e-3 * step, state)
    return w, state


def test_main_file_survives_a_torn_append(tmp_path):
    """A copy broken mid-append (here: cut to half its length, as a kill during its write
    could leave it) is never the file NAME.h5 names; NAME.h5 opens with every complete
    frame, and a resume rebuilds both copies from it."""
    w, state = _writer(tmp_path)
    main = tmp_path / "w.h5"
    assert main.stat().st_nlink == 2                      # NAME.h5 is one of the copies
    other = next(c for c in w.copies if not os.path.samefile(c, main))
    with open(other, "r+b") as fh:
        fh.truncate(other.stat().st_size // 2)
    res = read(main)
    assert len(res) == 3 and res.diagnostics["cg_iterations"].tolist() == list(range(1, 13))
    w2 = HDF5Writer.resume(main, frames=2, diagnostics=8, probe_samples=0)
    w2.frame(99, 0.099, state)
    w2.close()
    res = read(main)
    assert res.times.tolist() == [0.004, 0.008, 0.099]
    assert res.diagnostics["cg_iterations"].tolist() == list(range(1, 9))
    assert [fr.step for fr in res] == [4, 8, 99]
    assert main.stat().st_nlink == 1 and not any(c.exists() for c in w2.copies)
    assert len(ET.parse(main.with_suffix(".xdmf")).getroot().findall(".//Time")) == 3


def _log(w, step, n=1):
    w.log(time=1e-3 * step, dt=1e-3, cg_iterations=step, cg_residual=1e-9, cg_converged=1,
          n_unknowns=n, n_surface=0, n_particles=n, removed=0)


def test_a_commit_that_fails_part_way_loses_nothing(tmp_path, monkeypatch):
    """An error inside a commit, after the copy was resized and before its rows were
    written (as a second Ctrl-C or a full disk could leave it), then the close that
    follows: NAME.h5 holds every row exactly once, no zero-filled rows."""
    from mpsimplicit.io import writer as W
    w, state = _writer(tmp_path)                            # 12 steps, 3 frames
    real = W._append
    calls = {"n": 0}

    def torn(ds, rows):
        calls["n"] += 1
        if calls["n"] == 2 and len(rows):                   # mid-commit
            ds.resize(ds.shape[0] + len(rows), axis=0)
            raise KeyboardInterrupt
        return real(ds, rows)

    for step in (13, 14):
        _log(w, step, state.n)
    monkeypatch.setattr(W, "_append", torn)
    with pytest.raises(KeyboardInterrupt):
        w.frame(14, 0.014, state)
    monkeypatch.setattr(W, "_append", real)
    _log(w, 15, state.n)
    w.close("interrupted: SIGINT")
    res = read(tmp_path / "w.h5")
    assert res.diagnostics["cg_iterations"].tolist() == list(range(1, 16))
    assert [fr.step for fr in res] == [4, 8, 12, 14]
    assert res.times.tolist() == [0.004, 0.008, 0.012, 0.014]


def test_a_kill_during_resume_keeps_the_frames_it_lists(tmp_path, monkeypatch):
    """A resume killed before NAME.h5 names its rebuilt copy (here: an error where it
    creates the copy) has deleted no frame file NAME.h5 still lists."""
    from mpsimplicit.io import writer as W
    _writer(tmp_path, frames=4)

    def killed(*args, **kwargs):
        raise OSError("killed")

    monkeypatch.setattr(W, "_create", killed)
    with pytest.raises(OSError):
        HDF5Writer.resume(tmp_path / "w.h5", frames=2, diagnostics=8, probe_samples=0)
    monkeypatch.undo()
    res = read(tmp_path / "w.h5")
    assert len(res) == 4 and [fr.step for fr in res] == [4, 8, 12, 16]


def test_commits_alternate_copies_and_lag_by_one(tmp_path):
    """Each commit appends to the copy NAME.h5 does not name, then names it; the other copy
    holds the previous commit until the next one, so both stay complete files."""
    w, state = _writer(tmp_path, frames=1)
    main = tmp_path / "w.h5"
    before = next(c for c in w.copies if os.path.samefile(c, main))
    w.frame(5, 0.005, state)
    after = next(c for c in w.copies if os.path.samefile(c, main))
    assert after != before
    with h5py.File(before, "r") as f:
        assert f["frames"].shape == (1,)                   # one commit behind
    with h5py.File(after, "r") as f:
        assert f["frames"].shape == (2,) and f["frames"]["step"].tolist() == [4, 5]


def test_without_hard_links_the_main_file_is_a_copy(tmp_path, monkeypatch):
    def refuse(*_):
        raise OSError("hard links not supported")

    monkeypatch.setattr(os, "link", refuse)
    w, _ = _writer(tmp_path)
    w.close()
    res = read(tmp_path / "w.h5")
    assert len(res) == 3 and res.diagnostics["time"].size == 12


def _written() -> int:
    """Bytes this process has passed to write calls so far (Linux)."""
    with open("/proc/self/io") as fh:
        return next(int(ln.split()[1]) for ln in fh if ln.startswith("wchar"))


@pytest.mark.skipif(not os.path.exists("/proc/self/io"), reason="needs Linux's /proc")
def test_bytes_per_commit_do_not_grow_with_the_run(tmp_path):
    """A commit writes the same bytes early and late in a run of 400 commits (the rows it
    adds, and the chunks and index entries they touch), not the file so far."""
    w = HDF5Writer(tmp_path / "w.h5", {}, "model", 2, "test")
    sizes, step = [_written()], 0
    for _ in range(400):
        for _ in range(50):
            step += 1
            w.log(time=step, dt=1.0, cg_iterations=3, cg_residual=0.0, cg_converged=1,
                  n_unknowns=1, n_surface=0, n_particles=1, removed=0)
        w.flush()
        sizes.append(_written())
    per_commit = np.diff(sizes).reshape(4, -1).mean(axis=1)
    assert per_commit.max() / per_commit.min() - 1.0 < 0.05, per_commit
    # the file after 400 commits holds 20,000 rows (900 kB): a commit writes far less
    assert per_commit.max() < 40_000, per_commit


def test_killed_checkpoint_write_keeps_the_previous_checkpoint(tmp_path, monkeypatch):
    """A checkpoint is written under a temporary name: an error while writing it (as a
    kill would leave it) keeps the previous one usable for a restart."""
    model, config = cases.build("hydrostatic", l0=0.05, t_end=0.02, output_interval=0.01)
    sim = Simulation(model, 0.02, 0.01, path=tmp_path / "h.h5", case="hydrostatic",
                     config=config).run()
    ck = tmp_path / "h.checkpoint.h5"
    steps = read_checkpoint(ck).steps

    def torn(*args, **kwargs):
        raise OSError("killed while writing")

    monkeypatch.setattr(h5py.Group, "create_dataset", torn)
    with pytest.raises(OSError):
        sim.write_checkpoint()
    monkeypatch.undo()
    assert read_checkpoint(ck).steps == steps
    again = Simulation.restart(ck, t_end=0.03).run()
    assert again.steps > steps and read(tmp_path / "h.h5").status == "finished"


def test_version_2_file_reads():
    """The shipped format-2 output (tests/data) reads as before (its restart into a
    version 3 file is test_usability's format-1 checkpoint test)."""
    from pathlib import Path
    src = Path(__file__).parent / "data" / "format1_open_channel" / "open_channel.h5"
    res = read(src)
    assert res.format_version == 2 and len(res) >= 1
    with h5py.File(src, "r") as f:
        assert np.array_equal(res.diagnostics["dt"], f["diagnostics/dt"][()])
        assert np.array_equal(res.probes["time"], f["probes/time"][()])
    assert mpsimplicit.io.hdf5.FORMAT_VERSION == 3
