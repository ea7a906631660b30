#version 450
// bt-robot's head-camera shader pack for SAPIEN 3 (one raster pass): the vertex stage.
// The camera-space position is computed as SAPIEN's default pack computes it (the model-view
// matrix first, then the vertex), so Position and Segmentation come out bit for bit the same.

layout(set = 0, binding = 0) uniform CameraBuffer {
  mat4 viewMatrix;
  mat4 projectionMatrix;
  mat4 viewMatrixInverse;
  mat4 projectionMatrixInverse;
  float width;
  float height;
} cameraBuffer;

layout(set = 1, binding = 0) uniform ObjectTransformBuffer {
  mat4 modelMatrix;
} objectTransformBuffer;

layout(set = 1, binding = 1) uniform ObjectDataBuffer {
  uvec4 segmentation;
  float transparency;
  int shadeFlat;
} objectDataBuffer;

layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
layout(location = 3) in vec3 tangent;
layout(location = 4) in vec3 bitangent;

layout(location = 0) out vec4 outPositionRaw;
layout(location = 1) out vec2 outUV;
layout(location = 2) out flat uvec4 outSegmentation;
layout(location = 3) out vec3 outWorldNormal;

void main() {
  mat4 modelView = cameraBuffer.viewMatrix * objectTransformBuffer.modelMatrix;
  outPositionRaw = modelView * vec4(position, 1);
  gl_Position = cameraBuffer.projectionMatrix * outPositionRaw;
  outSegmentation = objectDataBuffer.segmentation;
  outUV = uv;
  outWorldNormal = transpose(inverse(mat3(objectTransformBuffer.modelMatrix))) * normal;
}
