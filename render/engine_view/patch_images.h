// Patch maps as images (analysis A4/A5): the layer from above with its empty bins marked
// (engine/analysis/patch_map.h, DIR/patch_map.png) and the same bins tinted over a rendered top
// view of the run's last snapshot (DIR/patch_overlay.png).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/analysis/patches.h"
#include "engine/record/snapshot.h"
#include "render/camera.h"
#include "render/headless.h"

namespace spreadlab::render {

inline constexpr uint8_t kEmptyBinTint[3] = {230, 30, 30};

// Tints every empty bin of r (at height z, m) in an RGBA image (rows top to bottom) drawn with
// this camera: alpha-blends kEmptyBinTint at `alpha` and draws the bin's outline. Bins that
// wrap round the periodic width W are drawn in two parts.
void tint_empty_bins(std::vector<uint8_t>& rgba, int width, int height, const Camera& cam,
                     const analysis::PatchResult& r, double W, float z, float alpha = 0.45f);

struct PatchImages {
  std::string map, overlay;  // paths written
  analysis::PatchResult result;
};

// From a finished run directory (layer.csv, summary.json): writes out_dir/patch_map.png and,
// drawing `last` from the top with `renderer`, out_dir/patch_overlay.png. InputError when the
// run directory has no layer or summary.
PatchImages write_patch_images(const std::string& run_dir, const std::string& out_dir, HeadlessRenderer& renderer,
                               const record::Snapshot& last, const RenderOptions& ropt);

}  // namespace spreadlab::render
