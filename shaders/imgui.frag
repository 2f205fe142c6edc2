#version 330 core
// The font atlas is alpha-only (GL_R8): glyph coverage times the vertex colour.
in vec2 v_uv;
in vec4 v_color;

uniform sampler2D u_texture;

out vec4 o_color;

void main() {
  o_color = vec4(v_color.rgb, v_color.a * texture(u_texture, v_uv).r);
}
