#version 450
// bt-robot's head-camera shader pack: Color from the raster pass's Lighting, gamma 2.2 as SAPIEN's
// default composite; where nothing was drawn (Lighting's alpha 0), the scene's ambient light, as
// SAPIEN's default pack shows the background of a scene with no environment map.

// SAPIEN asks a composite stage that reads SceneBuffer for these constants (none is used here)
layout (constant_id = 0) const int NUM_DIRECTIONAL_LIGHTS = 0;
layout (constant_id = 1) const int NUM_POINT_LIGHTS = 0;
layout (constant_id = 2) const int NUM_DIRECTIONAL_LIGHT_SHADOWS = 0;
layout (constant_id = 3) const int NUM_POINT_LIGHT_SHADOWS = 0;
layout (constant_id = 4) const int NUM_TEXTURED_LIGHT_SHADOWS = 0;
layout (constant_id = 5) const int NUM_SPOT_LIGHT_SHADOWS = 0;
layout (constant_id = 6) const int NUM_SPOT_LIGHTS = 0;

layout(set = 0, binding = 0) uniform sampler2D samplerLighting;

layout(set = 1, binding = 0) uniform CameraBuffer {
  mat4 viewMatrix;
  mat4 projectionMatrix;
  mat4 viewMatrixInverse;
  mat4 projectionMatrixInverse;
  float width;
  float height;
} cameraBuffer;

struct PointLight { vec4 position; vec4 emission; };
struct DirectionalLight { vec4 direction; vec4 emission; };
struct SpotLight { vec4 position; vec4 direction; vec4 emission; };

layout(set = 2, binding = 0) uniform SceneBuffer {
  vec4 ambientLight;
  DirectionalLight directionalLights[3];
  SpotLight spotLights[10];
  PointLight pointLights[10];
  SpotLight texturedLights[1];
} sceneBuffer;

layout(location = 0) in vec2 inUV;

layout(location = 0) out vec4 outColor;

void main() {
  vec4 lit = texture(samplerLighting, inUV);
  vec3 color = lit.a > 0 ? lit.rgb : sceneBuffer.ambientLight.rgb;
  outColor = vec4(clamp(pow(color, vec3(1 / 2.2)), vec3(0), vec3(1)), 1.0);
}
