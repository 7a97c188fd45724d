"""Sensitive dependence on initial conditions (scenarios/double_pendulum.yaml): two runs
1e-9 rad apart stay together at first and then diverge exponentially."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
from plot_chaos import separation  # noqa: E402


def test_two_runs_a_billionth_apart_diverge_exponentially():
    t, d, run = separation(1e-9, end_time=12.0)
    # at first the separation is the perturbation itself (the lower bob moved by L·delta)
    assert np.all(d[t < 2.0] < 3e-9)
    # then it grows by orders of magnitude; a regular (non-chaotic) motion would separate
    # only linearly in time, by a factor ~10 over this window
    assert d[-1] > 1e5 * d[0]
    fit = (t > 2) & (t < 10)
    rate = np.polyfit(t[fit], np.log(d[fit]), 1)[0]
    assert 0.5 < rate < 3.0  # a positive Lyapunov exponent of order 1/s (1.37/s measured)
    # and the integration is not what diverges: each run conserves its energy
    energy = (run.kinetic_energy + run.elastic_energy - run.load_work).values
    assert np.ptp(energy) < 1e-6 * np.ptp(run.kinetic_energy.values)
