// Texels of a height map by integer address, wrapped around (tiling maps keep tiling) or
// clamped to the edge. Row 0 is the bottom: texture space has y up, as the lecture's bV.
uniform bool u_wrap;

// GLSL leaves % of a negative number undefined (llvmpipe computes it unsigned, which is only
// right for powers of two), so wrapping first shifts by 64 sizes: the passes reach at most
// 33 texels out, so the left operand is never negative.
ivec2 texel_address(ivec2 texel, ivec2 size) {
    return u_wrap ? (texel + 64 * size) % size : clamp(texel, ivec2(0), size - 1);
}

int texel_at(isampler2D map, ivec2 texel) {
    return texelFetch(map, texel_address(texel, textureSize(map, 0)), 0).r;
}
