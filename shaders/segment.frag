#version 330 core
// Anti-aliased capsule (segment with round caps) from the distance to the centre line.
flat in vec2 v_p0;
flat in vec2 v_p1;
flat in float v_half_width;
flat in vec4 v_color;

out vec4 o_color;

void main() {
  vec2 pa = gl_FragCoord.xy - v_p0;
  vec2 ba = v_p1 - v_p0;
  float h = clamp(dot(pa, ba) / max(dot(ba, ba), 1e-12), 0.0, 1.0);
  float dist = length(pa - ba * h);
  float cover = clamp(v_half_width - dist + 0.5, 0.0, 1.0);
  if (cover <= 0.0) discard;
  o_color = vec4(v_color.rgb, v_color.a * cover);
}
