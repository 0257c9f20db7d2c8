// The version of the engine's results: bumped by every change that alters a bit of a run's
// state (a kernel rounded differently, a stage reordered), so that the caches keyed by a scene
// (poured beds, engine/scene/bed.cpp; gap simulations, engine/gap/simulator.cpp) never serve a
// state or an observation that another version computed: with the cache and without it the
// same scene and seed then give the same bits.
//   1: up to session 11 (2026-12-18).
//   2: the rotation series multiplied, not divided; the JKR inversion by 1/R (session 12).
#pragma once
#include <string>

namespace spreadlab {

inline constexpr int kResultsVersion = 2;

// "results=<kResultsVersion>;": the salt of every cache key of computed results
// (Scene::hash_of's salt), so that another version of the engine's arithmetic misses them.
inline std::string results_salt() { return "results=" + std::to_string(kResultsVersion) + ";"; }

}  // namespace spreadlab
