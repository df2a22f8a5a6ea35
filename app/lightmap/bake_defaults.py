"""The lightmap baker's defaults, one source for the library (app.lightmap.baker and .room),
`texlab bake` and its --help: a module of its own, so that building the command line does not
import the baker."""

RESOLUTION = 16  # lightmap texels per metre
BOUNCES = 3  # bounces of light after the direct light
SHADOW_SAMPLES = 36  # rays per lamp patch, for each texel: the penumbra's smoothness
# `texlab bake --scene`: a coarser map (a file scene is larger than the room) and more shadow
# rays, because they are points over all of its emitting triangles, not one lamp's patches.
SCENE_RESOLUTION = 8
SCENE_SHADOW_SAMPLES = 64
