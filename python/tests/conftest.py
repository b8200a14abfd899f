from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]


def bits(a: np.ndarray) -> np.ndarray:
    """The float32 bit patterns: equality of these is bit-identity (NaN included)."""
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO
