// Per-texel photo consistency: foreign occluders (a pole, a tree, a person
// that the mesh does not have) found per block of atlas texels, so a big
// face a pole covers by 5 % is not painted with the pole from the photo that
// ranks best there. The rules, step by step, are in
// shaders/texel_consistency_shared.h; this header has the host's side:
//  - the block layout of a page (representative texels, fixed at set-up);
//  - GpuTexelConsistency, which owns the evidence slots and runs the
//    consensus steps on the device (texel_consensus.comp), leaving per block
//    the verdict the texel passes read;
//  - the CPU reference of the consensus steps (the tests compare it with
//    the device, bit for bit: integers only);
//  - the report: which photos lost texels to the test, what was unverified,
//    where photos disagreed.
// The evidence itself is sampled by the texel sampler
// (GpuTexelSampler::gatherConsistency, texel_consistency_sample.comp), with
// its own visibility rule, so "seen" means the same in both.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "texturing/texel_candidates.h"
#include "vk/buffer.h"
#include "vk/buffer_view.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace vktex {

inline constexpr int64_t kEvidenceReduceMinPixels = 2'000'000;

// Where the consensus steps run: on the device (texel_consensus.comp), on the
// host (resolveConsistencyCpu: the same integers, the same result), or Auto:
// the host for a CPU Vulkan device, the device otherwise. On lavapipe the
// shader's small per-block arrays and branches cost ~1 s for the 1.1 M blocks
// of the 175k-face Sceaux atlas against ~0.1 s on the host's two threads.
enum class ConsensusPlace { Auto, Device, Host };

struct TexelConsistencyOptions {
    bool enabled = false;
    ConsensusPlace consensus = ConsensusPlace::Auto;
    // Two photos agree on a block when their log-RGB colours (ln(c + 5/255)
    // per channel) lie within this distance of each other, plus both
    // samples' own tolerances (noise and gradient, below). As the per-face
    // test's max_distance (selection/photo_consistency.h): above what
    // vignetting, JPEG and view-dependent shading do to a registered surface
    // once exposure is removed, below what a pole, a canopy or a passer-by of
    // another colour does (a dark pole on a mid-grey wall: > 1).
    double base_tolerance = 0.3;
    // Misregistration the photos are allowed, in pixels: next to texture
    // detail a photo off by this much sees another colour at the same point;
    // each sample's tolerance grows by its colour gradient times this.
    double misregistration_px = 1.0;
    // The evidence is gathered from the photos at 1 / evidence_reduce of
    // their size (1 or 2; 0: 2 for photos of at least kEvidenceReduceMinPixels,
    // 1 below). A second pass over the photos at full size doubles their
    // decode and raster (on the 175k-face Sceaux mesh, 11 photos of 6 MP:
    // 0.65 s of decoding and 0.75 s of rasterizing on lavapipe); at half size
    // each costs a quarter, and a half-size pixel (the mean of 2 x 2) is what
    // a 4 x 4 texel block at texel scale 1 covers anyway. Tolerances are in
    // the reduced photo's pixels (the visibility window and the silhouette
    // guard reach twice as far, so the evidence is the more conservative).
    int evidence_reduce = 0;
    // Measure exposure again on the evidence (exposureFromEvidence) and hand
    // the correction to the samples. Off with the exposure stage (no colour
    // change asked for).
    bool correct_exposure = true;
    // Check the device's evidence (evidence_cpu.h) and consensus
    // (resolveConsistencyCpu) against their CPU references on every page, and
    // fail with the first block that differs: for tests and for a driver one
    // does not trust yet.
    bool cpu_check = false;
};

// The consistency blocks of one atlas page (kConsistencyBlockSide texels a
// side, row-major): per block its representative (until resolved: the
// verdicts carry it on), (face + 1) << 4 | the
// texel's position in the block (y * 4 + x), or 0 for a block without an
// owned texel. The representative is the owned texel nearest the block's
// centre (first in a fixed order), so a face's blocks are sampled inside it.
struct ConsistencyBlocks {
    uint32_t blocks_x = 0, blocks_y = 0;
    std::vector<uint32_t> reps;
};
// Throws vktex::Error when a face index does not fit 28 bits.
ConsistencyBlocks consistencyBlocks(const uint32_t* owner, int width, int height);

// ln((c + 5) / 5) * kLogScale, rounded, for c = 0 .. 255 (texel_consistency_shared.h).
const std::vector<uint32_t>& consistencyLogTable();
// The base tolerance in the shaders' log units.
int consensusBase(double base_tolerance);
// Throws vktex::Error naming the option out of range (the one check of these
// options: the job and the sampler both call it).
void checkTexelConsistencyOptions(const TexelConsistencyOptions& options);

// Per block, (representative, verdict word) as texel_consensus.comp leaves it
// (texel_consistency_shared.h: verdictRejected, verdictStatus, verdictSamples).
using BlockVerdicts = std::vector<glm::uvec2>;

// The checked candidates of every face (the photos the test compares, best
// first; slot s of a block is candidate s of its representative face) and
// each face's chart: what the consensus steps need besides the evidence.
struct ConsistencyFaces {
    const TexelCandidates* checked = nullptr;
    const std::vector<uint32_t>* chart_of_face = nullptr;
};

// Exposure, measured again on the evidence: per photo and channel the median,
// over the blocks where three or more photos agree (kBlockAgree or
// kBlockConsensus, the photo not rejected), of its log colour minus the mean
// of the other agreeing photos', as a gain that removes it (exp(-median),
// within [0.5, 2]); vec3(1) for a photo with fewer than kMinExposureBlocks
// such blocks. The per-face exposure gains (selection/exposure_gains.h) come
// from faces' mean colours, which a foreign object over part of a big face
// biases (a magenta box over a fifth of a wall shifts its photo's gain by
// 13 %); the evidence leaves the object's blocks out. Histograms of
// log-unit bins over every page (large pages subsampled, below): the result
// does not depend on the order.
inline constexpr uint64_t kMinExposureBlocks = 64;
// Pages of at least kExposureSubsampleFrom blocks are measured on every
// kExposureBlockStride-th block (raster order): a median needs far fewer than
// the 1.1 M blocks of the 175k-face Sceaux atlas (a quarter of them leaves tens
// of thousands per photo), and each block costs a histogram update per photo
// and channel.
inline constexpr size_t kExposureSubsampleFrom = 262144;
inline constexpr size_t kExposureBlockStride = 4;
std::vector<glm::vec3> exposureFromEvidence(const std::vector<std::span<const uint32_t>>& slots,
                                            const std::vector<std::span<const glm::uvec2>>& verdicts,
                                            const ConsistencyFaces& faces, size_t photo_count);

// CPU reference of the consensus steps for one page: `slots` holds
// kConsistencySlots words per block (as the evidence pass wrote them).
BlockVerdicts resolveConsistencyCpu(std::span<const uint32_t> slots, const ConsistencyBlocks& blocks,
                                    const ConsistencyFaces& faces, int base);

// Runs the consensus on the device, page by page.
class GpuTexelConsistency {
public:
    // `faces` must outlive the object. Uploads the block layouts; allocates
    // the evidence slots (zero: no sample).
    GpuTexelConsistency(vk::Context& context, std::vector<ConsistencyBlocks> pages, const ConsistencyFaces& faces,
                        const TexelConsistencyOptions& options, size_t photo_count);
    ~GpuTexelConsistency();
    GpuTexelConsistency(const GpuTexelConsistency&) = delete;
    GpuTexelConsistency& operator=(const GpuTexelConsistency&) = delete;

    const ConsistencyBlocks& blocks(size_t page) const;
    // The evidence pass's bindings (kTexelBindingSlots, kTexelBindingReps).
    const vk::Buffer& slots(size_t page) const;
    const vk::BufferView& repTexels(size_t page) const;

    // Steps 2-4 on the device; afterwards the slots are gone and verdicts()
    // holds each page's result, also on the device (verdictTexels, R32G32_UINT).
    // With options.cpu_check, the CPU reference runs on the same evidence and
    // a difference is a vktex::Error naming the page, block and both verdicts.
    void resolve(vk::GpuTimer* timer = nullptr);
    // Blocks the CPU reference checked (0 without options.cpu_check).
    uint64_t cpuCheckedBlocks() const;
    // Per photo index (photo_count entries), the exposure correction the
    // evidence measured (exposureFromEvidence), from resolve(); 1 where not
    // measured.
    const std::vector<glm::vec3>& exposureCorrections() const;
    bool resolved() const;
    // (The device's buffer, host-visible: one copy.)
    std::span<const glm::uvec2> verdicts(size_t page) const;
    const vk::BufferView& verdictTexels(size_t page) const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

// The evidence pass compared with its CPU reference (cpu_check): samples
// compared, equal to the bit, and whose presence differed (float rounding at
// a pixel boundary; colours and tolerances may differ by one step).
struct EvidenceCheck {
    uint64_t samples = 0, exact = 0, presence_differs = 0;
};

// What the test did, for the report. Texel counts are of owned texels.
struct TexelConsistencyReport {
    bool run = false;
    uint64_t owned_texels = 0;
    uint64_t checked_texels = 0;     // in blocks with two or more photos' evidence
    uint64_t unverified_texels = 0;  // in blocks one photo only sees (kept as they are)
    uint64_t disagreement_texels = 0;  // in blocks whose photos disagreed (rejections, pairs, splits)
    uint64_t undecided_texels = 0;   // of those, in blocks left alone (no majority, or a pair without neighbours)
    uint64_t changed_texels = 0;     // whose photo changed because a better-ranked one was rejected there
    uint64_t rejected_fallback_texels = 0;  // that only a rejected photo sees: kept from it
    // Per photo index: texels that photo lost to the test (it ranked better
    // than the texel's final photo and was rejected there; a texel two
    // photos lost counts for both).
    std::vector<uint64_t> changed_per_photo;
    uint64_t blocks = 0, blocks_with_rejections = 0;
    uint64_t cpu_checked_blocks = 0;  // TexelConsistencyOptions::cpu_check
    EvidenceCheck evidence_check;
    // Per photo index, the exposure correction measured on the evidence
    // (exposureFromEvidence), applied on top of the per-face gains.
    std::vector<glm::vec3> exposure_corrections;
    size_t extended_faces = 0;        // faces that sample from all their checked photos
};

// Counts a page's texels into `report` from its owner map, its final texels
// (alpha codes, texturing/atlas_fill.h: the rank of a texel's sampling
// candidates in `sampled`) and its verdicts.
void countConsistency(const std::vector<uint32_t>& owner, int width, const std::vector<uint32_t>& texels,
                      const ConsistencyBlocks& blocks, std::span<const glm::uvec2> verdicts, const ConsistencyFaces& faces,
                      const TexelCandidates& sampled, TexelConsistencyReport& report);

// Per face, 1 where a texel it owns lies in a block that rejects a photo
// (the faces whose sampling candidates must include the other photos).
std::vector<uint8_t> facesWithRejections(const uint32_t* owner, int width, int height, const ConsistencyBlocks& blocks,
                                         std::span<const glm::uvec2> verdicts, size_t face_count);

}  // namespace vktex
