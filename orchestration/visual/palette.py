"""One palette for every picture of a run (video, view.html, compare's interactive page).

Left and right legs keep the same two colours everywhere: walker segments, force arrows and every left/right
curve. Nothing else uses those two hues: the muscle colours (activation plots) come from ColorBrewer's Dark2
without its orange, the walker's activation scale is a single-hue purple ramp (lightness carries the value, so
it reads in grey and for colour-blind viewers); force arrows and the time cursor are neutral.
"""

from __future__ import annotations

from ..runs.channels import MUSCLES

SIDE_COLOUR = {"left": "#2166ac", "right": "#b2182b"}  # blue / red (ColorBrewer RdBu ends)
HAT_COLOUR = "#4d4d4d"
TERRAIN_LINE = "#666666"
TERRAIN_FILL = "#e6e6e6"
CURSOR_COLOUR = "rgba(0,0,0,0.55)"
FORCE_COLOUR = "#000000"  # ground-force arrows: black, so an arrow along its own leg still shows
NORM_FILL = "rgba(0,0,0,0.12)"
NEUTRAL = "#333333"  # single curves (--channel, chosen channel)
# 7 muscles: Dark2 without its orange (too close to the right leg's red), its grey made black (HF's purple
# is grey-like); none is blue or red
MUSCLE_COLOUR = dict(zip(MUSCLES, ("#1b9e77", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#1a1a1a"),
                         strict=True))
# activation 0 -> 1 (ColorBrewer Purples, light end lifted so a resting muscle still shows on white)
ACTIVATION_SCALE = [(0.0, "#dadaeb"), (0.5, "#9e9ac8"), (1.0, "#3f007d")]
# compare --report: BASE grey (its walker is the translucent grey one), NEW black
COMPARE_COLOUR = {"BASE": "#8c8c8c", "NEW": "#111111"}


def activation_rgb(a: float) -> tuple[float, float, float]:
    """Activation in [0, 1] -> (r, g, b) in [0, 1], piecewise linear over ACTIVATION_SCALE."""
    a = min(max(float(a), 0.0), 1.0)
    for (a0, c0), (a1, c1) in zip(ACTIVATION_SCALE[:-1], ACTIVATION_SCALE[1:], strict=True):
        if a <= a1:
            w = (a - a0) / (a1 - a0)
            p, q = _rgb(c0), _rgb(c1)
            return tuple(p[i] + w * (q[i] - p[i]) for i in range(3))  # type: ignore[return-value]
    return _rgb(ACTIVATION_SCALE[-1][1])


def activation_lut(n: int = 101) -> list[str]:
    """n hex colours for activations 0, 1/(n-1), ..., 1 (the page looks colours up instead of computing)."""
    return [_hex(activation_rgb(k / (n - 1))) for k in range(n)]


def _hex(rgb: tuple[float, float, float]) -> str:
    return "#" + "".join(f"{round(255 * c):02x}" for c in rgb)


def _rgb(hex_colour: str) -> tuple[float, float, float]:
    h = hex_colour.lstrip("#")
    return (int(h[0:2], 16) / 255, int(h[2:4], 16) / 255, int(h[4:6], 16) / 255)
