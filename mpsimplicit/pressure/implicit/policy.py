"""When the PPE's AMG hierarchy is built anew, and how a kept one is used.

``"rebuild"``: a new hierarchy for every solve.

``"reuse"``: a hierarchy stays in use over the following steps. Its rows are
keyed by particle id, so it still applies after the particles were reordered, some left
(outflow) or the free surface moved: the preconditioner is ``S^T M S + D_u^{-1}``, with
``S`` picking the rows the hierarchy knows, ``M`` its V-cycle, and Jacobi (``D_u`` the
diagonal of ``A``) for unknowns it does not know. That operator is symmetric positive
definite, so CG still converges to the same tolerance; only the iteration count grows as
the particles move away from the configuration the hierarchy was built on.

``"refresh"`` (default): as ``"reuse"``, but at every solve the kept hierarchy's finest
level is renewed (:meth:`Hierarchy.refreshed`): the current compact-radius matrix as the
finest matrix, the prolongation's rows carried over by particle id, the coarse levels
kept. The renewed cycle is symmetric positive definite as well, and it does not go stale
at the finest level, which is where a kept hierarchy loses most: on the flume a kept
hierarchy went from 15 to 26 iterations in 30 steps, the renewed one stayed at 15-16.
A renewal from a truncation took 2.4 ms at 36k unknowns in a loop of its own (4.8 ms in a
step's profile: the truncation 2.8 ms of it), against 20-40 ms for a
build.

Both keeping policies rebuild by one deterministic rule (a run repeats bit for bit, and a
restart equals the uninterrupted run): rebuild when

- there is no hierarchy, the caller gave no particle ids, or the last solve failed;
- fewer than ``min_coverage`` of the unknowns are known to the hierarchy;
- the extra iterations summed over the solves since the last rebuild, counted against the
  first solve after it, exceed ``rebuild_iterations`` (a rent-or-buy rule: the extra work
  paid by a stale hierarchy never exceeds about one setup, which costs about that many
  iterations). With the compiled CG an iteration is cheaper and a setup costs more of
  them: about 35 on the peer dam break (12k particles: setup 35 ms, iteration 1 ms), 15-20
  at 40k (setup 30-40 ms, iteration 2 ms). Default 30; measured on the peer dam break to
  0.7 s, interleaved: thresholds 10 / 20 / 30 took 86.1 / 86.3 / 79.9 s, with 264 / 194 /
  151 builds and AMG setup plus CG 26.5 / 25.7 / 23.7 ms a step;
- the hierarchy is ``max_age`` solves old.

Measured (dam break, 7.6k unknowns, 40 steps on one hierarchy): 15 iterations fresh, 16
after 4 steps, 18 after 12, 22 after 21, 28 after 40.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the hierarchy policies: renew the finest level of the kept hierarchy, keep it as
#: built, or build a new one for every solve
POLICIES = ("refresh", "reuse", "rebuild")


@dataclass
class RebuildRule:
    """The deterministic rule of the keeping policies (module docstring) and its
    counters: solves since the build (``age``), the first solve's iterations after it
    (``reference_iterations``, -1 until then), the extra iterations since, and whether the
    last solve failed."""

    policy: str = "refresh"
    rebuild_iterations: int = 30
    max_age: int = 100
    min_coverage: float = 0.99
    age: int = 0
    reference_iterations: int = 0
    extra_iterations: int = 0
    failed: bool = False

    def __post_init__(self):
        if self.policy not in POLICIES:
            raise ValueError(f"unknown AMG policy {self.policy!r}; choose {POLICIES}")

    def due(self, kept: bool, keyed: bool, known, n: int) -> bool:
        """Whether to build: ``kept`` a hierarchy exists, ``keyed`` its rows and the
        unknowns have particle ids, ``known()`` how many of the ``n`` unknowns it knows
        (called last, only when needed)."""
        if self.policy == "rebuild" or not kept or not keyed or self.failed:
            return True
        if self.age >= self.max_age or self.extra_iterations > self.rebuild_iterations:
            return True
        return bool(known() < self.min_coverage * n)

    def built(self):
        """A new hierarchy: the counters start again."""
        self.age = 0
        self.extra_iterations = 0
        self.reference_iterations = -1
        self.failed = False

    def record(self, iterations: int, converged: bool):
        """Count a solve."""
        self.age += 1
        if self.reference_iterations < 0:
            self.reference_iterations = iterations
        else:
            self.extra_iterations += max(0, iterations - self.reference_iterations)
        self.failed = not converged

    def counters(self) -> np.ndarray:
        return np.array([self.age, self.reference_iterations, self.extra_iterations,
                         int(self.failed)])

    def restore(self, counters):
        age, ref, extra, failed = (int(v) for v in counters)
        self.age, self.reference_iterations = age, ref
        self.extra_iterations, self.failed = extra, bool(failed)
