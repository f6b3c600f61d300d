// The host's form of the consistency vote (shaders/texel_consistency_shared.h,
// voteBlock), for the CPU reference and the tests that compare the two; and
// the input check the texel consistency files share.
#pragma once

#include <cstdint>
#include <span>

#include "texel_consistency_shared.h"
#include "texturing/texel_consistency.h"

namespace vktex {

// The vote of one block from its kConsistencySlots slot words: the result of
// shader::voteBlock on the decoded samples, computed over the present samples
// only with each pair's distance once. `count` gets the number of samples.
shader::BlockVote voteBlockFast(std::span<const uint32_t> words, int base, uint32_t& count);

// Throws vktex::Error unless `faces` has checked candidates and a chart for
// every face (what the consensus, the exposure and the counts read).
void checkConsistencyFaces(const ConsistencyFaces& faces);

}  // namespace vktex
