#include "io/render/shaders.hpp"

namespace trajopt::render::shaders {

const char* const kShadowVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
uniform mat4 u_model;
uniform mat4 u_light_view_proj;
void main() { gl_Position = u_light_view_proj * u_model * vec4(a_position, 1.0); }
)";

const char* const kShadowFragment = R"(#version 330 core
void main() {}
)";

const char* const kSceneVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_color;
uniform mat4 u_model;
uniform mat3 u_normal_matrix;
uniform mat4 u_view_proj;
uniform mat4 u_light_view_proj;
uniform vec4 u_tint;
out vec3 v_world;
out vec3 v_normal;
out vec4 v_color;
out vec4 v_light;
void main() {
  vec4 w = u_model * vec4(a_position, 1.0);
  v_world = w.xyz;
  v_normal = u_normal_matrix * a_normal;
  v_color = a_color * u_tint;
  v_light = u_light_view_proj * w;
  gl_Position = u_view_proj * w;
}
)";

const char* const kSceneFragment = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
in vec4 v_color;
in vec4 v_light;
uniform sampler2DShadow u_shadow_map;
uniform float u_shadow_texel;    // 1 / shadow map size
uniform vec3 u_sun;              // unit vector towards the sun
uniform vec3 u_eye;              // camera position [m]
uniform float u_specular;        // highlight strength (robot: some, ground: none)
uniform int u_grid;              // 1: draw the ground grid
uniform float u_grid_cell;       // minor grid spacing [m]; major lines every 10 cells
uniform vec3 u_fog_color;
uniform vec2 u_fog_range;        // fog from .x to .y metres from the camera
out vec4 frag_color;

float sun_visibility() {
  vec3 p = v_light.xyz / v_light.w * 0.5 + 0.5;
  if (p.x <= 0.0 || p.x >= 1.0 || p.y <= 0.0 || p.y >= 1.0 || p.z >= 1.0) return 1.0;
  // Four bilinear comparisons (each already blends 2x2 texels): a soft edge of about 3 texels.
  float lit = 0.0;
  for (int i = 0; i < 4; ++i) {
    vec2 o = vec2((i & 1) == 0 ? -1.0 : 1.0, (i & 2) == 0 ? -1.0 : 1.0) * u_shadow_texel;
    lit += texture(u_shadow_map, vec3(p.xy + o, p.z));
  }
  return 0.25 * lit;
}

// Anti-aliased grid lines: 1 where a line of spacing `cell` and width `w` pixels passes.
float grid_line(vec2 xy, float cell, float w) {
  vec2 g = xy / cell;
  vec2 d = abs(fract(g - 0.5) - 0.5) / max(fwidth(g), vec2(1e-6));
  return 1.0 - clamp(min(d.x, d.y) - 0.5 * w + 0.5, 0.0, 1.0);
}

void main() {
  vec3 n = normalize(v_normal);
  vec3 view = normalize(u_eye - v_world);
  if (dot(n, view) < 0.0) n = -n;  // two-sided: thin parts and mirrored meshes
  vec3 base = v_color.rgb;
  if (u_grid == 1) {
    // Lines fade where they get denser than a few pixels, so the far ground does not moire.
    float minor = grid_line(v_world.xy, u_grid_cell, 1.0);
    float major = grid_line(v_world.xy, 10.0 * u_grid_cell, 2.0);
    float fade = clamp(1.0 - 4.0 * length(fwidth(v_world.xy / u_grid_cell)), 0.0, 1.0);
    base *= 1.0 - 0.18 * minor * fade - 0.25 * major * clamp(fade * 4.0, 0.0, 1.0);
  }
  float visible = sun_visibility();
  float sun = max(dot(n, u_sun), 0.0) * visible;
  float up = 0.5 + 0.5 * n.z;
  vec3 ambient = mix(vec3(0.30, 0.28, 0.26), vec3(0.55, 0.60, 0.68), up);
  vec3 h = normalize(u_sun + view);
  float spec = u_specular * pow(max(dot(n, h), 0.0), 40.0) * step(0.0, dot(n, u_sun)) * visible;
  vec3 color = base * (ambient + sun * vec3(0.78, 0.75, 0.70)) + vec3(spec);
  float fog = smoothstep(u_fog_range.x, u_fog_range.y, length(v_world - u_eye));
  frag_color = vec4(mix(color, u_fog_color, fog), 1.0);
}
)";

const char* const kSkyVertex = R"(#version 330 core
out float v_height;
void main() {
  // One triangle covering the screen, from the vertex index alone.
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2)) * 2.0 - 1.0;
  v_height = p.y * 0.5 + 0.5;
  gl_Position = vec4(p, 0.999, 1.0);
}
)";

const char* const kSkyFragment = R"(#version 330 core
in float v_height;
uniform vec3 u_horizon;
uniform vec3 u_zenith;
out vec4 frag_color;
void main() { frag_color = vec4(mix(u_horizon, u_zenith, clamp(v_height, 0.0, 1.0)), 1.0); }
)";

}  // namespace trajopt::render::shaders
