"""Ground profiles: flat, constant slope, the paper's random trapezoids, and a step.

Every profile is a piecewise-linear height h(x) (x forward, y up, in m) defined by break points on
x in [-X_EXTENT, X_EXTENT]; it is continued flat beyond. ``slope`` is dh/dx (rise over run,
dimensionless; percent = 100 * slope).

The contact model (contact.py) follows the terrain through one straight ground line per contact
point: the line of the profile segment under the point, updated once per 1 ms step.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

X_EXTENT = 1000.0
"""Half-width of the region (m) on which slope and random profiles are defined."""

TERRAIN_KINDS = ("flat", "slope", "random", "step")

SEGMENT_LENGTH_RANGE_M = (0.01, 100.0)
"""Allowed (min, max) of the random ramp, plateau and gap lengths (m): at least 1 cm, so the profile of at
most 1000 m has a bounded number of break points (a length of 1e-300 would never reach the end), and at
most 100 m, far beyond the paper's metre-scale slopes."""
KIND_FIELDS = {
    "flat": (),
    "slope": ("slope_percent",),
    "random": ("seed", "max_slope_percent", "min_slope_percent", "flat_start_m", "random_length_m",
               "ramp_length_m", "plateau_length_m", "gap_length_m"),
    "step": ("step_x_m", "step_height_m", "step_ramp_m"),
}
"""The TerrainConfig fields each kind reads (besides `kind`): a value set for another kind is a mistake."""


def unused_terrain_fields(kind: str, names: Iterable[str]) -> list[str]:
    """The names among `names` (e.g. the keys of a [terrain] table) that terrain `kind` does not use."""
    used = ("kind", *KIND_FIELDS.get(kind, ()))
    return [name for name in names if name not in used]


MAX_STEP_HEIGHT_M = 1.0  # a step up or down of more than a metre is a wall or a cliff, not walking terrain
MAX_STEP_RAMP_M = 10.0


@dataclass(frozen=True)
class TerrainConfig:
    """Which ground to walk on. Only the fields of the chosen ``kind`` are used.

    - flat: h = 0.
    - slope: h = (slope_percent / 100) * x, i.e. uphill in +x for a positive slope (percent = rise/run).
    - random: Dzeladini et al. 2014 section 2.3: trapezoidal bumps and dips with slopes of at most
      ``max_slope_percent``, random ramp and plateau lengths and random flat gaps, from ``seed``;
      flat (h = 0) for x < ``flat_start_m`` and beyond ``random_length_m``. The generator's details
      (Dzeladini 2013) are not available; the ranges below are our choice.
    - step: a step of ``step_height_m`` (negative = down) at ``step_x_m``; its face is a ramp of
      width ``step_ramp_m`` centred on ``step_x_m`` (a vertical face has no defined slope).
    """

    kind: str = "flat"
    slope_percent: float = 0.0
    seed: int = 0
    max_slope_percent: float = 5.0
    min_slope_percent: float = 1.0
    flat_start_m: float = 3.0
    random_length_m: float = 200.0
    ramp_length_m: tuple[float, float] = (0.5, 2.0)
    plateau_length_m: tuple[float, float] = (0.5, 2.0)
    gap_length_m: tuple[float, float] = (0.5, 3.0)
    step_x_m: float = 2.0
    step_height_m: float = 0.05
    step_ramp_m: float = 0.01

    def validate(self) -> None:
        """Raise ValueError naming the first invalid field."""
        if self.kind not in TERRAIN_KINDS:
            raise ValueError(f"TerrainConfig.kind = {self.kind!r}: must be one of {TERRAIN_KINDS}")
        scalars = ("slope_percent", "max_slope_percent", "min_slope_percent", "flat_start_m",
                   "random_length_m", "step_x_m", "step_height_m", "step_ramp_m")
        for name in scalars:
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"TerrainConfig.{name} = {value!r}: must be finite")
        if abs(self.slope_percent) > 100.0:
            raise ValueError(f"TerrainConfig.slope_percent = {self.slope_percent!r}: must be within +-100 %")
        if self.kind == "random":
            if not 0.0 < self.min_slope_percent <= self.max_slope_percent <= 100.0:
                raise ValueError(
                    f"TerrainConfig.min_slope_percent = {self.min_slope_percent!r}, max_slope_percent = "
                    f"{self.max_slope_percent!r}: need 0 < min <= max <= 100"
                )
            if not 0.0 <= self.flat_start_m < self.random_length_m < X_EXTENT:
                raise ValueError(
                    f"TerrainConfig.flat_start_m = {self.flat_start_m!r}, random_length_m = "
                    f"{self.random_length_m!r}: need 0 <= flat_start_m < random_length_m < {X_EXTENT}"
                )
            low, high = SEGMENT_LENGTH_RANGE_M
            for name in ("ramp_length_m", "plateau_length_m", "gap_length_m"):
                pair = tuple(getattr(self, name))
                if len(pair) != 2:
                    raise ValueError(f"TerrainConfig.{name} = {pair!r}: need [min, max] in m")
                lo, hi = pair
                if not (math.isfinite(lo) and math.isfinite(hi) and low <= lo <= hi <= high):
                    raise ValueError(f"TerrainConfig.{name} = {pair!r}: need {low:g} <= min <= max <= {high:g} m")
        if self.kind == "step":
            if not 0.0 < self.step_ramp_m <= MAX_STEP_RAMP_M:
                raise ValueError(f"TerrainConfig.step_ramp_m = {self.step_ramp_m!r}: must be in "
                                 f"(0, {MAX_STEP_RAMP_M:g}] m")
            if abs(self.step_height_m) > MAX_STEP_HEIGHT_M:
                raise ValueError(f"TerrainConfig.step_height_m = {self.step_height_m!r}: must be within "
                                 f"+-{MAX_STEP_HEIGHT_M:g} m")
            if abs(self.step_x_m) >= X_EXTENT - 1.0:
                raise ValueError(f"TerrainConfig.step_x_m = {self.step_x_m!r}: must be within +-{X_EXTENT - 1}")


def _random_profile(cfg: TerrainConfig) -> tuple[list[float], list[float]]:
    """Break points of the random trapezoid terrain; each trapezoid starts and ends at h = 0."""
    rng = np.random.default_rng(cfg.seed)
    xs, hs = [-X_EXTENT, cfg.flat_start_m], [0.0, 0.0]
    x = cfg.flat_start_m
    while True:
        ramp_up, plateau, ramp_down, gap = (
            rng.uniform(*cfg.ramp_length_m), rng.uniform(*cfg.plateau_length_m),
            rng.uniform(*cfg.ramp_length_m), rng.uniform(*cfg.gap_length_m),
        )
        slope_up = rng.uniform(cfg.min_slope_percent, cfg.max_slope_percent) / 100.0
        direction = 1.0 if rng.uniform() < 0.5 else -1.0  # bump or dip
        top = direction * slope_up * ramp_up
        ramp_down = max(ramp_down, abs(top) / (cfg.max_slope_percent / 100.0))  # keep |slope| <= max
        if x + ramp_up + plateau + ramp_down > cfg.random_length_m:
            break
        for dx, h in ((ramp_up, top), (plateau, top), (ramp_down, 0.0), (gap, 0.0)):
            x += dx
            xs.append(x)
            hs.append(h)
    if xs[-1] < X_EXTENT:
        xs.append(X_EXTENT)
        hs.append(0.0)
    return xs, hs


class Terrain:
    """A piecewise-linear ground profile built from a TerrainConfig."""

    def __init__(self, cfg: TerrainConfig) -> None:
        cfg.validate()
        self.config = cfg
        if cfg.kind == "flat":
            xs, hs = [-X_EXTENT, X_EXTENT], [0.0, 0.0]
        elif cfg.kind == "slope":
            s = cfg.slope_percent / 100.0
            xs, hs = [-X_EXTENT, X_EXTENT], [-s * X_EXTENT, s * X_EXTENT]
        elif cfg.kind == "step":
            half = 0.5 * cfg.step_ramp_m
            xs = [-X_EXTENT, cfg.step_x_m - half, cfg.step_x_m + half, X_EXTENT]
            hs = [0.0, 0.0, cfg.step_height_m, cfg.step_height_m]
        else:
            xs, hs = _random_profile(cfg)
        self.x_breaks = np.array(xs)
        self.h_breaks = np.array(hs)
        self.segment_slopes = np.diff(self.h_breaks) / np.diff(self.x_breaks)
        self._x_list = xs
        self._h_list = [float(h) for h in hs]
        self._slope_list = self.segment_slopes.tolist()
        # one ground line per segment: unit tangent (c, s) and e = n . g with n = (-s, c), g on the line
        self._lines: list[tuple[float, float, float]] = []
        for i, k in enumerate(self.segment_slopes.tolist()):
            c, s = 1.0 / math.sqrt(1.0 + k * k), k / math.sqrt(1.0 + k * k)
            self._lines.append((c, s, -s * xs[i] + c * hs[i]))
        self.is_single_line = len(self._lines) == 1

    def height(self, x: np.ndarray | float) -> np.ndarray:
        """Ground height h(x) in m (vectorised)."""
        return np.interp(x, self.x_breaks, self.h_breaks)

    def height_at(self, x: float) -> float:
        """Ground height at a scalar x (the per-step fast path of height)."""
        if not -X_EXTENT < x < X_EXTENT:
            return float(self.height(x))
        i = 0 if self.is_single_line else self.segment_index(x)
        x0, h0 = self._x_list[i], self._h_list[i]
        return h0 + (x - x0) * self._slope_list[i]

    def slope(self, x: np.ndarray | float) -> np.ndarray:
        """Ground slope dh/dx (vectorised; at a break point, the slope of the segment to its right)."""
        i = np.clip(np.searchsorted(self.x_breaks, x, side="right") - 1, 0, len(self.segment_slopes) - 1)
        out = self.segment_slopes[i]
        return np.where(np.abs(np.asarray(x)) > X_EXTENT, 0.0, out)

    def segment_index(self, x: float) -> int:
        """Index of the profile segment under the scalar x."""
        return min(max(bisect.bisect_right(self._x_list, x) - 1, 0), len(self._lines) - 1)

    def line(self, segment: int) -> tuple[float, float, float]:
        """Ground line (c, s, e) of a segment: tangent (c, s), points p on it satisfy -s p_x + c p_y = e."""
        return self._lines[segment]
