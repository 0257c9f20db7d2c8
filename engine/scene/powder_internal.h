// Shared between the powder_*.cpp files; not part of the scene API.
#pragma once
#include <vector>

#include "engine/scene/powder.h"

namespace spreadlab::powder {

// at_rest() with the union integrated on a resolution x resolution grid (make_clump_template).
std::vector<SphereSpec> at_rest_res(const std::vector<SphereSpec>& s, int resolution);
// Longest over shortest extent along the template's principal axes.
double aspect_ratio_of(const ClumpTemplate& t);
// Fills dv_over_da, aspect_ratio and min_radius of t from t.spheres (d_a seen from +z).
void derive(ShapeTemplate& t);

}  // namespace spreadlab::powder
