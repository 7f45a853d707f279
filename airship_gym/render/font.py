"""Text for the fast renderer: glyph coverage masks of DejaVu Sans Mono (the font matplotlib
ships), rasterized once per character and size by FreeType (``matplotlib.ft2font``).

A line of text is its glyphs' cells side by side (monospace: one advance per character), so
a status line costs one concatenation, not a layout (FreeType lays out a 50-character line
in ~3 ms; the cells of it cost ~20 us). The font is loaded on first use, once per process.
"""

from __future__ import annotations

import math
from functools import cache, lru_cache
from pathlib import Path

import numpy as np

DEFAULT_SIZE = 11
"""Default text size: the line height in pixels is about 1.3 of it."""
_DPI = 72


@cache
def _face(size: int):
    import matplotlib
    from matplotlib.ft2font import FT2Font

    face = FT2Font(str(Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSansMono.ttf"))
    face.set_size(size, _DPI)
    return face


@cache
def metrics(size: int = DEFAULT_SIZE) -> tuple[int, int, int]:
    """``(cell width, cell height, baseline row)`` of the font at ``size`` [px]."""
    face = _face(size)
    scale = size / face.units_per_EM  # pixels per font unit at 72 dpi
    ascent = math.ceil(face.ascender * scale)
    descent = math.ceil(-face.descender * scale)
    advance = round(face.load_char(ord("M")).horiAdvance / 64)
    return advance, ascent + descent, ascent


@lru_cache(maxsize=4096)
def glyph(char: str, size: int = DEFAULT_SIZE) -> np.ndarray:
    """The coverage mask ``(cell height, cell width)`` float32 in [0, 1] of ``char``'s cell."""
    width, height, baseline = metrics(size)
    cell = np.zeros((height, width), dtype=np.float32)
    if char == " " or not char.isprintable():
        return cell
    face = _face(size)
    face.set_text(char, 0.0)
    face.draw_glyphs_to_bitmap(antialiased=True)
    image = np.asarray(face.get_image(), dtype=np.float32) / 255.0
    h, w = image.shape
    top = baseline + round(face.get_descent() / 64) - h
    left = math.floor(face.load_char(ord(char)).horiBearingX / 64)
    ya, yb = max(top, 0), min(top + h, height)
    xa, xb = max(left, 0), min(left + w, width)
    if ya < yb and xa < xb:
        cell[ya:yb, xa:xb] = image[ya - top : yb - top, xa - left : xb - left]
    return cell


@lru_cache(maxsize=256)
def _cached_mask(text: str, size: int) -> np.ndarray:
    return np.concatenate([glyph(c, size) for c in text], axis=1)


def text_mask(text: str, size: int = DEFAULT_SIZE) -> np.ndarray:
    """Coverage ``(cell height, len(text) * cell width)`` of one line of ``text``."""
    if not text:
        _width, height, _ = metrics(size)
        return np.zeros((height, 0), dtype=np.float32)
    if len(text) <= 24:  # labels and legends repeat: keep them
        return _cached_mask(text, size)
    return np.concatenate([glyph(c, size) for c in text], axis=1)


def text_width(text: str, size: int = DEFAULT_SIZE) -> int:
    """Width of ``text`` [px]."""
    return len(text) * metrics(size)[0]


@lru_cache(maxsize=4096)
def _glyph_levels(char: str, size: int) -> np.ndarray:
    return (glyph(char, size) * 255.0 + 0.5).astype(np.uint8)


def coverage_levels(text: str, size: int = DEFAULT_SIZE) -> np.ndarray:
    """:func:`text_mask` as uint8 levels 0-255 (for a look-up table)."""
    if not text:
        return np.zeros((metrics(size)[1], 0), dtype=np.uint8)
    if len(text) <= 32:  # labels and slowly changing readings repeat: keep them
        return _cached_levels(text, size)
    return np.concatenate([_glyph_levels(c, size) for c in text], axis=1)


@lru_cache(maxsize=1024)
def _cached_levels(text: str, size: int) -> np.ndarray:
    return np.concatenate([_glyph_levels(c, size) for c in text], axis=1)


class _Atlas:
    """The glyph cells of one size as rows of a uint8 array (slot 0: blank), grown as new
    characters appear, for the compiled text loop."""

    def __init__(self, size: int) -> None:
        width, height, _ = metrics(size)
        self.size = size
        self.cells = np.zeros((128, height, width), dtype=np.uint8)
        self.slots: dict[str, int] = {" ": 0}

    def codes(self, text: str) -> np.ndarray:
        slots = self.slots
        for c in text:
            if c not in slots:
                slot = len(slots)
                if slot >= len(self.cells):
                    self.cells = np.concatenate([self.cells, np.zeros_like(self.cells)])
                self.cells[slot] = _glyph_levels(c, self.size)
                slots[c] = slot
        return np.array([slots[c] for c in text], dtype=np.int64)


_ATLASES: dict[int, _Atlas] = {}


def atlas_codes(text: str, size: int = DEFAULT_SIZE) -> tuple[np.ndarray, np.ndarray]:
    """``(cells, codes)``: the glyph atlas of ``size`` and the slots of ``text``'s
    characters in it."""
    atlas = _ATLASES.get(size)
    if atlas is None:
        atlas = _ATLASES[size] = _Atlas(size)
    codes = _CODES.get((text, size))
    if codes is None:
        codes = atlas.codes(text)
        if len(_CODES) > 2048:
            _CODES.clear()
        _CODES[(text, size)] = codes
    return atlas.cells, codes


_CODES: dict[tuple[str, int], np.ndarray] = {}
