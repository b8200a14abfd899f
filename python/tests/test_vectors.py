"""Replay the shared test vectors (spec/vectors/*.json) bit for bit through the binding."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import REPO, bits

import noisefield as nf

VECTORS = sorted((REPO / "spec" / "vectors").glob("*.json"))


def _cases() -> list[tuple[str, dict]]:
    out = []
    for p in VECTORS:
        for c in json.loads(p.read_text())["cases"]:
            out.append((f"{p.stem}: {c.get('name', '?')}", c))
    return out


CASES = _cases()


def _hex(words: list[str]) -> np.ndarray:
    return np.array([int(w, 16) for w in words], dtype=np.uint32)


@pytest.mark.skipif(not CASES, reason="spec/vectors has no vector files yet")
@pytest.mark.parametrize(("name", "case"), CASES, ids=[n for n, _ in CASES])
def test_vector(name: str, case: dict) -> None:
    f = nf.Field.from_recipe(case["recipe"])
    pts = np.array(case["points"], dtype=np.float64).reshape(-1, f.dims)
    want = _hex(case["expected"])
    assert np.array_equal(bits(f.sample(pts, threads=1)), want), name
    assert np.array_equal(bits(f.sample(pts, threads=3)), want), name
    if "gradient" in case:
        v, g = f.gradient(points=pts)
        assert np.array_equal(bits(v), want), name
        gw = _hex([w for row in case["gradient"] for w in row]).reshape(len(pts), f.dims)
        assert np.array_equal(bits(g), gw), name


def test_vectors_present() -> None:
    if not CASES:
        pytest.skip("spec/vectors has no vector files yet")
    assert len(CASES) > 50
