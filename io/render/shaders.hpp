#pragma once
// The GLSL 3.30 sources of the render passes:
//   shadow: depth only, from the light (a directional sun), into the shadow map;
//   scene:  per-pixel lighting: a sun with shadow-map shadows (4 filtered comparisons for
//           soft edges), a sky/ground hemisphere ambient term, a small specular highlight, a
//           grid on the ground, and fog towards the horizon colour;
//   sky:    a vertical gradient behind everything.
namespace trajopt::render::shaders {

extern const char* const kShadowVertex;
extern const char* const kShadowFragment;
extern const char* const kSceneVertex;
extern const char* const kSceneFragment;
extern const char* const kSkyVertex;
extern const char* const kSkyFragment;

}  // namespace trajopt::render::shaders
