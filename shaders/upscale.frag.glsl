#version 330 core
// Bilinear lookup of the scaled scene (the texture's filter is GL_LINEAR; its alpha is 1).
in vec2 v_uv;
uniform sampler2D u_scene;
out vec4 o_colour;
void main() { o_colour = texture(u_scene, v_uv); }
