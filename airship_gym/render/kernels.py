"""The compiled pixel loops of :mod:`airship_gym.render.raster` (numba, cached on disk like
the env steps: :mod:`airship_gym.jit`).

Every shape is drawn over its bounding box clipped to a rectangle ``(left, top, right,
bottom)`` of the image: a pixel's coverage comes from its center's signed distance to the
shape (one pixel of anti-aliased edge), and the color is blended once per pixel. A stroke's
segments first take the largest coverage of each pixel in a scratch array ``cov`` (zero
outside a call), so joints are not blended twice; a trace keeps its ``cov`` across calls
and blends from the image ``base`` (a path drawn piece by piece looks drawn at once).
"""

from __future__ import annotations

import math

import numpy as np

from airship_gym.jit import jit


@jit(inline=True)
def _put(pix, y, x, a, r, g, b):
    """Blend color ``(r, g, b)`` at coverage ``a`` into pixel ``(y, x)``."""
    for k, c in ((0, r), (1, g), (2, b)):
        v = float(pix[y, x, k])
        pix[y, x, k] = np.uint8(int(v + (c - v) * a + 0.5))


@jit(inline=True)
def _finite_count(pts):
    """Rows of ``pts`` before its first non-finite one (a lost episode's last point)."""
    for i in range(pts.shape[0]):
        if not (math.isfinite(pts[i, 0]) and math.isfinite(pts[i, 1])):
            return i
    return pts.shape[0]


@jit(inline=True)
def _bounded(v):
    """A coordinate within 1e6 pixels (a stroke far off the canvas stays off it)."""
    return min(max(v, -1e6), 1e6)


@jit(inline=True)
def _segment_box(ax, ay, bx, by, reach, left, top, right, bottom):
    """The integer box of segment a-b grown by ``reach``, clipped to the rectangle."""
    x0 = max(math.floor(min(ax, bx) - reach), left)
    x1 = min(math.ceil(max(ax, bx) + reach) + 1, right)
    y0 = max(math.floor(min(ay, by) - reach), top)
    y1 = min(math.ceil(max(ay, by) + reach) + 1, bottom)
    return x0, y0, x1, y1


@jit(inline=True)
def _segment_distance(px, py, ax, ay, dx, dy, inv_ll):
    t = ((px - ax) * dx + (py - ay) * dy) * inv_ll
    t = min(max(t, 0.0), 1.0)
    ex, ey = px - ax - t * dx, py - ay - t * dy
    return math.sqrt(ex * ex + ey * ey)


@jit(inline=True)
def _cover(layer, base, cov, pts, radius, scale, r, g, b, left, top, right, bottom, kept):
    """Raise ``cov`` to the coverage of the polyline ``pts`` (half-width ``radius``, times
    ``scale``; it ends at a non-finite point) inside the rectangle; with ``kept``, every
    pixel whose coverage rose becomes ``base`` blended with the color in ``layer``. The
    box of the pixels touched ``(x0, y0, x1, y1)``."""
    h, w = layer.shape[0], layer.shape[1]
    left, top = max(left, 0), max(top, 0)
    right, bottom = min(right, w), min(bottom, h)
    ux0, uy0, ux1, uy1 = right, bottom, left, top
    n = _finite_count(pts)
    for i in range(max(n - 1, 1) if n > 0 else 0):
        ax, ay = _bounded(pts[i, 0]), _bounded(pts[i, 1])
        j = min(i + 1, n - 1)
        bx, by = _bounded(pts[j, 0]), _bounded(pts[j, 1])
        dx, dy = bx - ax, by - ay
        ll = dx * dx + dy * dy
        inv_ll = 1.0 / ll if ll > 1e-12 else 0.0
        x0, y0, x1, y1 = _segment_box(ax, ay, bx, by, radius + 1.5, left, top, right, bottom)
        ux0, uy0, ux1, uy1 = min(ux0, x0), min(uy0, y0), max(ux1, x1), max(uy1, y1)
        for y in range(y0, y1):
            for x in range(x0, x1):
                d = _segment_distance(x + 0.5, y + 0.5, ax, ay, dx, dy, inv_ll)
                a = min(max(radius + 0.5 - d, 0.0), 1.0) * scale
                if a > cov[y, x]:
                    cov[y, x] = a
                    if kept:
                        for k, c in ((0, r), (1, g), (2, b)):
                            v = float(base[y, x, k])
                            layer[y, x, k] = np.uint8(int(v + (c - v) * a + 0.5))
    return ux0, uy0, ux1, uy1


@jit
def stroke(pix, cov, pts, radius, scale, r, g, b, left, top, right, bottom):
    """The polyline ``pts`` ``(n, 2)`` (pixel coordinates; it ends at a non-finite point) as
    a stroke of half-width ``radius`` (coverage times ``scale``), blended into ``pix`` inside
    the rectangle (``cov``: zeros, left zero)."""
    x0, y0, x1, y1 = _cover(
        pix, pix, cov, pts, radius, scale, r, g, b, left, top, right, bottom, False
    )
    for y in range(y0, y1):
        for x in range(x0, x1):
            a = cov[y, x]
            if a > 0.0:
                _put(pix, y, x, a, r, g, b)
                cov[y, x] = 0.0


@jit
def trace(layer, base, cov, pts, radius, scale, r, g, b, left, top, right, bottom):
    """Add the polyline ``pts`` to a kept stroke: where its coverage beats ``cov`` (kept
    between calls), ``layer`` becomes ``base`` blended with the color at that coverage."""
    _cover(layer, base, cov, pts, radius, scale, r, g, b, left, top, right, bottom, True)


@jit
def ellipse(
    pix,
    cx,
    cy,
    semi_x,
    semi_y,
    angle,
    fill,
    fr,
    fg,
    fb,
    ring,
    ow,
    orr,
    og,
    ob,
    left,
    top,
    right,
    bottom,
):
    """A filled (``fill``) and/or outlined (``ring``, width ``ow``) ellipse with semi-axes
    ``semi_x`` along the screen direction ``angle`` (counter-clockwise) and ``semi_y``."""
    h, w = pix.shape[0], pix.shape[1]
    c, s = math.cos(angle), math.sin(angle)
    ex = math.sqrt((semi_x * c) ** 2 + (semi_y * s) ** 2) + ow + 1.5
    ey = math.sqrt((semi_x * s) ** 2 + (semi_y * c) ** 2) + ow + 1.5
    x0, x1 = max(math.floor(cx - ex), left, 0), min(math.ceil(cx + ex), right, w)
    y0, y1 = max(math.floor(cy - ey), top, 0), min(math.ceil(cy + ey), bottom, h)
    ia, ib = 1.0 / semi_x, 1.0 / semi_y
    for y in range(y0, y1):
        gy = y + 0.5 - cy
        for x in range(x0, x1):
            gx = x + 0.5 - cx
            u = (gx * c - gy * s) * ia
            v = (gx * s + gy * c) * ib
            f = math.sqrt(u * u + v * v)
            grad = math.sqrt((u * ia) ** 2 + (v * ib) ** 2)
            dist = (f - 1.0) * f / max(grad, 1e-9)  # ~ the signed distance to the outline
            if fill:
                a = min(max(0.5 - dist, 0.0), 1.0)
                if a > 0.0:
                    _put(pix, y, x, a, fr, fg, fb)
            if ring:
                a = min(max(0.5 * ow + 0.5 - abs(dist), 0.0), 1.0)
                if a > 0.0:
                    _put(pix, y, x, a, orr, og, ob)


@jit
def polygon(pix, vx, vy, r, g, b, left, top, right, bottom):
    """A filled convex polygon of vertices ``(vx[i], vy[i])`` (either orientation)."""
    h, w = pix.shape[0], pix.shape[1]
    n = vx.shape[0]
    area2 = 0.0
    for i in range(n):
        j = (i + 1) % n
        area2 += vx[i] * vy[j] - vx[j] * vy[i]
    sign = 1.0 if area2 >= 0.0 else -1.0
    nx, ny, off = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        j = (i + 1) % n
        ex, ey = sign * (vy[j] - vy[i]), -sign * (vx[j] - vx[i])
        norm = math.sqrt(ex * ex + ey * ey)
        if norm < 1e-12:
            norm = 1e300  # a repeated vertex: its edge constrains nothing
        nx[i], ny[i] = ex / norm, ey / norm
        off[i] = nx[i] * vx[i] + ny[i] * vy[i]
    x0 = max(math.floor(vx.min()) - 1, left, 0)
    x1 = min(math.ceil(vx.max()) + 2, right, w)
    y0 = max(math.floor(vy.min()) - 1, top, 0)
    y1 = min(math.ceil(vy.max()) + 2, bottom, h)
    for y in range(y0, y1):
        for x in range(x0, x1):
            d = -1e300
            for i in range(n):
                d = max(d, (x + 0.5) * nx[i] + (y + 0.5) * ny[i] - off[i])
            a = min(max(0.5 - d, 0.0), 1.0)
            if a > 0.0:
                _put(pix, y, x, a, r, g, b)


@jit
def coverage_blit(pix, x0, y0, levels, r, g, b):
    """Blend the color into ``pix`` at the uint8 coverage ``levels`` ``(h, w)`` placed with
    its top-left at ``(x0, y0)``."""
    h, w = pix.shape[0], pix.shape[1]
    for j in range(levels.shape[0]):
        y = y0 + j
        if y < 0 or y >= h:
            continue
        for i in range(levels.shape[1]):
            x = x0 + i
            if 0 <= x < w and levels[j, i] > 0:
                _put(pix, y, x, levels[j, i] / 255.0, r, g, b)


@jit
def rect(pix, x0, y0, x1, y1, r, g, b):
    """Fill the pixel rectangle ``[x0, x1) x [y0, y1)`` (clipped) with the color."""
    h, w = pix.shape[0], pix.shape[1]
    for y in range(max(y0, 0), min(y1, h)):
        for x in range(max(x0, 0), min(x1, w)):
            pix[y, x, 0], pix[y, x, 1], pix[y, x, 2] = r, g, b


@jit
def text(pix, x0, y0, atlas, codes, table, blend, r, g, b):
    """A line of glyph cells ``atlas[codes[i]]`` (uint8 coverage, ``(n, h, w)``) side by side
    from ``(x0, y0)``: written through the look-up ``table`` ``(256, 3)`` (a uniform
    background under the text), or blended in color ``(r, g, b)`` (``blend``)."""
    h, w = pix.shape[0], pix.shape[1]
    ch, cw = atlas.shape[1], atlas.shape[2]
    for k in range(codes.shape[0]):
        cell = codes[k]
        for j in range(ch):
            y = y0 + j
            if y < 0 or y >= h:
                continue
            for i in range(cw):
                x = x0 + k * cw + i
                if x < 0 or x >= w:
                    continue
                level = atlas[cell, j, i]
                if not blend:
                    pix[y, x, 0], pix[y, x, 1], pix[y, x, 2] = (
                        table[level, 0],
                        table[level, 1],
                        table[level, 2],
                    )
                elif level > 0:
                    _put(pix, y, x, level / 255.0, r, g, b)
