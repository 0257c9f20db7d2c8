// A synthetic record::Snapshot with no simulation (tests, benchmarks): the synthetic render
// scene's heap and layer (render/synthetic_scene.h) as two-sphere clumps with speeds and contacts
// between touching spheres of neighbouring clumps. Deterministic for a given seed.
#pragma once
#include <cstdint>

#include "engine/record/snapshot.h"

namespace spreadlab::render {

record::Snapshot make_synthetic_snapshot(int spheres, uint32_t seed = 1);

}  // namespace spreadlab::render
