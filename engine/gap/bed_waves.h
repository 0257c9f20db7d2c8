// The order in which a batch of simulations is started so that no settled bed is poured twice.
// Runs of one seed and material at different gaps or speeds share a bed (the bed cache key
// leaves out blade.gap_over_D and blade.speed), but two of them started at once would both pour
// it (the cache has no lock): at the fast tier that is 17-35 s of a core wasted per pair.
#pragma once
#include <string>
#include <vector>

namespace spreadlab::gap {

// keys[i]: the bed cache key of task i ("" = no shared bed, e.g. bed.cache off); cached[i]: its
// bed is in the cache already. Wave 1: every task with no bed to share, an already cached bed,
// or the first task of each uncached bed; wave 2: the rest (they load the bed wave 1 poured).
// Indices keep their order within a wave; a wave that would be empty is left out.
std::vector<std::vector<size_t>> bed_waves(const std::vector<std::string>& keys, const std::vector<bool>& cached);

}  // namespace spreadlab::gap
