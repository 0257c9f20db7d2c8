// The version of the engine's results: bumped by every change that alters a bit of a run's
// state (a kernel rounded differently, a stage reordered), so that the caches keyed by a scene
// (poured beds, engine/scene/bed.cpp; gap simulations, engine/gap/simulator.cpp) never serve a
// state or an observation that another version computed: with the cache and without it the
// same scene and seed then give the same bits.
//   1: up to session 11 (2026-12-18).
//   2: the rotation series multiplied, not divided; the JKR inversion by 1/R (session 12).
#pragma once

namespace spreadlab {

inline constexpr int kResultsVersion = 2;

}  // namespace spreadlab
