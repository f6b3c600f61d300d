// Texel sampling on the GPU: every owned atlas texel gets its colour from the
// best photo that really sees its 3D point (shaders/texel_sample_shared.h has
// the exact rules). Photos are streamed: for each photo the caller rasterizes
// its visibility buffer band by band (GpuRasterizer) and hands each band here;
// the atlas pages stay on the device until download.
//
// Work per photo is limited to the 8 x 8 texel tiles holding a texel of a face
// that has the photo among its candidates, found once from the owner maps.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "atlas/atlas_raster.h"
#include "scene/camera.h"
#include "scene/mesh.h"
#include "scene/photo.h"
#include "texturing/texel_candidates.h"
#include "texturing/texel_consistency.h"
#include "visibility/gpu_raster.h"
#include "visibility/raster_input.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace vktex {

struct TexelSamplerOptions {
    // Test each texel's point against the photo's visibility buffer (and fall
    // back to the next candidate where it is hidden). Off for the per-face
    // visibility methods, which the sampler then trusts (kTexelFlagNoDepthTest).
    bool depth_test = true;
    // Affine texel transfer between the corners' projections instead of the
    // rectified per-texel projection (kTexelFlagAffine): the `vertex`
    // method's original behaviour, kept to measure it.
    bool affine = false;
    // Depth test tolerance in pixel footprints of the ideal frame (a
    // footprint at depth z is z / f): a point counts as seen when it lies at
    // most this far behind the nearest surface in the buffer.
    double depth_tolerance_px = 2.0;
    // The silhouette guard (shaders/texel_sample_shared.h step 3): a sample
    // with background within this many ideal pixels beyond its 4 x 4 window
    // is only lenient, so another photo that sees the point away from its
    // silhouette wins. Negative: off (background pixels do not matter).
    int silhouette_px = 2;
    // Blend mode (kTexelFlagBlend): every texel is the weighted mean of the
    // strict samples of all its candidate photos (viewing angle, resolution,
    // distance to the photo border) instead of the best photo's; texels
    // without one keep the best sample. Needs 16 more bytes per texel (a
    // page may then hold a quarter of the texels: kBlendBytesPerTexel).
    // Not with affine transfer.
    bool blend = false;
    // Tiles whose texels one compact pass lists before they are sampled
    // (texel_sample_shared.h, step 1): the work list holds 64 entries a tile.
    // Any value gives the same atlas; tests lower it to exercise the chunks.
    // 16384 tiles: a 4 MB list.
    uint32_t work_chunk_tiles = 16384;
    // Bicubic (Catmull-Rom) photo sampling instead of bilinear (kTexelFlagBicubic).
    bool bicubic = false;
    // Per photo index, the exposure gain applied to its samples (colour
    // adjustment, selection/exposure_gains.h); photos beyond the list get 1.
    std::vector<glm::vec3> photo_gains;
    // The per-texel consistency test (texturing/texel_consistency.h). When
    // enabled, every photo is first streamed through gatherConsistency, then
    // resolveConsistency decides, then the photos are sampled. It compares
    // the photos of checked_candidates (per face every photo that sees it,
    // best first, the chart photo first: the sampling candidates keep only
    // the chart photo for a face it sees whole); a face with a texel where a
    // photo was rejected then samples from all of them. chart_of_face (one
    // chart per face, ChartSet::chart_of_face) keeps the test's neighbourhood
    // steps inside a chart. Not with depth_test off or affine transfer.
    TexelConsistencyOptions consistency;
    TexelCandidates checked_candidates;
    // Per photo index, the gain the test's evidence is compared at (empty:
    // photo_gains). Without the exposure stage the photos are compared at
    // the per-face test's measured exposure, so photos that only differ in
    // exposure still agree, but sampled as they are.
    std::vector<glm::vec3> evidence_gains;
    std::vector<uint32_t> chart_of_face;
};

inline constexpr int kMaxSilhouettePx = 16;
// Bytes per atlas texel one storage buffer must hold: the packed texel, or in
// blend mode its accumulator (4 x uint32).
inline constexpr int kTexelBytes = 4;
inline constexpr int kBlendBytesPerTexel = 16;

class GpuTexelSampler {
public:
    // Uploads the owner maps and the per-face texel -> 3D maps (computed here
    // in double from `mesh` relative to raster_mesh.origin and the face
    // corners of `raster`). Takes the owner maps: each page's `owner` is
    // empty afterwards, until takeOwner gives it back (the largest arrays of
    // a job, 4 bytes per texel, are then never held twice while sampling).
    // Throws vktex::Error if a page exceeds maxStorageBufferRange at 4 bytes
    // per texel, or sizes disagree.
    // Also throws vktex::Error for a negative or non-finite depth tolerance.
    // `candidates` is kept (pass an rvalue to hand it over without a copy).
    GpuTexelSampler(vk::Context& context, AtlasRaster& raster, const Mesh& mesh, const RasterMesh& raster_mesh,
                    TexelCandidates candidates, const TexelSamplerOptions& options = {});
    ~GpuTexelSampler();
    GpuTexelSampler(const GpuTexelSampler&) = delete;
    GpuTexelSampler& operator=(const GpuTexelSampler&) = delete;

    // Whether any texel may take a sample from this photo (else skip it: no
    // decode, no raster). With the consistency test on, before
    // resolveConsistency: whether the test needs its evidence.
    bool needsPhoto(uint32_t photo) const;
    // Whether the sampling pass may need the photo once the consistency test
    // is resolved (any face's checked or sampling candidate: a superset of
    // needsPhoto then); needsPhoto where the test is off or resolved.
    bool mayNeedPhoto(uint32_t photo) const;
    // Uploads the photo (8-bit RGBA; alpha 0 = masked) and its parameters.
    void beginPhoto(uint32_t photo, const Photo& image, const Camera& camera, const RasterView& view);
    // Samples the texels whose point projects into this band of the photo's
    // visibility buffer (the rasterizer's current keys). Blocks until done.
    // With the consistency test on, only after resolveConsistency.
    void sampleBand(const vk::Buffer& keys, const RasterBand& band, vk::GpuTimer* timer = nullptr);
    // The consistency test's first step for the photo begun last, one band at
    // a time (as sampleBand); then, once every photo has been gathered,
    // resolveConsistency runs the consensus and allocates the atlas texels.
    // vktex::Error when the test is off, or out of order.
    void gatherConsistency(const vk::Buffer& keys, const RasterBand& band, vk::GpuTimer* timer = nullptr);
    void resolveConsistency(vk::GpuTimer* timer = nullptr);
    // The test's state (nullptr when off): its blocks, evidence and verdicts.
    const GpuTexelConsistency* consistency() const;
    const ConsistencyFaces& consistencyFaces() const;
    // Packed RGBA8 texels with alpha codes (texturing/atlas_fill.h).
    std::vector<uint32_t> downloadPage(size_t page) const;
    // Hands back the page's owner map as uploaded and frees the sampler's
    // copy, so the caller can drop its own while sampling (the largest
    // arrays of a job: 4 bytes per texel) and take it back after. Sampling
    // afterwards is a vktex::Error.
    std::vector<uint32_t> takeOwner(size_t page);

    // Texel-tile work of a photo (for reports and benchmarks; as needsPhoto).
    uint64_t tilesOfPhoto(uint32_t photo) const;
    // Faces whose sampling candidates the consistency test extended to
    // their checked candidates (0 before resolveConsistency).
    size_t extendedFaces() const;
    // With consistency.cpu_check: the evidence compared with its CPU reference.
    EvidenceCheck evidenceCheck() const;
    // Per consistency block of a page (row-major), 1 where it or an
    // 8-neighbour rejects a photo: where the test switched photos. Empty
    // with the test off.
    std::vector<uint8_t> rejectionArea(size_t page) const;
    // The sampling candidates as they stand (extended by resolveConsistency).
    const TexelCandidates& samplingCandidates() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace vktex
