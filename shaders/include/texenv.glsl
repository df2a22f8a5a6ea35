// One texture environment stage (glTexEnv), with the formulas of GL 2.1 tables 3.20-3.25 and
// ARB_texture_env_dot3. Cp/Ap: the incoming fragment colour; Cs/As: the texture, read
// through its base format; Cc: GL_TEXTURE_ENV_COLOR. Every mode and COMBINE function is a
// branch on the stage's choices: constants in a variant specialised to the state, so the
// compiler keeps only its formula, uniforms in the generic variant. The enumerations
// (ENV_*, FORMAT_*, FN_*, SRC_*: SRC_TEXTURE the stage's own unit, SRC_TEXTUREn any unit's,
// ARB_texture_env_crossbar; OP_*) come from app.core.scene through the prelude of
// app/gpu/variants.py. Keep in step with app/cpu/texenv.py (which shares nothing with this
// file but the stage description).

// A stage's state, as the variant's choices and uniforms give it.
struct Stage {
    int mode;
    vec4 env_color;
    int rgb_function;
    int alpha_function;
    ivec3 rgb_sources;
    ivec3 rgb_operands;
    ivec3 alpha_sources;
    ivec3 alpha_operands;
    vec2 scale;  // GL_RGB_SCALE, GL_ALPHA_SCALE
};

// The components a base format holds (GL 2.1 table 3.20), from a texel stored as RGBA8:
// L and I live in red, alpha in alpha. Missing colour reads as (0, 0, 0), missing alpha as 1.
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
    t.color = t.has_color ? (grey ? texel.rrr : texel.rgb) : vec3(0.0);
    t.alpha = format == FORMAT_INTENSITY ? texel.r : (t.has_alpha ? texel.a : 1.0);
    return t;
}

// REPLACE, MODULATE, DECAL, BLEND and ADD: GL 2.1 tables 3.21 and 3.22, row by base format.
vec4 texture_function(int mode, int format, vec4 previous, vec4 texel, vec4 env_color,
                      out bool undefined) {
    TexelComponents s = texel_components(format, texel);
    vec3 cp = previous.rgb;
    float ap = previous.a;
    vec3 color = cp;
    float alpha = ap;
    undefined = false;
    if (mode == ENV_REPLACE) {
        if (s.has_color) color = s.color;
        if (s.has_alpha) alpha = s.alpha;
    } else if (mode == ENV_MODULATE) {
        if (s.has_color) color = cp * s.color;
        if (s.has_alpha) alpha = ap * s.alpha;
    } else if (mode == ENV_DECAL) {
        if (format == FORMAT_RGB) color = s.color;
        else if (format == FORMAT_RGBA) color = mix(cp, s.color, s.alpha);
        else undefined = true;  // the tables give DECAL only for RGB and RGBA
    } else if (mode == ENV_BLEND) {
        if (s.has_color) color = cp * (1.0 - s.color) + env_color.rgb * s.color;
        if (format == FORMAT_INTENSITY) alpha = ap * (1.0 - s.alpha) + env_color.a * s.alpha;
        else if (s.has_alpha) alpha = ap * s.alpha;
    } else if (mode == ENV_ADD) {
        if (s.has_color) color = cp + s.color;
        if (format == FORMAT_INTENSITY) alpha = ap + s.alpha;
        else if (s.has_alpha) alpha = ap * s.alpha;
    }
    return clamp(vec4(color, alpha), 0.0, 1.0);
}

vec4 combine_source(int source, int unit, vec4 previous, vec4 primary, vec4 env_color,
                    vec4 texels[MAX_UNITS], int formats[MAX_UNITS]) {
    int index = source == SRC_TEXTURE0 ? 0 : (source == SRC_TEXTURE1 ? 1 : unit);
    if (source == SRC_CONSTANT) return env_color;
    if (source == SRC_PRIMARY_COLOR) return primary;
    if (source == SRC_PREVIOUS) return previous;
    TexelComponents t = texel_components(formats[index], texels[index]);
    return vec4(t.color, t.alpha);
}

vec3 rgb_operand(int operand, vec4 value) {
    if (operand == OP_SRC_COLOR) return value.rgb;
    if (operand == OP_ONE_MINUS_SRC_COLOR) return 1.0 - value.rgb;
    if (operand == OP_SRC_ALPHA) return vec3(value.a);
    return vec3(1.0 - value.a);
}

float alpha_operand(int operand, vec4 value) {
    return operand == OP_SRC_ALPHA ? value.a : 1.0 - value.a;
}

vec3 combine_rgb(int function, vec3 a0, vec3 a1, vec3 a2) {
    if (function == FN_REPLACE) return a0;
    if (function == FN_MODULATE) return a0 * a1;
    if (function == FN_ADD) return a0 + a1;
    if (function == FN_ADD_SIGNED) return a0 + a1 - 0.5;
    if (function == FN_INTERPOLATE) return a0 * a2 + a1 * (1.0 - a2);
    if (function == FN_SUBTRACT) return a0 - a1;
    return vec3(4.0 * dot(a0 - 0.5, a1 - 0.5));  // DOT3_RGB, DOT3_RGBA
}

float combine_alpha(int function, float a0, float a1, float a2) {
    if (function == FN_REPLACE) return a0;
    if (function == FN_MODULATE) return a0 * a1;
    if (function == FN_ADD) return a0 + a1;
    if (function == FN_ADD_SIGNED) return a0 + a1 - 0.5;
    if (function == FN_INTERPOLATE) return a0 * a2 + a1 * (1.0 - a2);
    return a0 - a1;  // SUBTRACT
}

// GL_COMBINE (GL 2.1 tables 3.23-3.25): each of RGB and alpha a function of three
// arguments, scaled and clamped. DOT3_RGBA puts the dot product into alpha too and ignores the alpha function.
vec4 combine(Stage stage, int unit, vec4 previous, vec4 primary, vec4 texels[MAX_UNITS],
             int formats[MAX_UNITS]) {
    vec3 rgb_args[3];
    float alpha_args[3];
    for (int k = 0; k < 3; ++k) {
        rgb_args[k] = rgb_operand(stage.rgb_operands[k],
            combine_source(stage.rgb_sources[k], unit, previous, primary, stage.env_color,
                           texels, formats));
        alpha_args[k] = alpha_operand(stage.alpha_operands[k],
            combine_source(stage.alpha_sources[k], unit, previous, primary, stage.env_color,
                           texels, formats));
    }
    vec3 rgb = combine_rgb(stage.rgb_function, rgb_args[0], rgb_args[1], rgb_args[2]);
    float alpha = stage.rgb_function == FN_DOT3_RGBA ? rgb.r
        : combine_alpha(stage.alpha_function, alpha_args[0], alpha_args[1], alpha_args[2]);
    return clamp(vec4(rgb * stage.scale.x, alpha * stage.scale.y), 0.0, 1.0);
}

vec4 texenv(Stage stage, int unit, vec4 previous, vec4 primary, vec4 texels[MAX_UNITS],
            int formats[MAX_UNITS], out bool undefined) {
    undefined = false;
    if (stage.mode == ENV_COMBINE) return combine(stage, unit, previous, primary, texels, formats);
    return texture_function(stage.mode, formats[unit], previous, texels[unit], stage.env_color,
                            undefined);
}
