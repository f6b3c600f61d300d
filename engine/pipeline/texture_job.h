// The texturing job, stage after stage (the data flow of the whole tool):
//   scene I/O -> visibility + statistics (pass 1 over the photos) -> view
//   selection -> charts -> atlas packing and atlas raster -> texel sampling
//   (pass 2 over the photos: visibility buffer again, then every texel from
//   the best photo that sees it) -> colour adjustment (seam levelling, opt-in)
//   -> hole fill and gutters -> output file.
// Photos are streamed in both passes (at most two decoded at a time: the
// current one and the next, decoded ahead on a worker thread).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "colour/photo_switch_feather.h"
#include "colour/seam_levelling.h"
#include "core/progress.h"
#include "output/gltf_writer.h"
#include "scene/scene.h"
#include "selection/view_selection.h"
#include "texturing/atlas_fill.h"
#include "texturing/texel_consistency.h"
#include "visibility/method_threshold.h"
#include "visibility/visibility_method.h"

namespace vktex {

namespace vk {
class Context;
}

struct TextureJobOptions {
    SceneOptions scene;
    std::filesystem::path mesh;
    std::filesystem::path output;  // .glb or .obj (by extension)
    int max_atlas = 8192;          // max atlas page side, texels
    double texel_scale = 1.0;      // texels per ideal-plane pixel of the chosen photo
    int gutter = 2;                // texels sampled beyond each chart's border
    DataTerm data_term = DataTerm::Area;
    // Which visibility method decides what each photo sees (visibility_method.h)
    // and, with it, how views are chosen (selection/method_selection.h).
    // Per-face methods (vertex, threshold) are trusted by the sampler: no
    // per-texel depth test and no fallback photos, as in the original tools.
    VisibilityMethod visibility = VisibilityMethod::ZBuffer;
    ThresholdParameters threshold;
    // Texel transfer: affine between the corners' projections (the vertex
    // method's original), or rectified per texel through the full camera
    // model. Unset: affine for vertex, rectified for every other method.
    std::optional<bool> affine_transfer;
    // Depth test tolerance of texel sampling, in pixel footprints (zbuffer, raycast).
    double depth_tolerance_px = 2.0;
    // Quality stages (issue 6); each needs what the method measures:
    //  - photo consistency (selection/photo_consistency.h): a photo whose
    //    colour of a face disagrees with the other photos' consensus (a
    //    foreign occluder: a pole, a tree, a person) is dropped for that face
    //    before selection (zbuffer only: the others measure no colour);
    //  - exposure (selection/exposure_gains.h): per-photo per-channel gains
    //    from faces seen by several photos, applied when sampling (zbuffer only);
    //  - MRF view selection (selection/mrf_selection.h): neighbours prefer the
    //    same photo (zbuffer and raycast; the per-face methods keep their own rule);
    //  - seam levelling (colour/seam_levelling.h): per-vertex colour offsets
    //    that make both sides of every seam agree, then a local blend along
    //    seams (every method: it works on the sampled atlas). OFF by default:
    //    measured 2026-12-14 it costs 3.5 dB on stone (39.26 -> 35.75) and,
    //    before creases were excluded, 8.6 dB on facade: on photos without
    //    colour offsets what it measures across seams is texel-scale content,
    //    and it paints that into the charts. Opt in with --seam-levelling.
    bool photo_consistency = true;
    // The per-texel consistency test (texturing/texel_consistency.h): photo
    // consistency per block of 4 x 4 atlas texels, so a foreign object over
    // part of a large face is not painted onto it. Runs where
    // photo_consistency does (off with it: --no-consistency turns both off).
    bool texel_consistency = true;
    TexelConsistencyOptions texel_consistency_options;
    // Where the per-texel test changes the photo inside a chart, each side
    // takes half the local colour offset, fading over this many texels
    // (colour/photo_switch_feather.h); 0: off. (The sampler's own fallbacks,
    // where the mesh hides a texel from its chart photo, are left as they
    // were.)
    int feather_band = 8;
    bool exposure = true;
    bool mrf = true;
    bool seam_levelling = false;
    // The silhouette guard of texel sampling (texturing/texel_sampler.h):
    // samples with background within this many pixels are taken from
    // another photo where one sees the point away from its silhouette.
    // Negative: off.
    int silhouette_px = 2;
    // Blend mode (texturing/texel_sampler.h): each texel the weighted mean of
    // every candidate photo that strictly sees it, instead of a mosaic.
    bool blend = false;
    // Photo sampling filter: Catmull-Rom over 4 x 4 photo texels instead of
    // bilinear. Measured 2026-12-14 with the scorer: stone 39.26 -> 40.39 dB,
    // facade 33.01 -> 33.77 dB; sceaux rephotography (175k faces) 00003
    // 18.45 -> 18.42 dB, 00008 19.04 -> 19.02 dB (real photos carry their
    // noise into a sharper texture).
    bool bicubic = true;
    bool seam_blend = true;
    // Seam cost in units of the per-face normalised data cost. Measured
    // 2026-12-14 against no MRF: stone (dense, ideal photos; fast
    // rephotography proxy) 0.1 -0.17 dB, 0.03 -0.07 dB, 0.01 +0.03 dB;
    // facade +-0.02 dB; the finely meshed wall of tests/test_pipeline_quality
    // 0.01 -0.14 dB with 26 charts instead of 43, 0.03 +0.21 dB with 14.
    // 0.03 is the compromise; real photos (exposure, misregistration) should
    // favour more smoothing: --smoothness.
    double mrf_smoothness = 0.03;
    AtlasFormat atlas_format = AtlasFormat::Png;
    std::vector<std::string> exclude_photos;
    bool cull_back_faces = false;
    bool prefetch_photos = true;
    // Tiles per texel work list (TexelSamplerOptions::work_chunk_tiles); any
    // value gives the same atlas.
    uint32_t texel_work_chunk_tiles = 16384;
};

struct StageTiming {
    std::string name;
    double wall_ms = 0;
    double gpu_ms = 0;  // sum of GPU timestamp scopes of the stage (0 where it does no GPU work)
    // Ran on a worker beside other stages (exposure beside the ones after
    // it, adjacency beside visibility): its wall time overlaps theirs and is
    // not part of the job's sequential sum.
    bool overlapped = false;
};

struct PhotoUse {
    std::string name;
    size_t faces_chosen = 0;    // faces whose chart photo it is
    uint64_t sample_tiles = 0;  // 8x8 texel tiles it was sampled into (chosen + fallback)
    bool used = false;          // processed in the sampling pass
};

// What the quality stages did (zeros where a stage was off or not applicable).
struct QualityReport {
    bool consistency_run = false, exposure_run = false, mrf_run = false;
    size_t rejected_pairs = 0, faces_with_rejections = 0;
    std::vector<uint32_t> rejected_per_photo;
    std::vector<glm::vec3> gains;  // per photo index
    double exposure_rms_before = 0, exposure_rms_after = 0;
    double energy_before = 0, energy_after = 0;
    size_t seams_before = 0, seams_after = 0, regions_before = 0, regions_after = 0, mrf_faces_changed = 0;
    double seam_length = 0;  // total length of the chart seams, mesh units (after charting)
    bool seam_levelling_run = false;
    SeamLevellingReport seam_levelling;
    TexelConsistencyReport texel_consistency;
    bool feather_run = false;
    PhotoFeatherReport feather;
};

struct TextureJobReport {
    std::filesystem::path output;
    size_t faces = 0, vertices_in = 0, vertices_out = 0;
    size_t mesh_degenerate_dropped = 0, mesh_bad_index_dropped = 0;
    size_t photos_total = 0, photos_found = 0, photos_excluded = 0;
    // Faces: textured = every owned texel from a photo; partial = some texels
    // were filled from neighbours (no photo saw them); untextured = no photo
    // sees the face at all (flat colour diffused from neighbours, flagged).
    size_t faces_textured = 0, faces_partial = 0, faces_untextured = 0;
    size_t faces_without_texel = 0;  // charted faces smaller than a texel that own none (coloured by their neighbours)
    size_t charts = 0, overlap_splits = 0, recharted_faces = 0, downscaled_charts = 0;
    size_t non_manifold_edges = 0, open_edges = 0;
    std::vector<std::pair<int, int>> pages;  // width, height
    double atlas_fill_ratio = 0;
    AtlasFillReport fill;
    std::vector<PhotoUse> photos;
    QualityReport quality;
    std::vector<StageTiming> stages;
    double total_ms = 0;
    double peak_memory_mb = 0;  // peak resident set of the process (getrusage)
    std::string device;
    std::string visibility_method;  // visibilityMethodName
    bool affine_transfer = false;
    bool blend = false;
    std::vector<std::string> warnings;
};

// Throws vktex::Error on bad input (with file and element), and on failure;
// the output is then not written (any older file stays intact).
TextureJobReport runTextureJob(vk::Context& context, const TextureJobOptions& options, Progress& progress);

}  // namespace vktex
