// The patch map: the layer seen from above (clumps as discs shaded by volume, the base pale
// tan), every empty bin (Eq. 5) tinted red, a row of red legend marks under the layer (one per
// x-stride with an empty bin, as the paper's Fig. 13) and an x axis in units of D.
// x to the right, y upwards (y stretched when the layer would be under 160 px high).
#pragma once
#include <string>

#include "engine/analysis/layer_csv.h"
#include "engine/analysis/patches.h"
#include "engine/util/png.h"

namespace spreadlab::analysis {

Image draw_patch_map(const Layer& layer, const PatchResult& r);
std::string patch_map_png(const Layer& layer, const PatchResult& r);  // PNG bytes

}  // namespace spreadlab::analysis
