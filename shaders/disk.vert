#version 330 core
// Disks as instanced quads: one instance per particle, the 4 corners come from gl_VertexID.
// World (m) -> pixels: px = xy * u_world.xy + u_world.zw (y points down, row 0 on top).
layout(location = 0) in vec2 a_center;
layout(location = 1) in float a_radius;
layout(location = 2) in vec4 a_color;

uniform vec4 u_world;
uniform vec2 u_viewport;

flat out vec2 v_center;
flat out float v_radius;
flat out vec4 v_color;

void main() {
  vec2 corner = vec2((gl_VertexID & 1) != 0 ? 1.0 : -1.0, (gl_VertexID & 2) != 0 ? 1.0 : -1.0);
  vec2 c = a_center * u_world.xy + u_world.zw;
  float r = a_radius * abs(u_world.x);
  // One pixel of slack around the disk so the anti-aliased edge is never cut by the quad.
  vec2 p = c + corner * (r + 1.0);
  v_center = c;
  v_radius = r;
  v_color = a_color;
  gl_Position = vec4(p / u_viewport * 2.0 - 1.0, 0.0, 1.0);
}
