"""`reflexwalk animate RUN_DIR`: the walker as a video (MP4 through imageio-ffmpeg's ffmpeg, or GIF through Pillow).

Each frame: the planar body at its true proportions (equal axis scales), the terrain profile with a distance
mark every metre, the ground force of each foot as an arrow, each muscle as a line coloured by its activation
(schematic paths, see geometry.py), the time; the camera follows the hip.

Speed: the figure (frame, title, colour bar, scale bar) is drawn once and saved; each frame restores that
background and draws only the moving artists (blitting), and its RGBA buffer goes to ffmpeg as it is. Redrawing
the whole figure per frame (tick labels, colour bar) cost ~20x more, which is why the axes carry no tick labels:
a 1 m scale bar and the distance marks on the ground give the scale instead.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.backend_bases import GraphicsContextBase, RendererBase  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.colors import LinearSegmentedColormap, Normalize  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.font_manager import FontProperties  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

from reflexwalk.mechanics import Terrain  # noqa: E402

from ..runs.channels import SEGMENTS  # noqa: E402
from .geometry import FORCE_SCALE_M_PER_N, WalkerFrames  # noqa: E402
from .palette import (  # noqa: E402
    ACTIVATION_SCALE,
    FORCE_COLOUR,
    HAT_COLOUR,
    SIDE_COLOUR,
    TERRAIN_FILL,
    TERRAIN_LINE,
)

FPS = 25.0
VIEW_HALF_WIDTH_M = 1.9
VIEW_BELOW_HIP_M = 1.25
VIEW_ABOVE_HIP_M = 1.0
FORCE_MIN_N = 5.0  # arrows below this are hidden
ACTIVATION_CMAP = LinearSegmentedColormap.from_list("activation", list(ACTIVATION_SCALE))


def camera(frames: WalkerFrames, terrain: Terrain | None) -> tuple[np.ndarray, np.ndarray]:
    """(n,) left and bottom edges of the view: it follows the hip and keeps the ground under it in sight."""
    cx, cy = frames.hip[:, 0], frames.hip[:, 1]
    ground = terrain.height(cx) if terrain is not None else np.zeros_like(cx)
    return cx - VIEW_HALF_WIDTH_M, np.minimum(cy - VIEW_BELOW_HIP_M, ground - 0.15)


class BitmapText:
    """Monospace text drawn from glyph images rendered once (`renderer.draw_image` per character).

    A Text artist lays out and rasterises every glyph on every draw: the time stamp and the distance labels
    were over half of a frame's cost; a cached glyph costs microseconds.
    """

    def __init__(self, fontsize: float, colour: str, dpi: float) -> None:
        self.fontsize, self.colour, self.dpi = fontsize, colour, dpi
        probe = Figure(dpi=dpi)
        renderer = FigureCanvasAgg(probe).get_renderer()
        prop = FontProperties(family="monospace", size=fontsize)
        w10, self.height, self.descent = renderer.get_text_width_height_descent("0" * 10, prop, ismath=False)
        self.advance = w10 / 10
        self.box = (int(np.ceil(self.height)) + 3, int(np.ceil(self.advance)) + 3)  # (h, w) px of a glyph image
        self.glyphs: dict[str, np.ndarray] = {}

    def _glyph(self, char: str) -> np.ndarray:
        if char not in self.glyphs:
            h, w = self.box
            fig = Figure(figsize=(w / self.dpi, h / self.dpi), dpi=self.dpi)
            fig.patch.set_alpha(0.0)
            canvas = FigureCanvasAgg(fig)
            fig.text(1 / w, (1 + self.descent) / h, char, fontsize=self.fontsize, color=self.colour,
                     family="monospace")
            canvas.draw()
            # the canvas' rows run top to bottom; draw_image's from the bottom up
            self.glyphs[char] = np.ascontiguousarray(np.asarray(canvas.buffer_rgba())[::-1])
        return self.glyphs[char]

    def width(self, text: str) -> float:
        return self.advance * len(text)

    def draw(self, renderer: RendererBase, gc: GraphicsContextBase, text: str, x: float, y: float) -> None:
        """Draw `text` with the bottom left of its line box at display point (x, y)."""
        for i, char in enumerate(text):
            if char != " ":
                renderer.draw_image(gc, round(x + i * self.advance) - 1, round(y) - 1, self._glyph(char))


class WalkerFigure:
    """A matplotlib figure drawn once; each frame moves the camera and redraws only the walker (blitting)."""

    def __init__(self, frames: WalkerFrames, terrain: Terrain | None, title: str, size_px: tuple[int, int]) -> None:
        self.frames = frames
        dpi = 100
        self.fig, self.ax = plt.subplots(figsize=(size_px[0] / dpi, size_px[1] / dpi), dpi=dpi)
        ax = self.ax
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlim(0, 2 * VIEW_HALF_WIDTH_M)
        ax.set_ylim(0, VIEW_BELOW_HIP_M + VIEW_ABOVE_HIP_M)
        ax.set_title(title, fontsize=10)
        ax.set_xticks([])
        ax.set_yticks([])
        sm = plt.cm.ScalarMappable(norm=Normalize(0.0, 1.0), cmap=ACTIVATION_CMAP)
        self.fig.colorbar(sm, ax=ax, fraction=0.03, pad=0.02, label="muscle activation")
        self.x0, self.y0 = camera(frames, terrain)
        # the ground of the whole walk in world coordinates; each frame draws only the part in view
        xs = frames.segments[..., 0]
        self.gx = np.linspace(float(xs.min()) - 3.0, float(xs.max()) + 3.0, max(400, int(40 * (np.ptp(xs) + 6.0))))
        self.gy = terrain.height(self.gx) if terrain is not None else np.zeros_like(self.gx)
        self.ground_fill = ax.add_patch(Polygon(np.zeros((3, 2)), closed=True, color=TERRAIN_FILL, lw=0))
        self.ground_line = ax.plot([], [], color=TERRAIN_LINE, lw=1.5)[0]
        # a distance mark every metre along the ground, so the scrolling ground shows the walk's progress
        self.marks = [(m, float(np.interp(m, self.gx, self.gy)))
                      for m in range(int(np.ceil(self.gx[0])), int(np.floor(self.gx[-1])) + 1)]
        self.mark_ticks = ax.add_collection(LineCollection([[(m, h), (m, h - 0.06)] for m, h in self.marks],
                                                           colors=TERRAIN_LINE, linewidths=1))
        self.mark_text = BitmapText(8, "0.3", dpi)
        self.stamp_text = BitmapText(11, "black", dpi)
        # one line collection per depth layer (far leg, its muscles, near leg and HAT, its muscles): four draw
        # calls a frame instead of 21 lines
        self.far = [b for b, seg in enumerate(SEGMENTS) if seg.startswith("right")]
        self.near = [b for b, seg in enumerate(SEGMENTS) if not seg.startswith("right")]
        self.bones = {}
        for layer, idx, z in (("far", self.far, 2), ("near", self.near, 4)):
            colours = [HAT_COLOUR if b == 0 else SIDE_COLOUR[SEGMENTS[b].split("_")[0]] for b in idx]
            widths = [7 if b == 0 else 5 for b in idx]
            self.bones[layer] = ax.add_collection(LineCollection([], colors=colours, linewidths=widths,
                                                                 capstyle="round", zorder=z))
        self.muscle_names = {"far": [n for n in frames.muscles if n.startswith("right")],
                             "near": [n for n in frames.muscles if not n.startswith("right")]}
        self.muscle_lines = {layer: ax.add_collection(LineCollection([], linewidths=3, capstyle="round", zorder=z))
                             for layer, z in (("far", 3), ("near", 5))}
        self.muscle_rgba = {layer: np.stack([ACTIVATION_CMAP(frames.activation[n]) for n in names], axis=1)
                            for layer, names in self.muscle_names.items()}  # (n frames, muscles, 4)
        self.arrows = {side: ax.annotate("", xy=(0, 0), xytext=(0, 0), zorder=6,
                                         arrowprops=dict(arrowstyle="-|>", color=FORCE_COLOUR, lw=2))
                       for side in frames.force}
        # a 1 m scale bar, fixed on screen at the top right (x and y have the same scale)
        bar = 1.0 / (2 * VIEW_HALF_WIDTH_M)
        ax.plot([0.97 - bar, 0.97], [0.93, 0.93], color="0.2", lw=2, transform=ax.transAxes)
        ax.text(0.97 - bar / 2, 0.94, "1 m", ha="center", va="bottom", fontsize=9, color="0.2", transform=ax.transAxes)
        self.layers = [self.ground_fill, self.ground_line, self.mark_ticks, self.bones["far"],
                       self.muscle_lines["far"], self.bones["near"], self.muscle_lines["near"]]
        self.overlay = [*self.arrows.values()]
        for artist in [*self.layers, *self.overlay]:
            artist.set_animated(True)
            artist.set_in_layout(False)  # the ground spans the whole walk, far outside the view
        self.fig.tight_layout()
        self.fig.canvas.draw()
        self.background = self.fig.canvas.copy_from_bbox(self.fig.bbox)

    def draw(self, k: int) -> None:
        """Draw frame k into the canvas' buffer."""
        f = self.frames
        x0, y0 = float(self.x0[k]), float(self.y0[k])
        x1 = x0 + 2 * VIEW_HALF_WIDTH_M
        self.ax.set_xlim(x0, x1)
        self.ax.set_ylim(y0, y0 + VIEW_BELOW_HIP_M + VIEW_ABOVE_HIP_M)
        i0, i1 = np.searchsorted(self.gx, (x0 - 0.1, x1 + 0.1))
        gx, gy = self.gx[max(i0 - 1, 0):i1 + 1], self.gy[max(i0 - 1, 0):i1 + 1]
        self.ground_line.set_data(gx, gy)
        floor = float(gy.min()) - 3.0
        self.ground_fill.set_xy(np.vstack([np.column_stack((gx, gy)), [(gx[-1], floor), (gx[0], floor)]]))
        for layer, idx in (("far", self.far), ("near", self.near)):
            self.bones[layer].set_segments(f.segments[k, idx])
            self.muscle_lines[layer].set_segments([f.muscles[n][k] for n in self.muscle_names[layer]])
            self.muscle_lines[layer].set_color(self.muscle_rgba[layer][k])
        for side, arrow in self.arrows.items():
            origin = f.force_origin[side][k]
            tip = origin + FORCE_SCALE_M_PER_N * f.force[side][k]
            arrow.xy = (tip[0], tip[1])
            arrow.set_position((origin[0], origin[1]))
            arrow.set_visible(bool(np.hypot(*f.force[side][k]) > FORCE_MIN_N))
        canvas = self.fig.canvas
        canvas.restore_region(self.background)
        ax = self.ax
        for artist in self.layers:
            ax.draw_artist(artist)
        renderer = canvas.get_renderer()
        gc = renderer.new_gc()
        gc.set_clip_rectangle(ax.bbox)
        for m, h in self.marks:
            if x0 - 0.3 < m < x1 + 0.3:  # only the marks in view, centred under their tick
                label = f"{m} m"
                px, py = ax.transData.transform((m, h - 0.08))
                self.mark_text.draw(renderer, gc, label, px - self.mark_text.width(label) / 2,
                                    py - self.mark_text.height)
        for artist in self.overlay:
            ax.draw_artist(artist)
        px, py = ax.transAxes.transform((0.02, 0.96))
        self.stamp_text.draw(renderer, gc, f"t = {f.time[k]:6.2f} s", px, py - self.stamp_text.height)
        gc.restore()

    def rgba(self, k: int) -> np.ndarray:
        """Frame k as an (h, w, 4) uint8 view of the canvas buffer (valid until the next frame is drawn)."""
        self.draw(k)
        return np.asarray(self.fig.canvas.buffer_rgba())

    def rgb(self, k: int) -> np.ndarray:
        """Frame k as an (h, w, 3) uint8 image (a copy)."""
        return np.ascontiguousarray(self.rgba(k)[:, :, :3])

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

        h, w = figure.rgba(0).shape[:2]
        h2, w2 = h - h % 2, w - w % 2  # yuv420p needs even sizes
        writer = imageio_ffmpeg.write_frames(str(tmp), (w2, h2), fps=fps, codec="libx264", pix_fmt_in="rgba",
                                             pix_fmt_out="yuv420p", macro_block_size=1,
                                             # veryfast: a third of the default preset's encoding time
                                             output_params=["-preset", "veryfast", "-f", "mp4"])
        writer.send(None)
        try:
            for k in frames:
                image = figure.rgba(k)
                # ffmpeg converts RGBA itself; the buffer goes as it is unless an odd size must be cropped
                writer.send(image if (h2, w2) == (h, w) else np.ascontiguousarray(image[:h2, :w2]))
        finally:
            writer.close()
    else:
        raise ValueError(f"{path}: unknown video type {suffix!r}; expected .mp4 or .gif")
    tmp.replace(path)
    return path
