#version 460
// Soft studio lighting of a face, lights fixed to the camera so every view is lit alike:
// a warm key (upper left), a cool fill (right), a rim from behind, and sky/ground ambient.
// Skin: wrapped diffuse (light bleeding past the terminator, a cheap stand-in for subsurface
// scattering) tinted red near the terminator, plus a broad, faint specular sheen.
// Eyes: sharper, stronger specular (wet cornea). Teeth/mouth: less light, little sheen.
//
// Cost matters: lavapipe runs this per fragment on the CPU. Everything is in view space
// (face.vert), so light directions and Blinn half vectors (distant viewer along +z) are
// compile-time constants; gamma 2 stands in for the sRGB curve and Schlick's rational
// function for pow().
#extension GL_GOOGLE_include_directive : require
#include "layout.glsl"

layout(push_constant) uniform Push { ShadePush pc; };
layout(set = 0, binding = 3) uniform sampler2D albedoMap;

layout(location = 0) in vec3 vView;
layout(location = 1) in vec3 vNormal;
layout(location = 2) in vec2 vUv;
layout(location = 3) flat in uint vMaterial;
layout(location = 0) out vec4 outColor;

vec3 srgbToLinear(vec3 c) { return c * c; }
vec3 linearToSrgb(vec3 c) { return sqrt(clamp(c, 0.0, 1.0)); }
float powSchlick(float x, float n) { return x / (n - n * x + x); }

const vec3 kLightDir[3] = vec3[3](normalize(vec3(-0.55, 0.6, 0.75)), normalize(vec3(0.8, 0.1, 0.55)),
                                  normalize(vec3(0.2, 0.5, -0.85)));
const vec3 kHalf[3] = vec3[3](normalize(kLightDir[0] + vec3(0, 0, 1)), normalize(kLightDir[1] + vec3(0, 0, 1)),
                              normalize(kLightDir[2] + vec3(0, 0, 1)));
const vec3 kLightColor[3] = vec3[3](vec3(1.05, 0.98, 0.92), vec3(0.35, 0.40, 0.48), vec3(0.35, 0.35, 0.38));

void main() {
  vec3 toEye = normalize(-vView);
  vec3 n = normalize(vNormal);
  if (dot(n, toEye) < 0.0) n = -n;  // inside of the lips, eyelids, mouth cavity

  vec3 albedo = pc.cameraUp.w > 0.5 ? srgbToLinear(texture(albedoMap, vUv).rgb)
                                    : vec3(0.80, 0.60, 0.50);
  float wrap = 0.45, specPower = 24.0, specStrength = 0.05, lightScale = 1.0;
  vec3 scatterTint = vec3(0.22, 0.05, 0.02);
  if (vMaterial == 1u) { wrap = 0.15; specPower = 120.0; specStrength = 0.6; scatterTint = vec3(0.0); }
  else if (vMaterial == 2u) { wrap = 0.3; specPower = 16.0; specStrength = 0.02; lightScale = 0.55; scatterTint = vec3(0.0); }

  vec3 color = albedo * mix(vec3(0.10, 0.09, 0.08), vec3(0.16, 0.17, 0.20), 0.5 + 0.5 * n.y);
  for (int l = 0; l < 3; ++l) {
    float ndl = dot(n, kLightDir[l]);
    float diffuse = max((ndl + wrap) / (1.0 + wrap), 0.0);
    // A reddish band where the wrapped light passes the terminator (scattered light in skin).
    vec3 scatter = scatterTint * max(diffuse - max(ndl, 0.0), 0.0);
    float spec = ndl > 0.0 ? specStrength * powSchlick(max(dot(n, kHalf[l]), 0.0), specPower) : 0.0;
    color += kLightColor[l] * (albedo * (diffuse + scatter) + spec);
  }
  // Fresnel-ish rim so the silhouette separates from the background.
  float facing = 1.0 - max(dot(n, toEye), 0.0);
  color += 0.08 * facing * facing * facing * vec3(0.9, 0.9, 1.0);
  outColor = vec4(linearToSrgb(color * lightScale), 1.0);
}
