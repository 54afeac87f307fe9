"""The shared numpy rasteriser: coordinate mapping, each primitive, the font, buffer reuse and clipping."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
from gymnasium.error import DependencyNotInstalled

from hierac_envs._canvas import FONT_CHARS, GLYPH_HEIGHT, GLYPH_WIDTH, Canvas, HumanWindow, field_canvas, glyph

WHITE, RED, BLUE = (255, 255, 255), (200, 30, 30), (30, 30, 200)


@pytest.fixture
def canvas() -> Canvas:
    # 100 px per world unit, world [-1, 1]^2, y up
    c = Canvas(200, 200, x_range=(-1.0, 1.0), y_range=(-1.0, 1.0))
    c.clear(WHITE)
    return c


def painted(c: Canvas, rgb: tuple[int, int, int]) -> np.ndarray:
    """(H, W) bool: pixels of exactly this colour."""
    return (c.to_array(copy=False) == rgb).all(axis=2)


def test_world_to_pixel_mapping_has_y_up(canvas: Canvas) -> None:
    assert canvas.world_to_px((-1.0, 1.0)) == (0, 0)  # top-left
    assert canvas.world_to_px((0.999, -0.999)) == (199, 199)  # bottom-right
    assert canvas.world_to_px((0.0, 0.5)) == (100, 50)
    assert canvas.px_per_unit == (100.0, 100.0)


def test_to_array_is_a_copy_of_a_reused_buffer(canvas: Canvas) -> None:
    frame = canvas.to_array()
    assert frame.shape == (200, 200, 3) and frame.dtype == np.uint8
    live = canvas.to_array(copy=False)
    canvas.clear(RED)
    assert canvas.to_array(copy=False) is live, "the buffer is reused between frames"
    assert (frame == WHITE).all(), "a copied frame does not change with later drawing"
    assert (live == RED).all()


def test_filled_circle_area_and_centre(canvas: Canvas) -> None:
    canvas.circle((0.0, 0.0), 0.3, RED)
    mask = painted(canvas, RED)
    assert mask[100, 100] and mask[100, 100 + 29] and not mask[100, 100 + 31]
    assert abs(mask.sum() - np.pi * 30**2) < 0.03 * np.pi * 30**2


def test_ring_leaves_the_centre_empty(canvas: Canvas) -> None:
    canvas.circle((0.0, 0.0), 0.3, RED, filled=False, width_px=2)
    mask = painted(canvas, RED)
    assert not mask[100, 100] and mask[100, 100 + 29]
    assert abs(mask.sum() - 2 * np.pi * 30 * 2) < 0.15 * 2 * np.pi * 30 * 2


def test_sub_pixel_circle_paints_its_centre_pixel(canvas: Canvas) -> None:
    canvas.circle((0.5, 0.5), 0.0001, BLUE)
    col, row = canvas.world_to_px((0.5, 0.5))
    assert painted(canvas, BLUE)[row, col]


def test_line_is_connected_and_thick(canvas: Canvas) -> None:
    canvas.line((-0.5, -0.5), (0.5, 0.2), RED)
    mask = painted(canvas, RED)
    for end in ((-0.5, -0.5), (0.5, 0.2)):
        col, row = canvas.world_to_px(end)
        assert mask[min(row, 199), min(col, 199)]
    cols = np.nonzero(mask.any(axis=0))[0]
    assert cols.max() - cols.min() + 1 == len(cols), "no gap along the major axis"
    canvas.clear(WHITE)
    canvas.line((-0.5, 0.0), (0.5, 0.0), RED, width_px=3)
    assert painted(canvas, RED)[:, 100].sum() == 3


def test_arrow_has_a_shaft_and_a_head(canvas: Canvas) -> None:
    canvas.arrow((0.0, 0.0), (0.5, 0.0), RED)
    mask = painted(canvas, RED)
    assert mask[100, 100:150].all()  # the shaft along +x (y up: the same row)
    assert mask[:100, 140:150].any() and mask[101:, 140:150].any(), "two head strokes, above and below"
    canvas.arrow((0.0, 0.0), (0.0, 0.0), BLUE)  # a zero vector draws at most a dot, without error


def test_rect_outline_and_fill(canvas: Canvas) -> None:
    canvas.rect((-0.5, -0.5), (0.5, 0.5), RED, width_px=2)
    mask = painted(canvas, RED)
    assert mask[50:52, 50:150].all() and mask[148:150, 50:150].all() and not mask[100, 100]
    canvas.rect((-0.5, -0.5), (0.5, 0.5), BLUE, filled=True)
    assert painted(canvas, BLUE).sum() == 100 * 100


def test_font_has_every_required_character() -> None:
    for char in "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789.,:-+()=/ %":
        assert char in FONT_CHARS
    bitmaps = {char: glyph(char).tobytes() for char in FONT_CHARS}
    assert len(set(bitmaps.values())) == len(FONT_CHARS), "every glyph is distinct"
    assert all(glyph(c).any() for c in FONT_CHARS if c != " ")
    assert glyph("a").shape == (GLYPH_HEIGHT, GLYPH_WIDTH)
    assert np.array_equal(glyph("q"), glyph("Q")) and np.array_equal(glyph("~"), glyph("?"))


def test_text_blits_the_glyph_scaled(canvas: Canvas) -> None:
    canvas.text((10, 20), "A", RED, scale=2)
    mask = painted(canvas, RED)
    expected = glyph("A").repeat(2, axis=0).repeat(2, axis=1)
    assert np.array_equal(mask[20:34, 10:20], expected)
    assert mask.sum() == expected.sum()


def test_text_advances_and_breaks_lines(canvas: Canvas) -> None:
    canvas.text((0, 0), "I.\nI", RED)
    mask = painted(canvas, RED)
    assert np.array_equal(mask[0:7, 0:5], glyph("I")) and np.array_equal(mask[0:7, 6:11], glyph("."))
    assert np.array_equal(mask[9:16, 0:5], glyph("I"))


def test_drawing_off_the_frame_is_clipped(canvas: Canvas) -> None:
    canvas.circle((1.0, 1.0), 0.2, RED)
    canvas.circle((5.0, 5.0), 0.2, RED)
    canvas.line((-3.0, 0.0), (3.0, 0.3), RED, width_px=4)
    canvas.rect((-3.0, -3.0), (3.0, -0.9), BLUE, width_px=3)
    canvas.text((195, -3), "HELLO", RED, scale=3)
    canvas.text((-50, 300), "HELLO", RED)
    assert painted(canvas, RED)[0, 199]


def test_field_canvas_leaves_a_margin_and_a_text_strip() -> None:
    c = field_canvas((-1.0, 1.0), (-1.0, 1.0), px_per_unit=100, margin_px=10, hud_px=40)
    assert (c.width, c.height) == (220, 260)
    assert c.world_to_px((-1.0, 1.0)) == (10, 50)
    col, row = c.world_to_px((0.9999, -0.9999))
    assert (col, row) == (209, 249)


def test_invalid_canvas_arguments_raise() -> None:
    with pytest.raises(ValueError, match="positive"):
        Canvas(0, 10, (0.0, 1.0), (0.0, 1.0))
    with pytest.raises(ValueError, match="increasing"):
        Canvas(10, 10, (1.0, 0.0), (0.0, 1.0))


@pytest.mark.skipif(importlib.util.find_spec("pygame") is not None, reason="pygame is installed")
def test_human_window_without_pygame_names_the_fix() -> None:
    with pytest.raises(DependencyNotInstalled, match="pip install pygame"):
        HumanWindow("test", fps=10)
