"""The long-run soak (#37): 10^5 steps of a few hundred particles with a frame every 100
steps and the probes every step, then 20 SIGKILLs at random moments each followed by a
restart. About 25 minutes: it runs only when asked for,

    python -m pytest -m soak tests/test_soak.py

(``benchmarks/soak.py --out DIR`` is the same run with its table printed)."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

pytestmark = [pytest.mark.slow, pytest.mark.soak]


def test_long_run_output_is_flat_and_survives_twenty_kills(tmp_path):
    import soak

    r = soak.soak(tmp_path, steps=100_000, every=100, kills=20, seed=1)
    soak._print(r)
    # bytes per frame flat along the run: every tenth within 5% of the smallest
    assert r["bytes_per_frame_spread"] < 0.05, r["tenths"]
    assert r["rss_growth_mb"] < 20.0
    assert r["read_diagnostics_s"] < 1.0
    assert r["kills_file_opened"] == len(r["kills"]) == 20
    assert all(c["complete"] for c in r["kills"] if "complete" in c)
    assert sum(not c["ended"] for c in r["kills"]) >= 15      # most cycles were kills
    assert r["comparison"]["differences"] == []
    assert r["comparison"]["frames"] == [1001, 1001]
    assert r["final"]["status"] == "finished"
