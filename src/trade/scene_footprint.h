#pragma once
// How much of the screen a scene object covers, which is what decides the bake
// resolution the scene requires (Kettner 2017: model only what the scene needs).
#include <string>

#include "render/scene.h"

namespace cl::trade {

// Pixels across the object on a width x height film: the larger side of the
// screen-space box of its vertices in front of the camera, clipped to the film.
// 0 when nothing of it is in front of the camera.
int screen_pixels(const render::Scene& scene, size_t object, int width, int height);

// The OBJ file the scene gives for the object ("" for a sphere or quad shape): the
// baker reads UV charts, P and N from it for position-dependent arguments.
std::string object_mesh_path(const render::Scene& scene, size_t object);

}  // namespace cl::trade
