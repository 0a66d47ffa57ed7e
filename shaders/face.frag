#version 460
// Soft studio lighting of a face, lights fixed to the camera so every view is lit alike:
// a warm key (upper left), a cool fill (right), a rim from behind, and sky/ground ambient.
// Skin: wrapped diffuse (light bleeding past the terminator, a cheap stand-in for subsurface
// scattering) tinted red near the terminator, plus a broad, faint specular sheen.
// Eyes: sharper, stronger specular (wet cornea). Teeth/mouth: less light, little sheen.
#extension GL_GOOGLE_include_directive : require
#include "layout.glsl"

layout(push_constant) uniform Push { ShadePush pc; };
layout(set = 0, binding = 3) uniform sampler2D albedoMap;

layout(location = 0) in vec3 vWorld;
layout(location = 1) in vec3 vNormal;
layout(location = 2) in vec2 vUv;
layout(location = 3) flat in uint vMaterial;
layout(location = 0) out vec4 outColor;

// Gamma 2 instead of the sRGB curve, and Schlick's rational stand-in for pow(x, n): lavapipe
// runs this shader on the CPU, where pow() is most of the cost of a fragment.
vec3 srgbToLinear(vec3 c) { return c * c; }
vec3 linearToSrgb(vec3 c) { return sqrt(clamp(c, 0.0, 1.0)); }
float powSchlick(float x, float n) { return x / (n - n * x + x); }

void main() {
  vec3 right = pc.cameraRight.xyz;
  vec3 up = pc.cameraUp.xyz;
  vec3 toEye = normalize(pc.cameraPos.xyz - vWorld);
  vec3 back = normalize(cross(right, up));  // points from the scene towards the camera
  vec3 n = normalize(vNormal);
  if (dot(n, toEye) < 0.0) n = -n;  // inside of the lips, eyelids, mouth cavity

  vec3 albedo = pc.cameraUp.w > 0.5 ? srgbToLinear(texture(albedoMap, vUv).rgb)
                                    : vec3(0.80, 0.60, 0.50);
  float wrap = 0.45, specPower = 24.0, specStrength = 0.05, lightScale = 1.0;
  if (vMaterial == 1u) { wrap = 0.15; specPower = 120.0; specStrength = 0.6; }
  else if (vMaterial == 2u) { wrap = 0.3; specPower = 16.0; specStrength = 0.02; lightScale = 0.55; }

  vec3 lightDir[3] = vec3[3](normalize(-0.55 * right + 0.6 * up + 0.75 * back),
                             normalize(0.8 * right + 0.1 * up + 0.55 * back),
                             normalize(0.2 * right + 0.5 * up - 0.85 * back));
  vec3 lightColor[3] = vec3[3](vec3(1.05, 0.98, 0.92), vec3(0.35, 0.40, 0.48), vec3(0.35, 0.35, 0.38));

  vec3 color = albedo * mix(vec3(0.10, 0.09, 0.08), vec3(0.16, 0.17, 0.20), 0.5 + 0.5 * dot(n, up));
  for (int l = 0; l < 3; ++l) {
    float ndl = dot(n, lightDir[l]);
    float diffuse = max((ndl + wrap) / (1.0 + wrap), 0.0);
    // A reddish band where the wrapped light passes the terminator (scattered light in skin).
    vec3 scatter = vMaterial == 0u ? vec3(0.22, 0.05, 0.02) * max(diffuse - max(ndl, 0.0), 0.0)
                                   : vec3(0.0);
    vec3 h = normalize(lightDir[l] + toEye);
    float spec = specStrength * powSchlick(max(dot(n, h), 0.0), specPower) * step(0.0, ndl);
    color += lightColor[l] * (albedo * (diffuse + scatter) + spec);
  }
  // Fresnel-ish rim so the silhouette separates from the background.
  float facing = 1.0 - max(dot(n, toEye), 0.0);
  float rim = facing * facing * facing;
  color += 0.08 * rim * vec3(0.9, 0.9, 1.0);
  outColor = vec4(linearToSrgb(color * lightScale), 1.0);
}
