#version 330 core
// Bump mapping as the lecture teaches it, and the steps beyond: the surface normal N is
// perturbed in the tangent frame (T along +u, B along +v, N), then lit with Blinn-Phong.
//   bump:       bU = h(x-1, y) - h(x+1, y), bV = h(x, y-1) - h(x, y+1) (central differences
//               between the two neighbours, two texels apart; y up as texture space),
//               N' = N + strength * (bU T + bV B)
//   normal-map: N' = T n.x + B n.y + N n.z, n read from unit 1 (n * 0.5 + 0.5)
//   parallax:   first shift (u, v) towards the viewer by the height there, then bump
//   occlusion:  march the view ray down through the height field in u_layers layers, take where
//               it crosses (interpolated between the two layers around it), then bump
// Keep in step with app/cpu/shading.py. The choices u_method (METHOD_*), u_show_normals,
// u_albedo_texture and u_specular are the variant's (app/shading/bump.py declares them,
// app/gpu/variants.py writes them): constants of the state drawn, so only its method is
// compiled, or uniforms in the generic variant.


uniform sampler2D u_texture0;  // heights (red)
uniform sampler2D u_texture1;  // normal map
uniform float u_strength;
uniform float u_parallax_depth;
uniform int u_layers;          // parallax occlusion mapping's layers
uniform vec2 u_texel;          // one texel of the height map, in texture coordinates
uniform vec4 u_light;          // w = 0: towards the light, unit length; w = 1: its position
uniform vec3 u_eye;            // the camera, world space
uniform vec3 u_albedo;
uniform vec4 u_terms;          // ambient, diffuse, specular, shininess

in vec3 v_position;
in vec3 v_normal;
in vec3 v_tangent;
in float v_handedness;
in vec2 v_uv;

out vec4 frag_color;

float height_at(vec2 uv) {
    return texture(u_texture0, uv).r;
}

vec3 bumped(vec3 N, vec3 T, vec3 B, vec2 uv) {
    float bu = height_at(uv - vec2(u_texel.x, 0.0)) - height_at(uv + vec2(u_texel.x, 0.0));
    float bv = height_at(uv - vec2(0.0, u_texel.y)) - height_at(uv + vec2(0.0, u_texel.y));
    return normalize(N + u_strength * (bu * T + bv * B));
}

vec2 parallax(vec2 uv, vec3 view) {
    float height = textureLod(u_texture0, uv, 0.0).r;
    return uv + view.xy / view.z * (height - 0.5) * u_parallax_depth;
}

vec2 occlusion(vec2 uv, vec3 view) {
    vec2 step_uv = view.xy / view.z * u_parallax_depth / float(u_layers);
    float layer_step = 1.0 / float(u_layers);
    float layer = 0.0;
    vec2 here = uv;
    float depth = 1.0 - textureLod(u_texture0, here, 0.0).r;  // depth below the top
    vec2 before = here;
    float before_gap = layer - depth;
    for (int i = 0; i < u_layers; ++i) {  // every layer, no early exit: uniform control flow
        if (layer < depth) {
            before = here;
            before_gap = layer - depth;
            here -= step_uv;
            layer += layer_step;
            depth = 1.0 - textureLod(u_texture0, here, 0.0).r;
        }
    }
    float after_gap = layer - depth;
    float t = after_gap - before_gap == 0.0 ? 0.0 : after_gap / (after_gap - before_gap);
    return mix(here, before, t);
}

void main() {
    vec3 N = normalize(v_normal);
    vec3 T = normalize(v_tangent - N * dot(N, v_tangent));
    vec3 B = cross(N, T) * (v_handedness < 0.0 ? -1.0 : 1.0);
    vec3 V = normalize(u_eye - v_position);
    vec2 uv = v_uv;
    vec3 view = vec3(dot(V, T), dot(V, B), dot(V, N));
    if (u_method == METHOD_PARALLAX) uv = parallax(uv, view);
    if (u_method == METHOD_OCCLUSION) uv = occlusion(uv, view);
    vec3 normal = N;
    if (u_method == METHOD_NORMAL_MAP) {
        vec3 n = texture(u_texture1, uv).xyz * 2.0 - 1.0;
        normal = normalize(T * n.x + B * n.y + N * n.z);
    } else if (u_method != METHOD_OFF) {
        normal = bumped(N, T, B, uv);
    }
    if (u_show_normals) {
        frag_color = vec4(normal * 0.5 + 0.5, 1.0);
        return;
    }
    vec3 L = u_light.w == 0.0 ? u_light.xyz : normalize(u_light.xyz - v_position);
    float diffuse = max(dot(normal, L), 0.0);
    // u_albedo_texture: albedo = unit 0's texel * u_albedo (method off only)
    vec3 albedo = u_albedo_texture ? u_albedo * texture(u_texture0, uv).rgb : u_albedo;
    vec3 color = albedo * (u_terms.x + u_terms.y * diffuse);
    if (u_specular) {  // false where the specular term is 0: the same sum, less its + 0
        vec3 H = normalize(L + V);
        float specular = diffuse > 0.0 ? pow(max(dot(normal, H), 0.0), u_terms.w) : 0.0;
        color += u_terms.z * specular;
    }
    frag_color = vec4(clamp(color, 0.0, 1.0), 1.0);
}
