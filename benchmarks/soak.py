"""Soak test of a long run's output: a still tank of a few hundred particles for 10^5 steps,
a frame every 100 steps and the probes every step.

1. One uninterrupted run, watched from outside through ``/proc``: bytes the process wrote
   (``wchar``: every ``write`` call, the frame files, the main file's appends, the XDMF,
   the log and the checkpoints), its resident memory, and the frames on disk, sampled every
   0.25 s; reported per tenth of the run's frames.
2. The same run killed with SIGKILL at random moments (``--kills`` times, each a separate
   process: the first a fresh run, the others ``mpsimplicit run --restart``), the main file
   opened with plain ``h5py`` after every kill, then restarted to the end.
3. The two outputs compared: every frame's arrays, the diagnostics and the probe samples
   must be equal bit for bit.

    python benchmarks/soak.py --out soak-results            # about 25 minutes here
    python -m pytest -m soak tests/test_soak.py             # the same, with its asserts

Prints a table and writes ``OUT/soak.json``.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np

NAME = "hydrostatic"
L0 = 0.03                       # 432 particles
DT = 1e-3                       # the case's dt_max, which sets its step (still water)


def case_file(folder: Path, steps: int, every: int, checkpoint_every: int) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "soak.toml"
    path.write_text(f"""case = "{NAME}"
[geometry]
l0 = {L0}
[time]
t_end = {steps * DT!r}
[output]
output_interval = {every * DT!r}
checkpoint_interval = {checkpoint_every * every * DT!r}
[probes]
pressure_probes = [[0.3, 0.05], [0.3, 0.15]]
level_gauges = [[0.3]]
probe_interval = 0.0
""")
    return path


def _proc(pid: int) -> tuple[int, int]:
    """(bytes written so far, resident set size in bytes) of a running process."""
    io = Path(f"/proc/{pid}/io").read_text()
    wchar = int(next(v for k, v in (ln.split(":") for ln in io.splitlines()) if k == "wchar"))
    status = Path(f"/proc/{pid}/status").read_text()
    rss = int(next(ln.split()[1] for ln in status.splitlines() if ln.startswith("VmRSS")))
    return wchar, rss * 1024


def _frames_on_disk(out: Path) -> int:
    return len(list((out / f"{NAME}.frames").glob("[0-9]*.h5")))


def _command(case: Path, out: Path, restart: bool) -> list[str]:
    if restart:
        return [sys.executable, "-m", "mpsimplicit", "run", "--restart",
                str(out / f"{NAME}.checkpoint.h5"), "--quiet"]
    return [sys.executable, "-m", "mpsimplicit", "run", str(case), "--out", str(out),
            "--quiet"]


def uninterrupted(case: Path, out: Path) -> dict:
    """The run in one process, sampled every 0.25 s: (wall, frames, bytes, rss) rows."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(_command(case, out, False), stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    samples = []
    while proc.poll() is None:
        try:
            samples.append((time.perf_counter() - t0, _frames_on_disk(out), *_proc(proc.pid)))
        except (OSError, StopIteration, ValueError):
            pass                                   # the process is ending
        time.sleep(0.25)
    err = proc.stderr.read()
    if proc.returncode != 0:
        raise RuntimeError(f"the uninterrupted run failed ({proc.returncode}): {err[-2000:]}")
    return {"wall_s": time.perf_counter() - t0, "samples": samples}


def per_tenth(samples, tenths: int = 10) -> list[dict]:
    """Bytes written, wall time and peak memory per frame in each tenth of the frames
    (from the first frame after start-up to the last sampled one)."""
    s = np.array(samples, float)
    s = s[s[:, 1] >= 1]                            # from the first frame on
    edges = np.linspace(s[0, 1], s[-1, 1], tenths + 1)
    rows = []
    for a, b in zip(edges[:-1], edges[1:]):
        i, j = np.searchsorted(s[:, 1], a), np.searchsorted(s[:, 1], b)
        j = min(j, len(s) - 1)
        frames = s[j, 1] - s[i, 1]
        if frames <= 0:
            continue
        rows.append({"frames": [int(s[i, 1]), int(s[j, 1])],
                     "bytes_per_frame": (s[j, 2] - s[i, 2]) / frames,
                     "wall_ms_per_frame": 1e3 * (s[j, 0] - s[i, 0]) / frames,
                     "rss_mb": s[i:j + 1, 3].max() / 2**20})
    return rows


def opens(path: Path) -> dict:
    """Open the main file as a user would (plain h5py), follow every frame link."""
    with h5py.File(path, "r") as f:
        frames = f["frames"].shape[0]
        folder = path.parent / f.attrs["frames_folder"]
        rows = f["diagnostics"].shape[0]
        samples = f["probes/samples"].shape[0]
        status = str(f.attrs["status"])
    complete = True
    for k in range(frames):
        with h5py.File(folder / f"{k:06d}.h5", "r") as g:
            complete &= g.attrs.get("complete") == 1
    try:
        ET.parse(path.with_suffix(".xdmf"))
        xdmf = True
    except (ET.ParseError, OSError):
        xdmf = False
    return {"frames": frames, "complete": bool(complete), "diagnostics": rows,
            "probe_samples": samples, "status": status, "xdmf_parses": xdmf}


def killed(case: Path, out: Path, kills: int, seed: int, window=(0.5, 15.0)) -> list[dict]:
    """``kills`` processes each killed with SIGKILL after a random time in ``window`` [s],
    the file checked after each; then a last restart runs to the end."""
    rng = np.random.default_rng(seed)
    cycles = []
    for k in range(kills):
        restart = (out / f"{NAME}.checkpoint.h5").exists()
        proc = subprocess.Popen(_command(case, out, restart), stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        wait = float(rng.uniform(*window))
        try:
            proc.wait(wait)
            ended = True                          # finished before its kill
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
            ended = False
        row = {"cycle": k, "restart": restart, "killed_after_s": wait, "ended": ended}
        main = out / f"{NAME}.h5"
        try:
            row.update(opens(main) if main.exists() else {"frames": 0, "no_file_yet": True})
            row["opens"] = True
        except Exception as err:                   # reported, and fails the soak
            row.update(opens=False, error=repr(err))
        cycles.append(row)
    p = subprocess.run(_command(case, out, True), capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"the last restart failed ({p.returncode}): {p.stderr[-2000:]}")
    return cycles


def identical(a: Path, b: Path) -> dict:
    """Every frame's arrays, the diagnostics and the probe samples of two outputs, compared
    bit for bit."""
    out = {"frames": None, "differences": []}
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        out["frames"] = [fa["frames"].shape[0], fb["frames"].shape[0]]
        for table in ("frames", "diagnostics", "probes/samples"):
            ta, tb = fa[table][()], fb[table][()]
            if ta.dtype != tb.dtype or ta.tobytes() != tb.tobytes():
                out["differences"].append(table)
    for k in range(min(out["frames"])):
        name = f"{k:06d}.h5"
        with (h5py.File(a.with_suffix(".frames") / name, "r") as ga,
              h5py.File(b.with_suffix(".frames") / name, "r") as gb):
            if set(ga) != set(gb):
                out["differences"].append(f"{name} datasets")
            for key in set(ga) & set(gb):
                if not np.array_equal(ga[key][()], gb[key][()]):
                    out["differences"].append(f"{name}/{key}")
            if dict(ga.attrs) != dict(gb.attrs):
                out["differences"].append(f"{name} attributes")
    return out


def read_time(path: Path) -> float:
    """Seconds to read every diagnostic and probe dataset with plain h5py."""
    t0 = time.perf_counter()
    with h5py.File(path, "r") as f:
        diagnostics = f["diagnostics"][()]
        f["probes/samples"][()]
    diagnostics["time"], diagnostics["cg_iterations"]
    return time.perf_counter() - t0


def soak(out: Path, steps: int = 100_000, every: int = 100, kills: int = 20,
         seed: int = 1, checkpoint_every: int = 5) -> dict:
    case = case_file(out, steps, every, checkpoint_every)
    straight = uninterrupted(case, out / "uninterrupted")
    tenths = per_tenth(straight["samples"])
    main = out / "uninterrupted" / f"{NAME}.h5"
    cycles = killed(case, out / "killed", kills, seed)
    bpf = np.array([r["bytes_per_frame"] for r in tenths])
    rss = [r["rss_mb"] for r in tenths]
    return {"steps": steps, "output_every_steps": every, "probes_every_step": True,
            "particles": _particles(main), "wall_s": straight["wall_s"],
            "tenths": tenths,
            "bytes_per_frame_spread": float(bpf.max() / bpf.min() - 1.0),
            "bytes_per_frame_median": float(np.median(bpf)),
            "rss_growth_mb": float(max(rss[-1:]) - rss[0]),
            "read_diagnostics_s": read_time(main),
            "kills": cycles,
            "kills_file_opened": sum(bool(c.get("opens")) for c in cycles),
            "comparison": identical(main, out / "killed" / f"{NAME}.h5"),
            "final": opens(main),
            "samples": {"columns": ["wall_s", "frames", "bytes_written", "rss_bytes"],
                        "rows": straight["samples"]}}


def _particles(main: Path) -> int:
    with h5py.File(main.with_suffix(".frames") / "000000.h5", "r") as f:
        return int(f["x"].shape[0])


def _print(r: dict):
    print(f"{r['particles']} particles, {r['steps']} steps, a frame every "
          f"{r['output_every_steps']} steps, probes every step; {r['wall_s']:.0f} s")
    print("| frames | bytes per frame | wall ms per frame | peak RSS MB |")
    print("|---|---|---|---|")
    for t in r["tenths"]:
        print(f"| {t['frames'][0]}-{t['frames'][1]} | {t['bytes_per_frame']:,.0f} | "
              f"{t['wall_ms_per_frame']:.0f} | {t['rss_mb']:.1f} |")
    print(f"bytes per frame: largest / smallest tenth - 1 = {r['bytes_per_frame_spread']:.3f}; "
          f"RSS growth {r['rss_growth_mb']:.1f} MB; reading the diagnostics and probes "
          f"{r['read_diagnostics_s']:.3f} s")
    killed_ = [c for c in r["kills"] if not c["ended"]]
    print(f"{len(killed_)} kills, the main file opened after {r['kills_file_opened']} of "
          f"{len(r['kills'])}; XDMF parsed after "
          f"{sum(bool(c.get('xdmf_parses')) for c in r['kills'])}; frames at the kills: "
          f"{[c.get('frames') for c in r['kills']]}")
    cmp_ = r["comparison"]
    print(f"restarted against uninterrupted: frames {cmp_['frames']}, "
          f"{'identical' if not cmp_['differences'] else cmp_['differences'][:10]}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--steps", type=int, default=100_000)
    ap.add_argument("--every", type=int, default=100, help="steps between output frames")
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    r = soak(args.out, args.steps, args.every, args.kills, args.seed)
    (args.out / "soak.json").write_text(json.dumps(r, indent=1))
    _print(r)
    return 0


if __name__ == "__main__":
    sys.exit(main())
