// One texture environment stage (glTexEnv), with the formulas of GL 2.1 tables 3.20-3.21.
// Cp/Ap: the incoming fragment colour; Cs/As: the texture, read through its base format;
// Cc: GL_TEXTURE_ENV_COLOR. Every mode is one branch on a uniform: no shader per mode.

const int ENV_REPLACE = 0;
const int ENV_MODULATE = 1;

const int FORMAT_ALPHA = 0;
const int FORMAT_LUMINANCE = 1;
const int FORMAT_LUMINANCE_ALPHA = 2;
const int FORMAT_INTENSITY = 3;
const int FORMAT_RGB = 4;
const int FORMAT_RGBA = 5;

// The components a base format holds (GL 2.1 table 3.15), from a texel stored as RGBA8:
// L and I live in red, alpha in alpha. A format without colour (ALPHA) or without alpha
// (LUMINANCE, RGB) leaves that part of the fragment to the incoming colour.
struct TexelComponents {
    vec3 color;
    float alpha;
    bool has_color;
    bool has_alpha;
};

TexelComponents texel_components(int format, vec4 texel) {
    TexelComponents t;
    t.has_color = format != FORMAT_ALPHA;
    t.has_alpha = format == FORMAT_ALPHA || format == FORMAT_LUMINANCE_ALPHA
               || format == FORMAT_INTENSITY || format == FORMAT_RGBA;
    bool grey = format == FORMAT_LUMINANCE || format == FORMAT_LUMINANCE_ALPHA
             || format == FORMAT_INTENSITY;
    t.color = grey ? texel.rrr : texel.rgb;
    t.alpha = format == FORMAT_INTENSITY ? texel.r : texel.a;
    return t;
}

vec4 texenv(int mode, int format, vec4 previous, vec4 texel, vec4 env_color) {
    TexelComponents s = texel_components(format, texel);
    vec3 color = previous.rgb;
    float alpha = previous.a;
    if (mode == ENV_REPLACE) {
        if (s.has_color) color = s.color;
        if (s.has_alpha) alpha = s.alpha;
    } else if (mode == ENV_MODULATE) {
        if (s.has_color) color = previous.rgb * s.color;
        if (s.has_alpha) alpha = previous.a * s.alpha;
    }
    return vec4(color, alpha);
}
