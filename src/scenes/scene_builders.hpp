#pragma once
// One definition per scene; each lives in its own scenes/<name>_case.cpp.
#include <vector>

#include "scenes/registry.hpp"

namespace gf {
SceneDef advection_scene_def();
SceneDef tumbler_scene_def();
std::vector<SceneDef> flow_scene_defs();  // haff, haff-yield, lithostatic, shear, dam-break, acoustic
std::vector<SceneDef> extreme_scene_defs();  // single-cell, falling-bed, temperature-spot, c-jump
SceneDef segregation_column_scene_def();
SceneDef segregation_diffusive_scene_def();
SceneDef segregation_tilted_scene_def();
}  // namespace gf
