"""What the studio's panel holds, and the `texlab normalmap` command that makes the same maps.

The panel holds a normalmap Recipe. Its defaults are the command's own (DEFAULT_RECIPE,
which the command's options default to), the command line the studio shows is parsed back
by the command's parser in the tests, and Save runs the command (`texlab normalmap`) with
that line. So the studio offers only what the command can do, and saves only what the
command makes.
"""

from __future__ import annotations

import shlex
from dataclasses import dataclass, fields, replace
from pathlib import Path

from app.core.scene import Lighting
from app.imaging.io import ASSETS
from app.tools.normalmap import BANDS, DEFAULT_RECIPE, Recipe

DEFAULT_IMAGE = ASSETS / "photos" / "gravel.png"  # the slide's pebbles: what the studio opens
MAPS = ("normal", "height", "cavity")  # what Save writes, as `-o`, `--height`, `--cavity`
DECIMALS = 2  # slider values are kept rounded as shown, so the command line is exact


@dataclass(frozen=True)
class Settings:
    """The recipe of `texlab normalmap`, with `invert` (a property of the height, not of the
    recipe) and the preview's height scale, which is no part of the maps."""

    recipe: Recipe = DEFAULT_RECIPE
    invert: bool = False
    height_scale: float = Lighting.parallax_depth  # preview only: how deep the heights reach

    def value(self, name: str):
        """A panel value by name: a band weight, a recipe field or one of ours."""
        if name in BANDS:
            return getattr(self.recipe.bands, name)
        if name in {f.name for f in fields(Recipe)}:
            return getattr(self.recipe, name)
        return getattr(self, name)

    def with_value(self, name: str, value) -> Settings:
        """One panel value changed: a band weight, a recipe field or one of ours."""
        if isinstance(value, float):
            value = round(value, DECIMALS)
        if name in BANDS:
            return replace(self, recipe=replace(self.recipe,
                                                bands=replace(self.recipe.bands, **{name: value})))
        if name in {f.name for f in fields(Recipe)}:
            return replace(self, recipe=replace(self.recipe, **{name: value}))
        return replace(self, **{name: value})

    def options(self) -> list[str]:
        """The command's options that differ from its defaults, in its --help order."""
        default, recipe = DEFAULT_RECIPE, self.recipe
        chosen = ["--invert"] if self.invert else []
        if recipe.intensity != default.intensity:
            chosen += ["--intensity", _number(recipe.intensity)]
        for name in BANDS:
            weight = getattr(recipe.bands, name)
            if weight != getattr(default.bands, name):
                chosen += [f"--{name.replace('_', '-')}", _number(weight)]
        if recipe.denoise != default.denoise:
            chosen += ["--denoise", str(recipe.denoise)]
        if recipe.sharpen != default.sharpen:
            chosen += ["--sharpen", _number(recipe.sharpen)]
        if recipe.wrap != default.wrap:
            chosen += ["--wrap" if recipe.wrap else "--clamp"]
        if recipe.convention != default.convention:
            chosen += ["--convention", recipe.convention]
        if recipe.bits != default.bits:
            chosen += ["--bits", str(recipe.bits)]
        return chosen

    def argv(self, image: Path, outputs: dict[str, Path], gpu: bool = False,
             force: bool = False) -> list[str]:
        """`normalmap IMAGE -o N --height H --cavity C OPTIONS [--gpu]` (after `texlab`):
        --gpu where the studio makes its maps on the GPU path."""
        argv = ["normalmap", str(image), "-o", str(outputs["normal"]),
                "--height", str(outputs["height"]), "--cavity", str(outputs["cavity"]),
                *self.options()]
        return argv + ["--gpu"] * gpu + ["--force"] * force

    def command(self, image: Path, outputs: dict[str, Path], gpu: bool = False) -> str:
        """The line to paste into a shell."""
        return shlex.join(["texlab", *self.argv(image, outputs, gpu)])

    def flat(self) -> bool:
        return not self.recipe.bands.used()


def _number(value: float) -> str:
    """The shortest text that parses back to the same float (0.35, 2, 1.25)."""
    return f"{value:g}" if float(f"{value:g}") == value else repr(value)


def outputs_for(stem: Path) -> dict[str, Path]:
    """STEM-normal.png, STEM-height.png, STEM-cavity.png."""
    return {name: stem.with_name(f"{stem.name}-{name}.png") for name in MAPS}
