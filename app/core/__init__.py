"""The core layer: the data both renderers read (scene), the meshes and their maths, what
the context offers, the conformance model's precision, the orbit camera."""
