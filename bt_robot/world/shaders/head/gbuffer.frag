#version 450
// bt-robot's head-camera shader pack for SAPIEN 3: the raster pass's fragment stage.
// Segmentation and Position's xyz (camera space) as the default pack gives them (Position's w is
// 1 here, the default's depth); Lighting, the colour in linear light: the scene's ambient and
// directional lights on the albedo (Lambert: albedo / pi), no specular, no shadows, no image
// lighting. composite0.frag turns it into Color.

layout (constant_id = 0) const int NUM_DIRECTIONAL_LIGHTS = 0;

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

layout(set = 2, binding = 0) uniform MaterialBuffer {
  vec4 emission;
  vec4 baseColor;
  float fresnel;
  float roughness;
  float metallic;
  float transmission;
  float ior;
  float transmissionRoughness;
  int textureMask;
  int padding1;
  vec4 textureTransforms[6];
} materialBuffer;

layout(set = 2, binding = 1) uniform sampler2D colorTexture;
layout(set = 2, binding = 2) uniform sampler2D roughnessTexture;
layout(set = 2, binding = 3) uniform sampler2D normalTexture;
layout(set = 2, binding = 4) uniform sampler2D metallicTexture;
layout(set = 2, binding = 5) uniform sampler2D emissionTexture;

struct PointLight { vec4 position; vec4 emission; };
struct DirectionalLight { vec4 direction; vec4 emission; };
struct SpotLight { vec4 position; vec4 direction; vec4 emission; };

layout(set = 3, binding = 0) uniform SceneBuffer {
  vec4 ambientLight;
  DirectionalLight directionalLights[3];
  SpotLight spotLights[10];
  PointLight pointLights[10];
  SpotLight texturedLights[1];
} sceneBuffer;

layout(location = 0) in vec4 inPositionRaw;
layout(location = 1) in vec2 inUV;
layout(location = 2) in flat uvec4 inSegmentation;
layout(location = 3) in vec3 inWorldNormal;

layout(location = 0) out vec4 outLighting;
layout(location = 1) out vec4 outPosition;
layout(location = 2) out uvec4 outSegmentation;

void main() {
  // w = 1: SAPIEN blends this attachment by its alpha, xyz * w (the default's xyz are not scaled)
  outPosition = vec4(inPositionRaw.xyz, 1.0);
  outSegmentation = inSegmentation;

  vec4 albedo = materialBuffer.baseColor;
  if ((materialBuffer.textureMask & 1) != 0) {
    albedo = texture(colorTexture, inUV * materialBuffer.textureTransforms[0].zw + materialBuffer.textureTransforms[0].xy);
  }
  // the normal turned towards the camera (a face seen from behind is lit as its front)
  vec3 n = normalize(inWorldNormal);
  vec3 toCamera = cameraBuffer.viewMatrixInverse[3].xyz - (cameraBuffer.viewMatrixInverse * vec4(inPositionRaw.xyz, 1)).xyz;
  if (dot(n, toCamera) < 0) {
    n = -n;
  }
  vec3 light = sceneBuffer.ambientLight.rgb;
  for (int i = 0; i < NUM_DIRECTIONAL_LIGHTS; ++i) {
    vec3 toLight = -normalize(sceneBuffer.directionalLights[i].direction.xyz);
    light += sceneBuffer.directionalLights[i].emission.rgb * max(dot(n, toLight), 0.0) / 3.141592653589793;
  }
  outLighting = vec4(albedo.rgb * light + materialBuffer.emission.rgb, 1.0);
}
