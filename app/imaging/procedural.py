"""Image textures generated from code: the numbered checker, bricks and pebbles that ship in
assets/textures/ (`make assets` writes them again from these functions). All are 256 x 256
RGBA8, deterministic, and follow the project's image convention (row 0 on top)."""

from __future__ import annotations

import numpy as np

from app.imaging.font import text_mask

SIZE = 256


def checker(cells: int = 8, size: int = SIZE) -> np.ndarray:
    """A checkerboard whose cells carry their number, counted from the bottom-left like (u, v):
    cell 0 sits at (0, 0), cell 7 at the bottom-right. Red grows with u and green with v, so
    orientation, mirroring and wrap modes can be read off any picture of it."""
    cell = size // cells
    image = np.zeros((size, size, 4), dtype=np.uint8)
    for row in range(cells):  # row 0 = bottom of the texture = last rows of the image
        for col in range(cells):
            light = (row + col) % 2 == 0
            tint = np.array([0.35 + 0.6 * col / (cells - 1), 0.35 + 0.6 * row / (cells - 1), 0.6])
            rgb = tint * (1.0 if light else 0.42)
            top = size - (row + 1) * cell
            block = image[top:top + cell, col * cell:(col + 1) * cell]
            block[..., :3] = np.round(rgb * 255)
            block[..., 3] = 255
            digits = text_mask(str(row * cells + col), scale=max(1, cell // 16))
            dy = (cell - digits.shape[0]) // 2
            dx = (cell - digits.shape[1]) // 2
            ink = (40, 40, 48) if light else (235, 235, 225)
            block[dy:dy + digits.shape[0], dx:dx + digits.shape[1]][digits, :3] = ink
    return image


def bricks(size: int = SIZE, seed: int = 7) -> np.ndarray:
    """Running-bond bricks with light mortar; tiles seamlessly (whole bricks per tile)."""
    rng = np.random.default_rng(seed)
    rows, per_row, mortar = 8, 4, 4
    brick_h, brick_w = size // rows, size // per_row
    y, x = np.mgrid[0:size, 0:size]
    course = y // brick_h
    shifted = (x + (course % 2) * (brick_w // 2)) % size
    column = shifted // brick_w
    in_y, in_x = y % brick_h, shifted % brick_w
    is_mortar = (in_y < mortar) | (in_x < mortar)
    brick_tone = rng.uniform(0.8, 1.15, size=(rows, per_row))[course, column]
    base = np.array([0.62, 0.28, 0.19]) * brick_tone[..., None]
    # Light from above: the top rim of each brick is brighter, the bottom rim darker.
    rim = np.clip((in_y - mortar) / 3.0, 0, 1) * np.clip((brick_h - 1 - in_y) / 3.0, 0, 1)
    shade = 0.8 + 0.2 * rim + 0.08 * (in_y < mortar + 3)
    rgb = np.where(is_mortar[..., None], np.array([0.74, 0.72, 0.67]), base * shade[..., None])
    rgb = rgb * rng.uniform(0.92, 1.08, size=(size, size, 1))
    return _rgba(rgb)


def pebbles(size: int = SIZE, count: int = 70, seed: int = 3) -> np.ndarray:
    """A photo-like picture of pebbles (Voronoi cells shaded as domes); it does not tile,
    like most photographs, which is what the seams technique needs."""
    rng = np.random.default_rng(seed)
    seeds = rng.uniform(0, size, size=(count, 2))
    colours = rng.choice(np.array([[0.55, 0.52, 0.48], [0.42, 0.36, 0.30], [0.66, 0.62, 0.55],
                                   [0.35, 0.37, 0.40], [0.58, 0.45, 0.33]]), size=count)
    colours = colours * rng.uniform(0.85, 1.15, size=(count, 1))
    y, x = np.mgrid[0:size, 0:size].astype(np.float64)
    distance = np.hypot(x[..., None] - seeds[:, 0], y[..., None] - seeds[:, 1])
    nearest = np.argsort(distance, axis=2)[..., :2]
    first = np.take_along_axis(distance, nearest[..., :1], axis=2)[..., 0]
    second = np.take_along_axis(distance, nearest[..., 1:], axis=2)[..., 0]
    edge = np.clip((second - first - 2.0) / 9.0, 0.0, 1.0)
    dome = np.sqrt(edge)
    owner = nearest[..., 0]
    toward_light = ((seeds[owner, 0] - x) + (seeds[owner, 1] - y)) / (first + 1.0)
    shade = 0.25 + 0.75 * dome * (0.85 + 0.15 * np.clip(toward_light, -1, 1))
    rgb = colours[owner] * shade[..., None] * rng.uniform(0.9, 1.1, size=(size, size, 1))
    return _rgba(rgb)


# A 16 x 16 picture drawn texel by texel, for magnification: every texel is visible.
_ART = (
    "................",
    "......rrrr......",
    "....rrrrrrrr....",
    "...rrrrrrrrrr...",
    "..bbbbbbbbbbbb..",
    "...wwwwwwwwww...",
    "...wkkwwwwkkw...",
    "...wkkwwwwkkw...",
    "...wwwwwwwwww...",
    "...wwwwddwwww...",
    "...wwwwddwwww...",
    "...wwwwddwwww...",
    "gggggggddggggggg",
    "gGgGgGgGgGgGgGgG",
    "GgGgGgGgGgGgGgGg",
    "gggggggggggggggg",
)
_ART_COLOURS = {".": (120, 180, 235), "r": (200, 50, 40), "b": (120, 40, 30),
                "w": (240, 225, 190), "k": (60, 110, 200), "d": (110, 70, 40),
                "g": (70, 160, 60), "G": (40, 110, 40)}


def pixel_art() -> np.ndarray:
    """A 16 x 16 house in the grass: the small texture that magnification enlarges."""
    image = np.empty((16, 16, 4), dtype=np.uint8)
    for row, line in enumerate(_ART):
        for column, char in enumerate(line):
            image[row, column] = (*_ART_COLOURS[char], 255)
    return image


def tiny_checker(cells: int = 8) -> np.ndarray:
    """An 8 x 8 checker of two colours with one red texel at (u, v) = (0, 0)."""
    y, x = np.mgrid[0:cells, 0:cells]
    light = (x + y) % 2 == 0
    image = np.where(light[..., None], np.array([235, 230, 215, 255]),
                     np.array([40, 60, 90, 255])).astype(np.uint8)
    image[-1, 0] = (220, 40, 40, 255)  # bottom-left: u and v start here
    return image


def fine_checker(width: int = 256, height: int = 256) -> np.ndarray:
    """Black and white texels in a one-texel checkerboard: its true average is half the
    light, which only gamma-correct (linear-light) mipmaps keep."""
    y, x = np.mgrid[0:height, 0:width]
    grey = np.where((x + y) % 2 == 0, 255, 0).astype(np.uint8)
    return np.stack([grey, grey, grey, np.full_like(grey, 255)], axis=-1)


def decal(size: int = 128) -> np.ndarray:
    """An emblem with a meaningful alpha: a disc with a hole and four notches cut out (alpha
    0), a soft rim (alpha falling from 1 to 0), and colour that changes across it."""
    y, x = (np.mgrid[0:size, 0:size] + 0.5) / size * 2 - 1  # -1..1, y down (image rows)
    radius, angle = np.hypot(x, y), np.arctan2(-y, x)
    alpha = np.clip((0.92 - radius) / 0.08, 0, 1)  # the soft rim
    alpha *= radius > 0.3  # the hole
    alpha *= np.cos(4 * angle) < 0.85  # four notches
    rgb = np.stack([0.55 + 0.45 * x, 0.35 + 0.3 * np.cos(3 * radius), 0.55 - 0.45 * x], -1)
    image = _rgba(rgb)
    image[..., 3] = np.round(alpha * 255)
    return image


def detail(size: int = 128, seed: int = 11) -> np.ndarray:
    """Grey detail around 128 (a signed offset when added with ADD_SIGNED): fine grain and a
    few periodic ripples, tiling seamlessly."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:size, 0:size] / size * 2 * np.pi
    waves = sum(rng.uniform(0.03, 0.07) * np.sin(fx * x + fy * y + rng.uniform(0, 6.3))
                for fx, fy in ((3, 1), (1, 4), (5, 2), (2, 7)))
    grey = 0.5 + waves + rng.normal(0, 0.05, (size, size))
    return _rgba(np.repeat(grey[..., None], 3, axis=-1))


def lightmap(size: int = 128) -> np.ndarray:
    """Two soft pools of warm light on a dim ground: what a baked lightmap looks like."""
    y, x = (np.mgrid[0:size, 0:size] + 0.5) / size
    light = 0.18 + 0.55 * np.exp(-((x - 0.3) ** 2 + (y - 0.35) ** 2) / 0.03) \
        + 0.4 * np.exp(-((x - 0.72) ** 2 + (y - 0.7) ** 2) / 0.05)
    return _rgba(np.clip(light, 0, 1)[..., None] * np.array([1.0, 0.9, 0.75]))


def normal_map(size: int = 128) -> np.ndarray:
    """A grid of round domes as a tangent-space normal map (OpenGL convention: green = +v =
    up in the picture), encoded n * 0.5 + 0.5. Heights are periodic, so it tiles."""
    y, x = (np.mgrid[0:size, 0:size] + 0.5) / size * 2 * np.pi
    height = ((0.5 + 0.5 * np.cos(4 * x)) * (0.5 + 0.5 * np.cos(4 * y))) ** 2
    du = (np.roll(height, -1, axis=1) - np.roll(height, 1, axis=1)) * size / 2
    dv = (np.roll(height, 1, axis=0) - np.roll(height, -1, axis=0)) * size / 2  # v grows up
    normal = np.stack([-du * 0.08, -dv * 0.08, np.ones_like(height)], -1)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    return _rgba(normal * 0.5 + 0.5)


# The lecture's bump map (Hugo Elias's example), rows as printed on the slide, top first.
LECTURE_HEIGHTS = (
    (4, 6, 8, 10, 8, 6, 4, 4, 4),
    (4, 6, 8, 10, 8, 6, 4, 4, 4),
    (4, 6, 8, 10, 8, 6, 4, 4, 4),
    (4, 6, 8, 10, 8, 6, 6, 6, 6),
    (4, 6, 8, 10, 8, 8, 8, 8, 8),
    (4, 6, 8, 10, 10, 10, 10, 10, 10),
    (4, 4, 6, 8, 8, 8, 8, 8, 8),
    (4, 4, 4, 6, 6, 6, 6, 6, 6),
    (4, 4, 4, 4, 4, 4, 4, 4, 4),
)
LECTURE_STEP = 25  # one unit of the slide's heights, in 8-bit grey (4 -> 100, 10 -> 250)


def lecture_heights() -> np.ndarray:
    """The slide's 9 x 9 heights as a grey texture: height h is stored as h * 25."""
    grey = np.array(LECTURE_HEIGHTS, dtype=np.uint8) * LECTURE_STEP
    return np.stack([grey, grey, grey, np.full_like(grey, 255)], axis=-1)


def brick_heights(size: int = SIZE) -> np.ndarray:
    """Heights of running-bond bricks: mortar low, bricks high, their edges bevelled over
    four texels, no grain (tiles seamlessly, like bricks())."""
    rows, per_row, mortar, bevel = 8, 4, 4, 4.0
    brick_h, brick_w = size // rows, size // per_row
    y, x = np.mgrid[0:size, 0:size]
    course = y // brick_h
    shifted = (x + (course % 2) * (brick_w // 2)) % size
    in_y, in_x = y % brick_h, shifted % brick_w
    # Distance into the brick from its nearest edge (mortar at the low end of each axis).
    inner = np.minimum.reduce([in_x - mortar + 0.5, brick_w - in_x - 0.5,
                               in_y - mortar + 0.5, brick_h - in_y - 0.5])
    height = 0.15 + 0.85 * np.clip(inner / bevel, 0.0, 1.0)
    return _rgba(np.repeat(height[..., None], 3, axis=-1))


def pebble_heights(size: int = SIZE, count: int = 70, seed: int = 3) -> np.ndarray:
    """Heights of pebbles(): each stone a dome, the gaps low (the same stones as there)."""
    rng = np.random.default_rng(seed)
    seeds = rng.uniform(0, size, size=(count, 2))
    y, x = np.mgrid[0:size, 0:size].astype(np.float64)
    distance = np.sort(np.hypot(x[..., None] - seeds[:, 0], y[..., None] - seeds[:, 1]),
                       axis=2)
    edge = np.clip((distance[..., 1] - distance[..., 0] - 2.0) / 14.0, 0.0, 1.0)
    height = np.sqrt(edge)
    return _rgba(np.repeat(height[..., None], 3, axis=-1))


def _rgba(rgb: np.ndarray) -> np.ndarray:
    image = np.empty((*rgb.shape[:2], 4), dtype=np.uint8)
    image[..., :3] = np.round(np.clip(rgb, 0, 1) * 255)
    image[..., 3] = 255
    return image


GENERATED = {"checker": checker, "bricks": bricks, "pebbles": pebbles, "pixel-art": pixel_art,
             "tiny-checker": tiny_checker, "decal": decal, "detail": detail,
             "lightmap": lightmap, "normal-map": normal_map, "lecture-heights": lecture_heights,
             "brick-heights": brick_heights, "pebble-heights": pebble_heights}
