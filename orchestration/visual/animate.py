"""`reflexwalk animate RUN_DIR`: the walker as a video (MP4 through imageio-ffmpeg's ffmpeg, or GIF through Pillow).

Each frame: the planar body at its true proportions (equal axis scales), the terrain profile, the ground force
of each foot as an arrow, each muscle as a line coloured by its activation (schematic paths, see geometry.py),
the time stamp; the camera follows the hip.
"""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402

from reflexwalk.mechanics import Terrain  # noqa: E402

from ..runs.channels import SEGMENTS  # noqa: E402
from .geometry import FORCE_SCALE_M_PER_N, WalkerFrames  # noqa: E402

FPS = 25.0
VIEW_HALF_WIDTH_M = 1.9
VIEW_BELOW_HIP_M = 1.25
VIEW_ABOVE_HIP_M = 1.0
ACTIVATION_CMAP = "plasma"
SIDE_COLOUR = {"left": "#2b2b2b", "right": "#a8a8a8"}  # near (left) and far (right) leg


class WalkerFigure:
    """A matplotlib figure whose artists are moved frame by frame (no redraw of the axes)."""

    def __init__(self, frames: WalkerFrames, terrain: Terrain | None, title: str, size_px: tuple[int, int]) -> None:
        self.frames = frames
        self.terrain = terrain
        dpi = 100
        self.fig, self.ax = plt.subplots(figsize=(size_px[0] / dpi, size_px[1] / dpi), dpi=dpi)
        ax = self.ax
        ax.set_aspect("equal", adjustable="box")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        self.cmap = plt.get_cmap(ACTIVATION_CMAP)
        self.norm = Normalize(0.0, 1.0)
        sm = plt.cm.ScalarMappable(norm=self.norm, cmap=self.cmap)
        self.fig.colorbar(sm, ax=ax, fraction=0.03, pad=0.02, label="muscle activation")
        # the ground of the whole walk, drawn once (the camera only moves the axis limits)
        gx = np.linspace(float(frames.segments[..., 0].min()) - 3.0, float(frames.segments[..., 0].max()) + 3.0,
                         max(400, int(40 * (float(np.ptp(frames.segments[..., 0])) + 6.0))))
        gy = terrain.height(gx) if terrain is not None else np.zeros_like(gx)
        ax.plot(gx, gy, color="0.35", lw=1.5)
        ax.fill_between(gx, gy, float(gy.min()) - 3.0, color="0.88", zorder=0)
        self.segments = {}
        for seg in SEGMENTS:  # right leg (far side) first, so the left leg is drawn over it
            side = "right" if seg.startswith("right") else "left"
            self.segments[seg] = ax.plot([], [], color=SIDE_COLOUR[side], lw=7 if seg == "HAT" else 5,
                                         solid_capstyle="round", zorder=2 if side == "right" else 4)[0]
        self.muscles = {name: ax.plot([], [], lw=3, solid_capstyle="round",
                                      zorder=3 if name.startswith("right") else 5)[0]
                        for name in frames.muscles}
        self.arrows = {side: ax.annotate("", xy=(0, 0), xytext=(0, 0), zorder=6,
                                         arrowprops=dict(arrowstyle="->", color="tab:green", lw=2))
                       for side in frames.force}
        self.stamp = ax.text(0.02, 0.96, "", transform=ax.transAxes, fontsize=11, family="monospace", va="top")
        self.fig.tight_layout()

    def draw(self, k: int) -> None:
        f = self.frames
        cx, cy = f.hip[k]
        x0, x1 = cx - VIEW_HALF_WIDTH_M, cx + VIEW_HALF_WIDTH_M
        ground_here = float(self.terrain.height(cx)) if self.terrain is not None else 0.0
        y0 = min(cy - VIEW_BELOW_HIP_M, ground_here - 0.15)
        self.ax.set_xlim(x0, x1)
        self.ax.set_ylim(y0, y0 + VIEW_BELOW_HIP_M + VIEW_ABOVE_HIP_M)
        for b, seg in enumerate(SEGMENTS):
            self.segments[seg].set_data(f.segments[k, b, :, 0], f.segments[k, b, :, 1])
        for name, line in self.muscles.items():
            ends = f.muscles[name][k]
            line.set_data(ends[:, 0], ends[:, 1])
            line.set_color(self.cmap(self.norm(f.activation[name][k])))
        for side, arrow in self.arrows.items():
            origin = f.force_origin[side][k]
            tip = origin + FORCE_SCALE_M_PER_N * f.force[side][k]
            arrow.xy = (tip[0], tip[1])
            arrow.set_position((origin[0], origin[1]))
            arrow.set_visible(bool(np.hypot(*f.force[side][k]) > 5.0))
        self.stamp.set_text(f"t = {f.time[k]:6.2f} s")

    def rgb(self, k: int) -> np.ndarray:
        """Frame k as an (h, w, 3) uint8 image."""
        self.draw(k)
        self.fig.canvas.draw()
        buf = np.asarray(self.fig.canvas.buffer_rgba())
        return np.ascontiguousarray(buf[:, :, :3])

    def png(self, k: int) -> bytes:
        self.draw(k)
        out = io.BytesIO()
        self.fig.savefig(out, format="png")
        return out.getvalue()

    def close(self) -> None:
        plt.close(self.fig)


def write_video(path: Path, figure: WalkerFigure, *, fps: float = FPS, progress: bool = True) -> Path:
    """Render every frame into `path` (.mp4 or .gif), atomically (a temporary file renamed at the end)."""
    from tqdm import tqdm

    path = Path(path)
    suffix = path.suffix.lower()
    tmp = path.with_name(f".{path.stem}.partial{suffix}")
    n = len(figure.frames.time)
    frames = tqdm(range(n), desc=f"animate {path.name}", unit="frame", disable=not progress, leave=False)
    if suffix == ".gif":
        from PIL import Image

        images = [Image.fromarray(figure.rgb(k)).quantize(colors=128, method=Image.Quantize.MEDIANCUT)
                  for k in frames]
        images[0].save(tmp, save_all=True, append_images=images[1:], duration=int(round(1000 / fps)), loop=0)
    elif suffix == ".mp4":
        import imageio_ffmpeg

        first = figure.rgb(0)
        h, w = first.shape[:2]
        h2, w2 = h - h % 2, w - w % 2  # yuv420p needs even sizes
        writer = imageio_ffmpeg.write_frames(str(tmp), (w2, h2), fps=fps, codec="libx264", pix_fmt_out="yuv420p",
                                             macro_block_size=1, output_params=["-f", "mp4"])
        writer.send(None)
        try:
            for k in frames:
                writer.send(np.ascontiguousarray((first if k == 0 else figure.rgb(k))[:h2, :w2]))
        finally:
            writer.close()
    else:
        raise ValueError(f"{path}: unknown video type {suffix!r}; expected .mp4 or .gif")
    tmp.replace(path)
    return path
