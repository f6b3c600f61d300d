#include "visibility/visibility_pass.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <future>
#include <memory>
#include <optional>
#include <set>

#include "core/error.h"
#include "core/huge_pages.h"
#include "core/log.h"
#include "scene/photo.h"
#include "scene/photo_stream.h"
#include "visibility/cpu_raster.h"
#include "visibility/face_stats_cpu.h"
#include "visibility/gpu_raster.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace vktex {
namespace {

using Clock = std::chrono::steady_clock;

constexpr uint32_t kTimerScopesPerPhoto = 512;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// All photos' statistics sorted by (face, photo): a merge by face over lists
// that are each in face order and come in increasing photo order. The output
// is reserved at once but its pages are only touched as entries land, in face
// order, and each input's consumed pages go back to the system as the merge
// passes them, so the peak is about one copy of the statistics, not two (at
// 1.6M entries for sceaux 175k, 78 MB each).
std::vector<FaceViewStats> mergeByFace(std::vector<std::vector<FaceViewStats>>& per_photo, size_t face_count) {
    constexpr size_t kReleaseEvery = size_t{1} << 16;  // entries consumed between page releases
    size_t total = 0;
    for (const auto& list : per_photo) total += list.size();
    std::vector<FaceViewStats> out;
    out.reserve(total);
    std::vector<size_t> cursor(per_photo.size(), 0), released(per_photo.size(), 0);
    for (size_t f = 0; f < face_count; ++f)
        for (size_t p = 0; p < per_photo.size(); ++p) {
            const std::vector<FaceViewStats>& list = per_photo[p];
            size_t& c = cursor[p];
            while (c < list.size() && list[c].face == f) out.push_back(list[c++]);
            if (c - released[p] >= kReleaseEvery) {
                releasePages(list.data() + released[p], list.data() + c);
                released[p] = c;
            }
        }
    for (size_t p = 0; p < per_photo.size(); ++p)
        if (cursor[p] != per_photo[p].size())
            throw Error(cat("visibility: internal error: the statistics of photo list ", p,
                            " are not in increasing face order below ", face_count));
    for (auto& list : per_photo) std::vector<FaceViewStats>().swap(list);
    return out;
}

}  // namespace

std::vector<size_t> selectScenePhotos(const Scene& scene, const std::vector<std::string>& names,
                                      const std::vector<std::string>& exclude) {
    std::set<std::string> excluded(exclude.begin(), exclude.end());
    for (const std::string& name : excluded) {
        bool known = false;
        for (const ColmapImage& image : scene.model.images) known = known || image.name == name;
        if (!known) throw Error(cat("photo ", name, " (to exclude) is not in the scene's model"));
    }
    std::vector<size_t> chosen;
    std::set<std::string> wanted(names.begin(), names.end());
    for (size_t i = 0; i < scene.photos.size(); ++i) {
        const std::string& name = scene.model.images[scene.photos[i].image_index].name;
        if (excluded.count(name)) {
            wanted.erase(name);
            continue;
        }
        if (names.empty()) {
            if (scene.photos[i].found) chosen.push_back(i);
            continue;
        }
        if (!wanted.erase(name)) continue;
        if (!scene.photos[i].found) throw Error(cat("photo ", name, " was asked for but is missing or unreadable"));
        chosen.push_back(i);
    }
    if (!wanted.empty()) throw Error(cat("photo ", *wanted.begin(), " is not in the scene's model"));
    return chosen;
}

VisibilityRun computeVisibility(vk::Context* context, const Mesh& mesh, const Scene& scene,
                                const VisibilityOptions& options, Progress& progress,
                                const std::function<void(const PhotoVisibility&)>& on_photo) {
    const auto t_start = Clock::now();
    const bool gpu = options.backend == VisibilityBackend::Gpu;
    if (gpu && !context) throw Error("GPU visibility needs a Vulkan context");
    const std::vector<size_t> photos = selectScenePhotos(scene, options.photos, options.exclude_photos);
    const RasterMesh raster_mesh = makeRasterMesh(mesh);

    std::vector<PhotoToDecode> to_decode;
    for (size_t index : photos) to_decode.push_back({scene.photos[index].path, scene.photos[index].mask_path});
    // The first photo decodes while the GPU objects below are made (their
    // shaders compile then). On a CPU device the decode worker also computes
    // each photo's gradient image (GpuFaceStats::prefersHostGradient).
    PhotoPrepare prepare;
    if (gpu && options.gmi && GpuFaceStats::prefersHostGradient(*context))
        prepare = [](DecodedPhoto& d) { photoGradientCpu(d.photo, d.gradient); };
    PhotoStream stream(std::move(to_decode), options.prefetch_photos, std::move(prepare));

    std::unique_ptr<GpuRasterizer> rasterizer;
    std::unique_ptr<GpuFaceStats> face_stats;
    std::unique_ptr<vk::GpuTimer> timer;
    if (gpu) {
        rasterizer = std::make_unique<GpuRasterizer>(*context, raster_mesh);
        face_stats = std::make_unique<GpuFaceStats>(*context, raster_mesh.faceCount(), options.gmi);
        // Each band opens about ten scopes (raster passes, statistics, reruns on
        // overflow); room for photos split into dozens of bands.
        timer = std::make_unique<vk::GpuTimer>(*context, kTimerScopesPerPhoto);
    }

    VisibilityRun run;
    // Each photo's statistics (in face order), merged by face at the end.
    std::vector<std::vector<FaceViewStats>> per_photo(photos.size());
    // GPU backend: photo n's sums are compacted on a worker while the device
    // works on photo n + 1 (two sum buffers in turn); the photo is handed on
    // (on_photo, per_photo) once that is done, so in photo order as before.
    struct Pending {
        PhotoVisibility result;
        size_t n = 0;
        std::future<std::vector<FaceViewStats>> stats;
    };
    std::array<FaceStatsSums, 2> sums;  // before `pending`: a running compaction reads them until it is joined
    std::optional<Pending> pending;
    auto handOn = [&](PhotoVisibility& result, size_t n) {
        run.decode_ms += result.decode_ms;
        run.raster_ms += result.raster_ms;
        run.stats_ms += result.stats_ms;
        ++run.photos_processed;
        if (on_photo) on_photo(result);
        per_photo[n] = std::move(result.stats);
    };
    auto finishPending = [&] {
        if (!pending) return;
        const auto t0 = Clock::now();
        pending->result.stats = pending->stats.get();
        pending->result.stats_ms += msSince(t0);  // the part not hidden behind the device
        handOn(pending->result, pending->n);
        pending.reset();
    };
    for (size_t n = 0; n < photos.size(); ++n) {
        const ScenePhoto& scene_photo = scene.photos[photos[n]];
        const ColmapImage& image = scene.model.images[scene_photo.image_index];
        const Camera& camera = scene.model.cameraOf(image);
        progress.update("visibility", n, photos.size(), image.name);

        PhotoVisibility result;
        result.photo = photos[n];
        DecodedPhoto decoded = stream.next();
        const Photo& photo = decoded.photo;
        result.decode_ms = decoded.decode_ms;
        result.masked_pixels = decoded.masked_pixels;
        auto t0 = Clock::now();

        const RasterView view = makeRasterView(raster_mesh, mesh, camera, image.pose, options.raster);
        result.frame = view.frame;
        const auto photo_index = static_cast<uint32_t>(photos[n]);
        if (gpu) {
            timer->clear();
            t0 = Clock::now();
            face_stats->beginPhoto(photo, camera, timer.get(), decoded.gradient);
            // The device holds the pixels now: the next photo decodes into
            // these buffers while the GPU works on this one.
            stream.recycle(std::move(decoded));
            double raster_ms = 0;
            if (options.keep_buffers) {
                result.buffer.width = view.frame.width;
                result.buffer.height = view.frame.height;
                result.buffer.keys.assign(static_cast<size_t>(view.frame.width) * view.frame.height,
                                          VisibilityBuffer::kEmptyKey);
            }
            for (const RasterBand& band : rasterizer->bands(view.frame)) {
                const auto tb = Clock::now();
                rasterizer->rasterizeBand(view, band, timer.get());
                raster_ms += msSince(tb);
                if (options.keep_buffers) rasterizer->downloadKeys(band, result.buffer);
                face_stats->accumulateBand(*rasterizer, view, band, timer.get());
            }
            result.raster_ms = raster_ms;
            result.faces = rasterizer->downloadFaceRaster();
            FaceStatsSums& photo_sums = sums[n % 2];  // the other one may still be compacted
            face_stats->finishPhotoSums(photo_sums);
            result.stats_ms = msSince(t0) - raster_ms;
            result.gpu_ms = timer->millis();
            finishPending();  // photo n - 1, whose compaction ran beside this photo's device work
            pending.emplace();
            pending->n = n;
            pending->result = std::move(result);
            pending->stats = std::async(std::launch::async, [&photo_sums, &faces = pending->result.faces,
                                                             photo_index] {
                return compactFaceStats(photo_sums, faces, photo_index);
            });
        } else {
            t0 = Clock::now();
            result.buffer = rasterizeCpu(raster_mesh, view, &result.faces);
            result.raster_ms = msSince(t0);
            t0 = Clock::now();
            result.stats = faceStatsCpu(raster_mesh, view, result.buffer, result.faces, photo, camera, photo_index);
            if (!options.gmi)
                for (FaceViewStats& s : result.stats) s.gmi = 0;  // as the GPU backend leaves it
            result.stats_ms = msSince(t0);
            if (!options.keep_buffers) result.buffer = {};
            stream.recycle(std::move(decoded));
            handOn(result, n);
        }
    }
    finishPending();
    run.decode_wait_ms = stream.waitMs();
    progress.update("visibility", photos.size(), photos.size(), "");
    progress.finish("visibility");
    run.stats = mergeByFace(per_photo, mesh.faces.size());
    run.total_ms = msSince(t_start);
    return run;
}

}  // namespace vktex
