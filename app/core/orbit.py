"""Mouse orbit and zoom as a change of the technique's camera: drag turns the eye around the
target (yaw about world y, pitch about the camera's right axis), the wheel scales the
distance. An orthographic camera zooms by scaling its extents and does not turn."""

from __future__ import annotations

from dataclasses import dataclass, replace

from pyglm import glm

from app.core.scene import Camera, Frame

MAX_PITCH = 1.45  # radians; short of straight up or down, where look-at has no up vector


@dataclass(frozen=True)
class Orbit:
    yaw: float = 0.0
    pitch: float = 0.0
    zoom: float = 1.0

    def dragged(self, dx_pixels: float, dy_pixels: float) -> Orbit:
        pitch = min(MAX_PITCH, max(-MAX_PITCH, self.pitch + dy_pixels * 0.01))
        return replace(self, yaw=self.yaw - dx_pixels * 0.01, pitch=pitch)

    def scrolled(self, steps: float) -> Orbit:
        return replace(self, zoom=min(5.0, max(0.2, self.zoom * 0.9 ** steps)))

    @classmethod
    def parse(cls, text: str) -> Orbit:
        """`YAW,PITCH,ZOOM` (degrees, degrees, distance factor), as `text()` writes it."""
        import math

        try:
            yaw, pitch, zoom = (float(part) for part in text.split(","))
        except ValueError:
            raise ValueError(f"expected YAW,PITCH,ZOOM such as 30,-10,0.8 (degrees, degrees, "
                             f"distance factor), not {text!r}") from None
        if not (all(map(math.isfinite, (yaw, pitch, zoom))) and 0.2 <= zoom <= 5.0
                and abs(math.radians(pitch)) <= MAX_PITCH):
            raise ValueError(f"{text}: pitch within +-{math.degrees(MAX_PITCH):.0f} degrees, "
                             "zoom 0.2 to 5")
        return cls(math.radians(yaw), math.radians(pitch), zoom)

    def text(self) -> str:
        import math

        return f"{math.degrees(self.yaw)!r},{math.degrees(self.pitch)!r},{self.zoom!r}"

    @property
    def is_identity(self) -> bool:
        return self == Orbit()

    def apply(self, frame: Frame) -> Frame:
        return frame if self.is_identity else replace(frame, camera=self.camera(frame.camera))

    def camera(self, camera: Camera) -> Camera:
        if camera.ortho is not None:
            return replace(camera, ortho=tuple(extent * self.zoom for extent in camera.ortho))
        target = glm.vec3(camera.target)
        offset = glm.vec3(camera.eye) - target
        right = glm.normalize(glm.cross(offset, glm.vec3(camera.up)))
        turn = glm.rotate(self.yaw, glm.vec3(0, 1, 0)) * glm.rotate(self.pitch, right)
        offset = glm.vec3(turn * glm.vec4(offset, 0.0)) * self.zoom
        return replace(camera, eye=tuple(target + offset))
