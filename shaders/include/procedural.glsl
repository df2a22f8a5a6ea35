// Textures computed while shading, from (s, t) after the sampler's wrap mode. Keep each
// pattern continuous and periodic on the unit square, so REPEAT shows no seam of its own.
// WRAP_* and PATTERN_* come from app.core.scene (app/gpu/variants.py writes them).

const float TAU = 6.28318530718;

// The wrap modes on a continuous coordinate: what they do to texel indices, done to s itself.
float wrap_coordinate(float s, int mode) {
    if (mode == WRAP_REPEAT) return fract(s);
    if (mode == WRAP_MIRRORED_REPEAT) return 1.0 - abs(mod(s, 2.0) - 1.0);
    return clamp(s, 0.0, 1.0);
}

bool outside_border(vec2 st, ivec2 wrap) {
    return (wrap.x == WRAP_CLAMP_TO_BORDER && (st.x < 0.0 || st.x > 1.0))
        || (wrap.y == WRAP_CLAMP_TO_BORDER && (st.y < 0.0 || st.y > 1.0));
}

// Concentric wood-like rings around the centre, shaded by a diagonal swell.
vec4 rings(vec2 p) {
    float ring = 0.5 + 0.5 * cos(TAU * 7.0 * length(p - 0.5));
    float swell = 0.5 + 0.5 * sin(TAU * (p.x + p.y));
    vec3 dark = vec3(0.50, 0.24, 0.10);
    vec3 light = vec3(0.96, 0.80, 0.46);
    return vec4(mix(dark, light, ring) * (0.8 + 0.2 * swell), 1.0);
}

vec4 procedural(int pattern, vec2 st, ivec2 wrap, vec4 border) {
    if (outside_border(st, wrap)) return border;
    vec2 p = vec2(wrap_coordinate(st.x, wrap.x), wrap_coordinate(st.y, wrap.y));
    return rings(p);
}
