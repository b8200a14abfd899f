"""Stubs of the compiled extension (python/src/lib.rs). All shapes here are x-first."""

from collections.abc import Sequence
from typing import Final

import numpy as np
import numpy.typing as npt

CORE_VERSION: Final[str]
MAX_SAMPLES: Final[int]
RECIPE_PARAMS: Final[list[tuple[str, str, str]]]

class NativeField:
    def __init__(self, json: str) -> None: ...
    def recipe_json(self) -> str: ...
    @property
    def dims(self) -> int: ...
    @property
    def range(self) -> tuple[float, float]: ...
    @property
    def has_gradient(self) -> bool: ...
    def fill_grid(
        self,
        shape: Sequence[int],
        origin: Sequence[float],
        step: Sequence[float],
        start: Sequence[int],
        region: Sequence[int],
        out: npt.NDArray[np.float32],
        grad: npt.NDArray[np.float32] | None = None,
        threads: int = 1,
    ) -> None: ...
    def fill_points(
        self,
        points: npt.NDArray[np.float64],
        out: npt.NDArray[np.float32],
        grad: npt.NDArray[np.float32] | None = None,
        threads: int = 1,
    ) -> None: ...

def rust_fill_seconds(json: str, shape: Sequence[int], reps: int = 5) -> float: ...

DEFAULT_LIGHT: Final[tuple[float, float, float]]
PRESETS: Final[list[str]]

def colorize(
    values: npt.NDArray[np.float32],
    lo: float,
    hi: float,
    spec: str | None = None,
    stops: Sequence[tuple[float, tuple[int, int, int]]] | None = None,
) -> npt.NDArray[np.uint8]: ...
def gradient_stops(spec: str) -> list[tuple[float, list[int]]]: ...
def hillshade(
    grad: npt.NDArray[np.float32], z_scale: float, light: tuple[float, float, float]
) -> npt.NDArray[np.float32]: ...
def shade_rgb(
    rgb: npt.NDArray[np.uint8], shade: npt.NDArray[np.float32], ambient: float
) -> npt.NDArray[np.uint8]: ...
def normal_map(grad: npt.NDArray[np.float32], z_scale: float) -> npt.NDArray[np.uint8]: ...
def save(
    path: str,
    values: npt.NDArray[np.float32],
    format: str | None = None,
    bits: int = 8,
    range: tuple[float, float] | None = None,
    flip_y: bool = False,
    spec: str | None = None,
    stops: Sequence[tuple[float, tuple[int, int, int]]] | None = None,
) -> None: ...
def save_rgb(path: str, rgb: npt.NDArray[np.uint8]) -> None: ...
