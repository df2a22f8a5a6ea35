"""GPU hemicubes, lightmapper.h's gatherer, in moderngl: the other way to gather a texel's
indirect light, kept for the bench that measures it against the rays the bakers cast
(`texlab bench --only bake`, its gatherer rows).

For a texel at p with normal n, the scene is drawn five times from p: the face straight
along n (R x R pixels, 90 degrees) and the upper halves of the four faces around it
(R x R/2 each, looking along the texel's tangent and bitangent, both ways), each pixel
showing the reflected radiosity B of what it sees (the same atlas the final gather reads,
bilinear between texel centres; a back face shows black, as a ray that hits a back reads
nothing). The irradiance is the sum over the hemicube's pixels of B times the pixel's
multiplier: its solid angle times cos(theta) / pi,

    front: (2/R)^2 / (pi (1 + x^2 + y^2)^2),  side: (2/R)^2 z / (pi (1 + x^2 + z^2)^2),

(x, y, z the pixel centre on the unit cube around p), which sum to 1 over the hemisphere
(to 1.3e-4 at R = 64, 5e-4 at 32: uniform B = 1 reads H = 1). A batch of texels is drawn into one
framebuffer, a tile each (2R x 3R/2: the front face and the four halves beside and above
it); a second pass sums each tile against the multiplier map on the GPU, and only one
pixel per texel is read back.
"""

from __future__ import annotations

import numpy as np

RESOLUTION = 64  # pixels across the front face
BATCH = 256  # texels per framebuffer (a 16 x 16 grid of tiles)
NEAR, FAR = 1e-3, 100.0  # metres
LIFT = 1e-4  # the eye off its surface, as the rays' origins

SCENE_VERTEX = """
#version 330
uniform mat4 mvp;
in vec3 position;
in vec2 uv;
out vec2 v_uv;
void main() { gl_Position = mvp * vec4(position, 1.0); v_uv = uv; }
"""
SCENE_FRAGMENT = """
#version 330
uniform sampler2D radiosity;
in vec2 v_uv;
out vec4 colour;
void main() {
    colour = gl_FrontFacing ? vec4(texture(radiosity, v_uv).rgb, 1.0) : vec4(0.0, 0.0, 0.0, 1.0);
}
"""
REDUCE_VERTEX = """
#version 330
in vec2 corner;
void main() { gl_Position = vec4(corner, 0.0, 1.0); }
"""
REDUCE_FRAGMENT = """
#version 330
uniform sampler2D hemicubes;
uniform sampler2D multipliers;
uniform ivec2 tile;
out vec4 colour;
void main() {
    ivec2 origin = ivec2(gl_FragCoord.xy) * tile;
    vec3 sum = vec3(0.0);
    for (int y = 0; y < tile.y; ++y)
        for (int x = 0; x < tile.x; ++x)
            sum += texelFetch(multipliers, ivec2(x, y), 0).r
                   * texelFetch(hemicubes, origin + ivec2(x, y), 0).rgb;
    colour = vec4(sum, 1.0);
}
"""


def multipliers(resolution: int = RESOLUTION) -> np.ndarray:
    """The tile's weights (3R/2 rows x 2R, row 0 at the bottom, as GL stores it): front face
    at the bottom left, the side faces (R x R/2) right of it and above, each with its
    horizon at its bottom edge."""
    r, half = resolution, resolution // 2
    centre = (np.arange(r) + 0.5) / r * 2 - 1
    rise = (np.arange(half) + 0.5) / half  # 0..1 above the horizon
    area = (2.0 / r) ** 2
    front = area / (np.pi * (1 + centre[None, :] ** 2 + centre[:, None] ** 2) ** 2)
    side = area * rise[:, None] / (np.pi * (1 + centre[None, :] ** 2 + rise[:, None] ** 2) ** 2)
    tile = np.zeros((r + half, 2 * r), np.float32)
    tile[:r, :r] = front
    for x, y in _side_origins(r):
        tile[y:y + half, x:x + r] = side
    return tile


def _side_origins(r: int) -> list[tuple[int, int]]:
    half = r // 2
    return [(r, 0), (r, half), (0, r), (r, r)]


def _perspective(left, right, bottom, top, near=NEAR, far=FAR) -> np.ndarray:
    return np.array([[2 * near / (right - left), 0, (right + left) / (right - left), 0],
                     [0, 2 * near / (top - bottom), (top + bottom) / (top - bottom), 0],
                     [0, 0, -(far + near) / (far - near), -2 * far * near / (far - near)],
                     [0, 0, -1, 0]])


def _view(eye, forward, up) -> np.ndarray:
    side = np.cross(forward, up)
    matrix = np.eye(4)
    matrix[0, :3], matrix[1, :3], matrix[2, :3] = side, up, -forward
    matrix[:3, 3] = -matrix[:3, :3] @ eye
    return matrix


class Gatherer:
    """Hemicubes over a scene of triangles (T x 3 x 3) whose corners carry uv (T x 3 x 2)
    into a radiosity atlas (row 0 on top; GL v = row / height)."""

    def __init__(self, ctx, triangles: np.ndarray, uv: np.ndarray,
                 resolution: int = RESOLUTION, batch: int = BATCH):
        self.ctx, self.resolution, self.batch = ctx, resolution, batch
        self.columns = int(np.ceil(np.sqrt(batch)))
        self.tile = (2 * resolution, resolution + resolution // 2)
        size = (self.tile[0] * self.columns, self.tile[1] * self.columns)
        self.scene_program = ctx.program(vertex_shader=SCENE_VERTEX,
                                         fragment_shader=SCENE_FRAGMENT)
        data = np.concatenate([np.asarray(triangles, np.float32).reshape(-1, 3),
                               np.asarray(uv, np.float32).reshape(-1, 2)], axis=1)
        self.buffer = ctx.buffer(np.ascontiguousarray(data).tobytes())
        self.scene = ctx.vertex_array(self.scene_program,
                                      [(self.buffer, "3f 2f", "position", "uv")])
        self.colour = ctx.texture(size, 4, dtype="f4")
        self.depth = ctx.depth_renderbuffer(size)
        self.target = ctx.framebuffer([self.colour], self.depth)
        weights = multipliers(resolution)
        self.weights = ctx.texture((weights.shape[1], weights.shape[0]), 1,
                                   np.ascontiguousarray(weights).tobytes(), dtype="f4")
        self.reduce_program = ctx.program(vertex_shader=REDUCE_VERTEX,
                                          fragment_shader=REDUCE_FRAGMENT)
        quad = np.array([-1, -1, 1, -1, -1, 1, 1, 1], np.float32)
        self.quad_buffer = ctx.buffer(quad.tobytes())
        self.quad = ctx.vertex_array(self.reduce_program, [(self.quad_buffer, "2f", "corner")])
        self.sums = ctx.texture((self.columns, self.columns), 4, dtype="f4")
        self.sums_target = ctx.framebuffer([self.sums])
        self._radiosity = None

    def release(self) -> None:
        for thing in (self.scene, self.quad, self.buffer, self.quad_buffer, self.colour,
                      self.depth, self.target, self.weights, self.sums, self.sums_target,
                      self.scene_program, self.reduce_program, self._radiosity):
            if thing is not None:
                thing.release()

    def gather(self, radiosity: np.ndarray, positions: np.ndarray,
               normals: np.ndarray) -> np.ndarray:
        """Irradiance (N x 3) at each point from the reflected radiosity atlas (H x W x 3)."""
        import moderngl

        if self._radiosity is not None:
            self._radiosity.release()
        height, width = radiosity.shape[:2]
        rgba = np.zeros((height, width, 4), np.float32)
        rgba[..., :3] = radiosity
        self._radiosity = self.ctx.texture((width, height), 4, rgba.tobytes(), dtype="f4")
        self._radiosity.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self._radiosity.repeat_x = self._radiosity.repeat_y = False
        from app.lightmap.radiosity import tangent_frames

        tangent, bitangent = tangent_frames(np.asarray(normals, np.float64))
        result = np.zeros((len(positions), 3))
        for first in range(0, len(positions), self.batch):
            rows = slice(first, first + self.batch)
            result[rows] = self._batch(positions[rows], normals[rows], tangent[rows],
                                       bitangent[rows])
        return result

    def _batch(self, positions, normals, tangents, bitangents) -> np.ndarray:
        import moderngl

        ctx, r, half = self.ctx, self.resolution, self.resolution // 2
        self.target.use()
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.disable(moderngl.CULL_FACE)
        self.target.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        self._radiosity.use(0)
        self.scene_program["radiosity"] = 0
        front = _perspective(-NEAR, NEAR, -NEAR, NEAR)
        upper = _perspective(-NEAR, NEAR, 0.0, NEAR)
        mvp = self.scene_program["mvp"]
        for k, (p, n, t, b) in enumerate(zip(positions, normals, tangents, bitangents,
                                             strict=True)):
            x0 = (k % self.columns) * self.tile[0]
            y0 = (k // self.columns) * self.tile[1]
            eye = p + n * LIFT
            faces = [((x0, y0, r, r), front, _view(eye, n, b))]
            for (dx, dy), forward in zip(_side_origins(r), (t, -t, b, -b), strict=True):
                faces.append(((x0 + dx, y0 + dy, r, half), upper, _view(eye, forward, n)))
            for viewport, projection, view in faces:
                self.target.viewport = viewport
                mvp.write((projection @ view).T.astype(np.float32).tobytes())
                self.scene.render(moderngl.TRIANGLES)
        ctx.disable(moderngl.DEPTH_TEST)
        self.sums_target.use()
        self.sums_target.viewport = (0, 0, self.columns, self.columns)
        self.colour.use(0)
        self.weights.use(1)
        self.reduce_program["hemicubes"], self.reduce_program["multipliers"] = 0, 1
        self.reduce_program["tile"] = self.tile
        self.quad.render(moderngl.TRIANGLE_STRIP)
        sums = np.frombuffer(self.sums.read(), np.float32).reshape(self.columns ** 2, 4)
        return sums[:len(positions), :3].astype(np.float64)


def room_gatherer(ctx, rectangles, plan, resolution: int = RESOLUTION) -> Gatherer:
    """A Gatherer over the room's rectangles, each drawn with uv into its block of the
    room's lightmap atlas (app.lightmap.room.layout)."""
    width, height = plan.size
    triangles, uv = [], []
    for rect, (left, top, count_u, count_v) in zip(rectangles, plan.blocks, strict=True):
        st = np.array([(0, 0), (1, 0), (1, 1), (0, 1)], np.float64)
        corners = rect.points(st[:, 0], st[:, 1])
        atlas = np.stack([(left + st[:, 0] * count_u) / width,
                          (top + (1 - st[:, 1]) * count_v) / height], axis=1)
        for a, b, c in ((0, 1, 2), (0, 2, 3)):
            triangles.append(corners[[a, b, c]])
            uv.append(atlas[[a, b, c]])
    return Gatherer(ctx, np.array(triangles), np.array(uv), resolution)
