#version 450
// bt-robot's head-camera shader pack: the composite pass covers the image with one triangle,
// vertices 0, 1, 2 at uv (0, 0), (2, 0), (0, 2).

layout(location = 0) out vec2 outUV;

void main() {
  outUV = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);
  gl_Position = vec4(outUV * 2.0 - 1.0, 0.0, 1.0);
}
