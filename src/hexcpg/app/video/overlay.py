"""A text line drawn onto video frames: each character rendered once by
matplotlib into an alpha mask, then blitted per frame (a few numpy slices,
no drawing library per frame)."""
from __future__ import annotations

import numpy as np

#: Every character an overlay line may hold.
CHARSET = "0123456789.,:+-=/()% abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"


class TextOverlay:
    def __init__(self, size_px: int = 14, charset: str = CHARSET):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.glyphs: dict[str, np.ndarray] = {}
        h = int(size_px * 1.4)
        for ch in charset:
            fig = Figure(figsize=(size_px * 0.62 / 50, h / 50), dpi=50)
            fig.patch.set_alpha(0.0)  # only the glyph is opaque
            canvas = FigureCanvasAgg(fig)
            fig.text(0.5, 0.5, ch, fontsize=size_px * 72 / 50 * 0.9, family="DejaVu Sans Mono", ha="center",
                     va="center", color="black")
            canvas.draw()
            alpha = np.asarray(canvas.buffer_rgba())[..., 3].astype(np.float32) / 255.0
            self.glyphs[ch] = alpha
        self.height, self.width = next(iter(self.glyphs.values())).shape

    def draw(self, frame: np.ndarray, text: str, x: int = 8, y: int = 6) -> np.ndarray:
        """``text`` in black on a translucent white band, at pixel (x, y) of
        an (H, W, 3) uint8 frame (changed in place and returned)."""
        chars = [c for c in text if c in self.glyphs]
        w = min(len(chars) * self.width + 8, frame.shape[1] - x)
        h = min(self.height + 4, frame.shape[0] - y)
        if w <= 0 or h <= 0:
            return frame
        band = frame[y:y + h, x:x + w].astype(np.float32)
        band += (255.0 - band) * 0.7  # lighten what is behind the text
        for k, c in enumerate(chars):
            x0 = 4 + k * self.width
            if x0 + self.width > w:
                break
            a = self.glyphs[c][: h - 2, :]
            band[2:2 + a.shape[0], x0:x0 + self.width] *= (1.0 - a)[..., None]
        frame[y:y + h, x:x + w] = band.astype(np.uint8)
        return frame
