"""A tiny pure-numpy RGB canvas for the bundled envs' ``rgb_array`` rendering.

The canvas maps a rectangle of world coordinates (y up) onto a ``(H, W, 3) uint8`` pixel buffer (row 0 at
the top) that is allocated once and reused for every frame. Shapes are drawn with vectorised numpy over
their bounding box (circles) or over sampled points (lines), never with a per-pixel python loop.

Example::

    canvas = Canvas(400, 400, x_range=(-1.0, 1.0), y_range=(-1.0, 1.0))
    canvas.clear((255, 255, 255))
    canvas.circle((0.0, 0.0), 0.05, (40, 110, 230))
    canvas.arrow((0.0, 0.0), (0.2, 0.1), (200, 30, 30))
    canvas.text((4, 4), "MOVE(0.30)", (0, 0, 0), scale=2)
    frame = canvas.to_array()  # (400, 400, 3) uint8, a copy
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import logger
from gymnasium.error import DependencyNotInstalled

RGB = Sequence[int]
XY = Sequence[float]

GLYPH_WIDTH = 5
GLYPH_HEIGHT = 7
GLYPH_ADVANCE = 6  # pixels per character at scale 1: glyph plus one blank column
ARROW_HEAD_ANGLE = np.deg2rad(28.0)
ARROW_HEAD_MAX_PX = 9.0

# one palette for every bundled env, so that a frame reads the same across tasks
BACKGROUND_RGB = (225, 228, 232)
FIELD_RGB = (250, 250, 246)
BORDER_RGB = (60, 60, 60)
TEXT_RGB = (20, 20, 20)
AGENT_RGB = (40, 110, 230)  # the agent is always drawn last, on top, in this colour
TARGET_RGB = (220, 50, 40)
ACTION_RGB = (240, 150, 0)
HIT_RGB = (30, 170, 60)

# 5x7 bitmap font: seven rows per glyph, bit 4 is the leftmost pixel. Lower case maps to upper case;
# an unknown character is drawn as "?".
_FONT_ROWS: dict[str, tuple[int, ...]] = {
    "A": (0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11),
    "B": (0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E),
    "C": (0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E),
    "D": (0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C),
    "E": (0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F),
    "F": (0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10),
    "G": (0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F),
    "H": (0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11),
    "I": (0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E),
    "J": (0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C),
    "K": (0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11),
    "L": (0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F),
    "M": (0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11),
    "N": (0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11),
    "O": (0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E),
    "P": (0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10),
    "Q": (0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D),
    "R": (0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11),
    "S": (0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E),
    "T": (0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04),
    "U": (0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E),
    "V": (0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04),
    "W": (0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A),
    "X": (0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11),
    "Y": (0x11, 0x11, 0x0A, 0x04, 0x04, 0x04, 0x04),
    "Z": (0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F),
    "0": (0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E),
    "1": (0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E),
    "2": (0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F),
    "3": (0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E),
    "4": (0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02),
    "5": (0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E),
    "6": (0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E),
    "7": (0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08),
    "8": (0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E),
    "9": (0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C),
    ".": (0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C),
    ",": (0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08),
    ":": (0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00),
    "-": (0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00),
    "+": (0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00),
    "(": (0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02),
    ")": (0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08),
    "=": (0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00),
    "/": (0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00),
    " ": (0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00),
    "%": (0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03),
    "?": (0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04),
    "!": (0x04, 0x04, 0x04, 0x04, 0x04, 0x00, 0x04),
    "_": (0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F),
    "[": (0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E),
    "]": (0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E),
    "<": (0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02),
    ">": (0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08),
    "*": (0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00),
    "'": (0x04, 0x04, 0x08, 0x00, 0x00, 0x00, 0x00),
}
FONT_CHARS = "".join(_FONT_ROWS)
_GLYPH_INDEX = {char: i for i, char in enumerate(FONT_CHARS)}
_BITS = 1 << np.arange(GLYPH_WIDTH - 1, -1, -1)  # (5,) leftmost pixel first
# (n_glyphs, 7, 5) bool
_GLYPHS = (np.array(list(_FONT_ROWS.values()))[:, :, None] & _BITS) > 0


def glyph(char: str) -> np.ndarray:
    """Returns the ``(7, 5)`` bool bitmap of one character (lower case as upper, unknown as "?")."""
    return _GLYPHS[_GLYPH_INDEX.get(char.upper(), _GLYPH_INDEX["?"])]


class Canvas:
    """An RGB pixel buffer with world coordinates (y up) and a few vectorised drawing primitives.

    Args:
        width_px: Width of the frame in pixels.
        height_px: Height of the frame in pixels.
        x_range: World x at the left and the right edge of the frame.
        y_range: World y at the bottom and the top edge of the frame.
    """

    def __init__(
        self,
        width_px: int,
        height_px: int,
        x_range: tuple[float, float],
        y_range: tuple[float, float],
    ) -> None:
        if width_px <= 0 or height_px <= 0:
            raise ValueError(f"Canvas size must be positive, got {width_px}x{height_px} pixels")
        if not (x_range[0] < x_range[1] and y_range[0] < y_range[1]):
            raise ValueError(f"Canvas ranges must be increasing, got x_range={x_range}, y_range={y_range}")
        self.width = int(width_px)
        self.height = int(height_px)
        self.x_range = (float(x_range[0]), float(x_range[1]))
        self.y_range = (float(y_range[0]), float(y_range[1]))
        self._sx = self.width / (self.x_range[1] - self.x_range[0])  # pixels per world unit in x
        self._sy = self.height / (self.y_range[1] - self.y_range[0])  # pixels per world unit in y
        self._buf = np.zeros((self.height, self.width, 3), dtype=np.uint8)

    @property
    def px_per_unit(self) -> tuple[float, float]:
        """Pixels per world unit along x and along y."""
        return self._sx, self._sy

    def _to_px(self, xy: XY) -> tuple[float, float]:
        """World point -> continuous pixel coordinates (column, row); pixel (c, r) spans [c, c+1)."""
        return (xy[0] - self.x_range[0]) * self._sx, (self.y_range[1] - xy[1]) * self._sy

    def world_to_px(self, xy: XY) -> tuple[int, int]:
        """Returns the integer pixel ``(column, row)`` that contains the world point ``xy``."""
        col, row = self._to_px(xy)
        return int(np.floor(col)), int(np.floor(row))

    def clear(self, rgb: RGB) -> None:
        """Fills the whole frame with one colour."""
        self._buf[...] = rgb

    def circle(self, center_xy: XY, radius_world: float, rgb: RGB, filled: bool = True, width_px: int = 1) -> None:
        """Draws a disc (or, with ``filled=False``, a ring ``width_px`` wide) of a world radius.

        A circle smaller than a pixel still paints the pixel that holds its centre.
        """
        cx, cy = self._to_px(center_xy)
        rx = max(radius_world * self._sx, 0.5)
        ry = max(radius_world * self._sy, 0.5)
        c0, c1 = max(int(np.floor(cx - rx)), 0), min(int(np.ceil(cx + rx)) + 1, self.width)
        r0, r1 = max(int(np.floor(cy - ry)), 0), min(int(np.ceil(cy + ry)) + 1, self.height)
        if c0 >= c1 or r0 >= r1:
            return
        dx = (np.arange(c0, c1) + 0.5 - cx) / rx  # (w,)
        dy = (np.arange(r0, r1) + 0.5 - cy) / ry  # (h,)
        q = dy[:, None] ** 2 + dx[None, :] ** 2  # (h, w) squared normalised radius
        mask = q <= 1.0
        if not filled:
            inner = max(1.0 - width_px / min(rx, ry), 0.0)
            mask &= q >= inner**2
        if filled and c0 <= cx < c1 and r0 <= cy < r1:
            mask[int(cy) - r0, int(cx) - c0] = True  # a sub-pixel disc still shows
        self._buf[r0:r1, c0:c1][mask] = rgb

    def line(self, p0: XY, p1: XY, rgb: RGB, width_px: int = 1) -> None:
        """Draws a straight segment between two world points, ``width_px`` pixels thick."""
        c0, r0 = self._to_px(p0)
        c1, r1 = self._to_px(p1)
        self._segment_px(c0, r0, c1, r1, rgb, width_px)

    def _segment_px(self, c0: float, r0: float, c1: float, r1: float, rgb: RGB, width_px: int) -> None:
        # one sample per pixel along the major axis, stamped with a width_px x width_px square
        n = int(np.ceil(max(abs(c1 - c0), abs(r1 - r0)))) + 1
        t = np.linspace(0.0, 1.0, n)
        cols = np.floor(c0 + t * (c1 - c0)).astype(np.intp)
        rows = np.floor(r0 + t * (r1 - r0)).astype(np.intp)
        if width_px > 1:
            offsets = np.arange(width_px) - (width_px - 1) // 2
            cols = (cols[:, None, None] + offsets[None, None, :]).repeat(width_px, axis=1).ravel()
            rows = (rows[:, None, None] + offsets[None, :, None]).repeat(width_px, axis=2).ravel()
        inside = (cols >= 0) & (cols < self.width) & (rows >= 0) & (rows < self.height)
        self._buf[rows[inside], cols[inside]] = rgb

    def arrow(self, start_xy: XY, vector_xy: XY, rgb: RGB, width_px: int = 1) -> None:
        """Draws an arrow from ``start_xy`` along ``vector_xy`` (world units) with a two-stroke head."""
        c0, r0 = self._to_px(start_xy)
        c1, r1 = self._to_px((start_xy[0] + vector_xy[0], start_xy[1] + vector_xy[1]))
        self._segment_px(c0, r0, c1, r1, rgb, width_px)
        length = float(np.hypot(c1 - c0, r1 - r0))
        if length < 1.0:
            return
        head = min(ARROW_HEAD_MAX_PX, 0.4 * length)
        back = np.arctan2(r0 - r1, c0 - c1)  # direction from the tip back to the start, in pixel space
        for side in (-ARROW_HEAD_ANGLE, ARROW_HEAD_ANGLE):
            a = back + side
            self._segment_px(c1, r1, c1 + head * np.cos(a), r1 + head * np.sin(a), rgb, width_px)

    def rect(self, xy_min: XY, xy_max: XY, rgb: RGB, filled: bool = False, width_px: int = 1) -> None:
        """Draws an axis-aligned rectangle between two world corners (outline ``width_px`` wide)."""
        ca, ra = self._to_px((xy_min[0], xy_max[1]))  # top-left corner in pixels
        cb, rb = self._to_px((xy_max[0], xy_min[1]))  # bottom-right corner in pixels
        c0, c1 = max(int(np.floor(ca)), 0), min(int(np.ceil(cb)), self.width)
        r0, r1 = max(int(np.floor(ra)), 0), min(int(np.ceil(rb)), self.height)
        if c0 >= c1 or r0 >= r1:
            return
        if filled:
            self._buf[r0:r1, c0:c1] = rgb
            return
        w = max(int(width_px), 1)
        self._buf[r0 : r0 + w, c0:c1] = rgb
        self._buf[max(r1 - w, r0) : r1, c0:c1] = rgb
        self._buf[r0:r1, c0 : c0 + w] = rgb
        self._buf[r0:r1, max(c1 - w, c0) : c1] = rgb

    def text(self, pixel_xy: tuple[int, int], string: str, rgb: RGB, scale: int = 1) -> None:
        """Writes ``string`` with its top-left corner at pixel ``(column, row)`` in the 5x7 font.

        Characters advance ``6 * scale`` pixels; ``"\\n"`` starts a new line ``9 * scale`` pixels lower.
        Whatever falls outside the frame is cut off.
        """
        scale = max(int(scale), 1)
        col, row = int(pixel_xy[0]), int(pixel_xy[1])
        for line_no, line in enumerate(string.split("\n")):
            top = row + line_no * (GLYPH_HEIGHT + 2) * scale
            for i, char in enumerate(line):
                if char != " ":
                    self._blit(glyph(char), col + i * GLYPH_ADVANCE * scale, top, rgb, scale)

    def _blit(self, bitmap: np.ndarray, col: int, row: int, rgb: RGB, scale: int) -> None:
        if scale > 1:
            bitmap = bitmap.repeat(scale, axis=0).repeat(scale, axis=1)
        h, w = bitmap.shape
        c0, c1 = max(col, 0), min(col + w, self.width)
        r0, r1 = max(row, 0), min(row + h, self.height)
        if c0 >= c1 or r0 >= r1:
            return
        self._buf[r0:r1, c0:c1][bitmap[r0 - row : r1 - row, c0 - col : c1 - col]] = rgb

    def to_array(self, copy: bool = True) -> np.ndarray:
        """Returns the frame as a ``(H, W, 3) uint8`` array: a copy, or with ``copy=False`` the live buffer."""
        return self._buf.copy() if copy else self._buf


def field_canvas(
    x_range: tuple[float, float],
    y_range: tuple[float, float],
    px_per_unit: float,
    margin_px: int = 16,
    hud_px: int = 48,
) -> Canvas:
    """Returns a canvas showing a rectangular field with a margin around it and a text strip on top.

    The field's top-left corner is at pixel ``(margin_px, hud_px + margin_px)``; the strip above it, rows
    ``0 .. hud_px``, holds the text written with :meth:`Canvas.text`.
    """
    width = round((x_range[1] - x_range[0]) * px_per_unit) + 2 * margin_px
    height = round((y_range[1] - y_range[0]) * px_per_unit) + 2 * margin_px + hud_px
    pad = margin_px / px_per_unit
    top = y_range[1] + (margin_px + hud_px) / px_per_unit
    return Canvas(width, height, (x_range[0] - pad, x_range[1] + pad), (y_range[0] - pad, top))


class HumanWindow:
    """Shows frames in a pygame window; pygame is optional, so it is imported only here.

    Args:
        title: Window caption.
        fps: Frames per second to keep to (the env's ``metadata["render_fps"]``).

    Raises:
        DependencyNotInstalled: pygame is not importable.
    """

    def __init__(self, title: str, fps: int) -> None:
        try:
            import pygame
        except ImportError as error:
            raise DependencyNotInstalled(
                f'render_mode="human" for {title} needs pygame, which hierac_envs does not depend on: '
                'run `pip install pygame`, or use render_mode="rgb_array" and show the frames yourself'
            ) from error
        self._pygame: Any = pygame
        self._title = title
        self._fps = fps
        self._screen: Any = None
        self._clock: Any = None

    def show(self, frame: np.ndarray) -> None:
        """Displays one ``(H, W, 3) uint8`` frame and waits to keep the frame rate."""
        pygame = self._pygame
        if self._screen is None:
            pygame.init()
            pygame.display.set_caption(self._title)
            self._screen = pygame.display.set_mode((frame.shape[1], frame.shape[0]))
            self._clock = pygame.time.Clock()
        pygame.event.pump()
        pygame.surfarray.blit_array(self._screen, frame.transpose(1, 0, 2))
        pygame.display.flip()
        self._clock.tick(self._fps)

    def close(self) -> None:
        """Closes the window (a no-op if no frame was shown)."""
        if self._screen is not None:
            self._pygame.display.quit()
            self._pygame.quit()
            self._screen = None


class CanvasRenderMixin:
    """``render()`` and ``close()`` for a ``gymnasium.Env`` that draws its frames on a field canvas.

    The env calls :meth:`_setup_rendering` in ``__init__`` and implements ``_draw() -> (H, W, 3) uint8``;
    ``render()`` then returns the frame (``"rgb_array"``) or shows it (``"human"``, needs pygame).
    Put the mixin before ``gymnasium.Env`` in the bases so that its ``render`` and ``close`` win.
    """

    metadata: dict[str, Any]
    render_mode: str | None
    canvas: Canvas | None
    _window: HumanWindow | None

    def _setup_rendering(
        self,
        render_mode: str | None,
        env_id: str,
        x_range: tuple[float, float],
        y_range: tuple[float, float],
        px_per_unit: float,
    ) -> None:
        """Checks ``render_mode`` and builds the canvas (and the window for ``"human"``)."""
        modes = self.metadata["render_modes"]
        if render_mode is not None and render_mode not in modes:
            raise ValueError(f"{env_id}: render_mode must be one of {modes} or None, got {render_mode!r}")
        self.render_mode = render_mode
        self._env_id = env_id
        self.canvas = None if render_mode is None else field_canvas(x_range, y_range, px_per_unit)
        self._window = HumanWindow(env_id, self.metadata["render_fps"]) if render_mode == "human" else None

    def _draw(self) -> np.ndarray:
        raise NotImplementedError

    def _field(self, xy_min: tuple[float, float], xy_max: tuple[float, float]) -> Canvas:
        """The canvas, cleared, with the field rectangle and its border drawn: where every ``_draw`` starts."""
        canvas = self.canvas
        assert canvas is not None  # built in _setup_rendering whenever render_mode is set
        canvas.clear(BACKGROUND_RGB)
        canvas.rect(xy_min, xy_max, FIELD_RGB, filled=True)
        canvas.rect(xy_min, xy_max, BORDER_RGB, width_px=2)
        return canvas

    def render(self) -> np.ndarray | None:
        """Returns the current frame (``"rgb_array"``), or shows it and returns None (``"human"``)."""
        if self.render_mode is None:
            logger.warn(f"{self._env_id}: render() was called without a render_mode; make the env with one")
            return None
        frame = self._draw()
        if self._window is not None:
            self._window.show(frame)
            return None
        return frame

    def close(self) -> None:
        """Closes the human-mode window, if any."""
        if self._window is not None:
            self._window.close()
