"""The lightmap room and what bakes it: radiosity, the per-texel gather, any scene's baker."""
