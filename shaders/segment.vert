#version 330 core
// Segments (force chains, cracks, joint planes, walls, arrows) as instanced quads: one instance
// per segment, endpoints in world units (m), width in pixels.
layout(location = 0) in vec4 a_ends;  // p0.xy, p1.xy
layout(location = 1) in float a_width;
layout(location = 2) in vec4 a_color;

uniform vec4 u_world;
uniform vec2 u_viewport;

flat out vec2 v_p0;
flat out vec2 v_p1;
flat out float v_half_width;
flat out vec4 v_color;

void main() {
  vec2 p0 = a_ends.xy * u_world.xy + u_world.zw;
  vec2 p1 = a_ends.zw * u_world.xy + u_world.zw;
  float w = a_width;
  vec4 color = a_color;
  // Thinner than a pixel: draw one pixel wide and fade, so small forces stay proportional.
  if (w < 1.0) {
    color.a *= max(w, 0.0);
    w = 1.0;
  }
  float hw = 0.5 * w;
  vec2 d = p1 - p0;
  float len = length(d);
  vec2 t = len > 1e-6 ? d / len : vec2(1.0, 0.0);
  vec2 n = vec2(-t.y, t.x);
  float ext = hw + 1.0;  // slack for the anti-aliased edge and the round caps
  vec2 base = (gl_VertexID & 1) != 0 ? p1 + t * ext : p0 - t * ext;
  vec2 p = base + n * ((gl_VertexID & 2) != 0 ? ext : -ext);
  v_p0 = p0;
  v_p1 = p1;
  v_half_width = hw;
  v_color = color;
  gl_Position = vec4(p / u_viewport * 2.0 - 1.0, 0.0, 1.0);
}
