"""The csv-compare tube test (modelica-tools/csv-compare v2.1.1 defaults), in closed form.

Facts used (csv-compare ``TubeSize.cs``,
``Tube.cs``, ``Algorithms/Rectangle.cs``), re-derived and written here from scratch:

- tube size, "legacy base and ratio" with nominal value 0.001 (CSV files carry no nominal):
  ``base_x = max(x_max - x_min, |x_min|, 1e-12)``, ``base_y = max(y_max - y_min, |y_min|, 0.001)``,
  ``delta_x = tolerance * base_x``, ``delta_y = (base_y / base_x) * delta_x``;
- the rectangle tube around the piecewise-linear reference ``r`` equals, on ``[x_0, x_N]``,
  ``upper(t) = max(r(s) for s in [t - delta_x, t + delta_x] clipped to [x_0, x_N]) + delta_y`` and
  ``lower(t)`` the same with min and ``- delta_y``; the window extremum is at a window end or at a
  reference vertex inside the window;
- the bounds are evaluated at the compare (NEW) trace's time points; samples after the reference's last
  time are dropped; samples before its first time are extrapolated along the tube's first segment
  (csv-compare's linear interpolation does this); a sample outside ``[lower, upper]`` is an error of
  size ``distance to the violated bound``; a signal is valid iff it has no error.

API::

    size = tube_size(t_ref, y_ref, tolerance=0.002)
    lower, upper = tube_bounds(t_ref, y_ref, size, t_eval)      # t_eval <= t_ref[-1]
    result = compare_signal("name", t_ref, y_ref, t_new, y_new, tolerance=0.002)  # -> TubeResult
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DEFAULT_TOLERANCE = 0.002  # csv-compare --tolerance default ("tube width at a discontinuity in x")
DEFAULT_NOMINAL = 0.001  # csv-compare defaultNominalValue for CSV files
BASE_X_FLOOR = 1e-12  # csv-compare guard against a single time point


@dataclass(frozen=True)
class TubeSize:
    delta_x: float  # s, half width of the rectangles in time
    delta_y: float  # signal unit, half height
    base_x: float
    base_y: float


@dataclass
class TubeResult:
    name: str
    valid: bool
    n_errors: int
    max_error: float  # largest distance outside the tube (0.0 if valid)
    n_compared: int  # NEW samples inside the reference's time range (the others are dropped)
    size: TubeSize
    error_times: np.ndarray  # times of the samples outside the tube
    # the reference checked against the compared trace's tube (compare_traces sets it, and then valid means
    # valid both ways); None from compare_signal alone
    reverse: TubeResult | None = None

    def as_json(self) -> dict[str, object]:
        out: dict[str, object] = {"valid": self.valid, "n_errors": self.n_errors, "max_error": self.max_error}
        if self.reverse is not None:
            out["reverse"] = {"valid": self.reverse.valid, "n_errors": self.reverse.n_errors,
                              "max_error": self.reverse.max_error}
        return out


def tube_size(t_ref: np.ndarray, y_ref: np.ndarray, tolerance: float = DEFAULT_TOLERANCE,
              nominal: float = DEFAULT_NOMINAL) -> TubeSize:
    """Tube half sizes with csv-compare's legacy base and ratio (relative tolerance along x)."""
    if not 0.0 <= tolerance <= 1.0:
        raise ValueError(f"tolerance {tolerance!r} is out of range; expected a relative value in [0, 1]")
    x_min, x_max = float(t_ref[0]), float(t_ref[-1])
    y_min, y_max = float(np.min(y_ref)), float(np.max(y_ref))
    base_x = max(x_max - x_min, abs(x_min), BASE_X_FLOOR)
    base_y = max(y_max - y_min, abs(y_min), nominal)
    ratio = base_y / base_x
    delta_x = tolerance * base_x
    return TubeSize(delta_x=delta_x, delta_y=ratio * delta_x, base_x=base_x, base_y=base_y)


class _RangeExtrema:
    """Max and min of y[lo:hi] for many (lo, hi) at once (sparse table, O(n log n) build)."""

    def __init__(self, y: np.ndarray) -> None:
        self.max_levels = [y]
        self.min_levels = [y]
        width = 1
        while 2 * width <= y.size:
            hi, lo = self.max_levels[-1], self.min_levels[-1]
            self.max_levels.append(np.maximum(hi[:-width], hi[width:]))
            self.min_levels.append(np.minimum(lo[:-width], lo[width:]))
            width *= 2

    def query(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Extrema over [lo, hi); callers guarantee hi > lo."""
        count = hi - lo
        level = np.floor(np.log2(count)).astype(np.int64)
        # log2 of an exact power of two is exact, but guard against a level one too high or low
        level = np.where((1 << level) > count, level - 1, level)
        level = np.where((1 << (level + 1)) <= count, level + 1, level)
        maxima = np.empty(lo.size)
        minima = np.empty(lo.size)
        for k in np.unique(level):
            sel = level == k
            a, b = lo[sel], hi[sel] - (1 << int(k))
            maxima[sel] = np.maximum(self.max_levels[k][a], self.max_levels[k][b])
            minima[sel] = np.minimum(self.min_levels[k][a], self.min_levels[k][b])
        return maxima, minima


def _window_extrema(t_ref: np.ndarray, y_ref: np.ndarray, delta_x: float,
                    t_eval: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """max and min of the reference polyline over [t - delta_x, t + delta_x] ∩ [x_0, x_N]."""
    x0, xn = t_ref[0], t_ref[-1]
    left = np.clip(t_eval - delta_x, x0, xn)
    right = np.clip(t_eval + delta_x, x0, xn)
    y_left = np.interp(left, t_ref, y_ref)
    y_right = np.interp(right, t_ref, y_ref)
    upper = np.maximum(y_left, y_right)
    lower = np.minimum(y_left, y_right)
    lo = np.searchsorted(t_ref, left, side="left")
    hi = np.searchsorted(t_ref, right, side="right")
    inside = hi > lo
    if np.any(inside):
        v_max, v_min = _RangeExtrema(y_ref).query(lo[inside], hi[inside])
        upper[inside] = np.maximum(upper[inside], v_max)
        lower[inside] = np.minimum(lower[inside], v_min)
    return lower, upper


def _start_slopes(t_ref: np.ndarray, y_ref: np.ndarray, delta_x: float) -> tuple[float, float]:
    """Slopes of the lower and upper tube at x_0+, i.e. of the tube's first segment."""
    x0 = t_ref[0]
    if t_ref.size < 2:
        return 0.0, 0.0
    edge = min(x0 + delta_x, t_ref[-1])
    k = min(int(np.searchsorted(t_ref, edge, side="right")), t_ref.size - 1)  # segment right of edge
    k = max(k, 1)
    slope = (y_ref[k] - y_ref[k - 1]) / (t_ref[k] - t_ref[k - 1]) if edge < t_ref[-1] else 0.0
    y_edge = np.interp(edge, t_ref, y_ref)
    seen = y_ref[t_ref < edge]
    upper_slope = slope if slope > 0 and (seen.size == 0 or y_edge >= seen.max()) else 0.0
    lower_slope = slope if slope < 0 and (seen.size == 0 or y_edge <= seen.min()) else 0.0
    return float(lower_slope), float(upper_slope)


def tube_bounds(t_ref: np.ndarray, y_ref: np.ndarray, size: TubeSize,
                t_eval: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper tube at t_eval (every t_eval must be <= t_ref[-1])."""
    t_eval = np.asarray(t_eval, dtype=np.float64)
    lower, upper = _window_extrema(t_ref, y_ref, size.delta_x, t_eval)
    lower -= size.delta_y
    upper += size.delta_y
    before = t_eval < t_ref[0]
    if np.any(before):
        lower_slope, upper_slope = _start_slopes(t_ref, y_ref, size.delta_x)
        lower_start, upper_start = _window_extrema(t_ref, y_ref, size.delta_x, t_ref[:1])
        dt = t_eval[before] - t_ref[0]
        lower[before] = lower_start[0] - size.delta_y + lower_slope * dt
        upper[before] = upper_start[0] + size.delta_y + upper_slope * dt
    return lower, upper


def compare_signal(name: str, t_ref: np.ndarray, y_ref: np.ndarray, t_new: np.ndarray, y_new: np.ndarray,
                   tolerance: float = DEFAULT_TOLERANCE) -> TubeResult:
    """csv-compare verdict for one signal: NEW (compare file) against BASE (reference)."""
    size = tube_size(t_ref, y_ref, tolerance)
    keep = t_new <= t_ref[-1]  # no extrapolation past the reference's end
    t_kept, y_kept = t_new[keep], y_new[keep]
    lower, upper = tube_bounds(t_ref, y_ref, size, t_kept)
    below = y_kept < lower
    above = y_kept > upper
    error = np.where(below, lower - y_kept, np.where(above, y_kept - upper, 0.0))
    outside = below | above
    n_errors = int(np.count_nonzero(outside))
    return TubeResult(name=name, valid=n_errors == 0, n_errors=n_errors,
                      max_error=float(error.max()) if n_errors else 0.0, n_compared=int(t_kept.size),
                      size=size, error_times=t_kept[outside])
