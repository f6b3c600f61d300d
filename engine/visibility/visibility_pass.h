// The visibility stage of the pipeline, photo after photo: decode the photo,
// rasterize its visibility buffer (GPU, or the CPU reference), gather per-face
// statistics, hand the result to the caller, drop the photo. Photos are
// streamed: at most one is held decoded at a time.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/progress.h"
#include "scene/mesh.h"
#include "scene/scene.h"
#include "visibility/face_stats.h"
#include "visibility/raster_input.h"
#include "visibility/visibility_buffer.h"

namespace vktex {

namespace vk {
class Context;
}

enum class VisibilityBackend { Gpu, Cpu };

struct VisibilityOptions {
    VisibilityBackend backend = VisibilityBackend::Gpu;
    RasterOptions raster;
    // Photo names to process (empty: all found photos). Unknown names are an Error.
    std::vector<std::string> photos;
    // Photo names to leave out (e.g. to judge texturing against them later).
    // Unknown names are an Error.
    std::vector<std::string> exclude_photos;
    // Decode the next photo on a worker thread while the device works on the
    // current one (scene/photo_stream.h). Same results either way.
    bool prefetch_photos = true;
    // Keep each photo's whole buffer on the host for the callback (visibility images).
    bool keep_buffers = false;
    // Gather the gradient integral (FaceViewStats::gmi; 0 when off). Off, no
    // photo's gradient image is made: for jobs whose view selection does not
    // use it (vktex texture with the area data term).
    bool gmi = true;
};

// One photo's result, valid during the callback.
struct PhotoVisibility {
    size_t photo = 0;  // index into Scene::photos
    IdealFrame frame;
    VisibilityBuffer buffer;          // empty unless keep_buffers
    std::vector<FaceRaster> faces;    // per face
    std::vector<FaceViewStats> stats; // faces seen, in face order
    double decode_ms = 0, raster_ms = 0, stats_ms = 0;  // wall times (decode: on the worker, overlapped)
    size_t masked_pixels = 0;                            // photo pixels its mask excluded
    std::vector<std::pair<std::string, double>> gpu_ms;  // GPU timestamp scopes (GPU backend)
};

struct VisibilityRun {
    std::vector<FaceViewStats> stats;  // every photo, sorted by (face, photo)
    size_t photos_processed = 0;
    double decode_ms = 0, raster_ms = 0, stats_ms = 0, total_ms = 0;
    double decode_wait_ms = 0;  // time spent waiting for a decode (the part not overlapped)
};

// The scene photos (indices into Scene::photos) a run processes: the named
// ones (or all found), minus the excluded. Throws vktex::Error for an unknown
// or missing photo.
std::vector<size_t> selectScenePhotos(const Scene& scene, const std::vector<std::string>& names,
                                      const std::vector<std::string>& exclude);

// `context` may be null for the CPU backend. Throws vktex::Error on bad input.
VisibilityRun computeVisibility(vk::Context* context, const Mesh& mesh, const Scene& scene,
                                const VisibilityOptions& options, Progress& progress,
                                const std::function<void(const PhotoVisibility&)>& on_photo = {});

}  // namespace vktex
