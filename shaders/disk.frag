#version 330 core
// Anti-aliased disk: coverage falls linearly over one pixel across the rim. An optional darker
// outline keeps touching disks of one colour (a clump) distinguishable.
flat in vec2 v_center;
flat in float v_radius;
flat in vec4 v_color;

uniform float u_outline_px;

out vec4 o_color;

void main() {
  float d = length(gl_FragCoord.xy - v_center);
  float cover = clamp(v_radius - d + 0.5, 0.0, 1.0);
  if (cover <= 0.0) discard;
  vec3 rgb = v_color.rgb;
  float outline = min(u_outline_px, 0.2 * v_radius);
  if (outline > 0.0) {
    float rim = clamp(d - (v_radius - outline) + 0.5, 0.0, 1.0);
    rgb = mix(rgb, rgb * 0.55, rim);
  }
  o_color = vec4(rgb, v_color.a * cover);
}
