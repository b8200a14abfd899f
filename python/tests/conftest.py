from __future__ import annotations

import os
import random
from pathlib import Path

import numpy as np
import pytest
from hypothesis import core, settings

REPO = Path(__file__).resolve().parents[2]

# Hypothesis: derandomised under CI (CI=true; the same examples every run, so a red CI run is
# reproducible), otherwise a fresh random seed each run, printed at the end so that a failure
# can be replayed: pytest --hypothesis-seed=SEED, or HYPOTHESIS_SEED=SEED bash python/test.sh.
_CI = os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")
settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("dev", print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if _CI else "dev"))
_seed: int | None = None


def pytest_configure(config: pytest.Config) -> None:
    global _seed
    if settings().derandomize or config.getoption("--hypothesis-seed") is not None:
        return
    _seed = int(os.environ.get("HYPOTHESIS_SEED") or random.SystemRandom().randrange(2**32))
    core.global_force_seed = _seed  # type: ignore[assignment]  # what --hypothesis-seed sets


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    if _seed is not None:
        terminalreporter.write_line(
            f"hypothesis: random seed {_seed} (replay with --hypothesis-seed={_seed} or "
            f"HYPOTHESIS_SEED={_seed}; CI=true derandomises)"
        )
    elif settings().derandomize:
        terminalreporter.write_line("hypothesis: derandomised (profile 'ci')")


def bits(a: np.ndarray) -> np.ndarray:
    """The float32 bit patterns: equality of these is bit-identity (NaN included)."""
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO
