#include "pipeline/texture_job.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <type_traits>
#include <utility>

#include "atlas/atlas_raster.h"
#include "atlas/chart_packing.h"
#include "atlas/charts.h"
#include "atlas/mesh_adjacency.h"
#include "colour/seam_levelling.h"
#include "core/error.h"
#include "core/log.h"
#include "output/obj_writer.h"
#include "pipeline/textured_model_build.h"
#include "scene/mesh.h"
#include "scene/photo_stream.h"
#include "selection/exposure_gains.h"
#include "selection/method_selection.h"
#include "selection/mrf_selection.h"
#include "selection/photo_consistency.h"
#include "texturing/face_coverage.h"
#include "texturing/texel_sampler.h"
#include "visibility/gpu_raster.h"
#include "visibility/visibility_pass.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace vktex {
namespace {

using Clock = std::chrono::steady_clock;

// Rings of faces around a mesh border that keep their fallback photos for the
// silhouette guard (faces of a dense mesh are a pixel or two across).
constexpr int kSilhouetteRings = 2;

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// A result computed on a worker thread beside the job's own stages, with the
// worker's wall time (the entry of an overlapped stage).
template <class T>
struct Timed {
    T value;
    double wall_ms = 0;
};

template <class F>
std::future<Timed<std::invoke_result_t<F>>> onWorker(F work) {
    return std::async(std::launch::async, [work = std::move(work)]() mutable {
        const auto t0 = Clock::now();
        Timed<std::invoke_result_t<F>> out{work(), 0.0};
        out.wall_ms = msSince(t0);
        return out;
    });
}

// Current resident set, MB (for the per-stage debug lines).
double residentMb() {
    long pages = 0, resident = 0;
    if (FILE* f = std::fopen("/proc/self/statm", "r")) {
        if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
        std::fclose(f);
    }
    return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

// CPU time of the whole process so far (all threads, user + system), ms: over
// a stage's wall time it tells how many cores the stage kept busy (on a CPU
// Vulkan device the GPU work is among them).
double processCpuMs() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const auto ms = [](const timeval& t) { return double(t.tv_sec) * 1e3 + double(t.tv_usec) * 1e-3; };
    return ms(usage.ru_utime) + ms(usage.ru_stime);
}

double peakMemoryMb() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

// Time of one stage, wall clock, appended to the report when it ends.
class StageClock {
public:
    StageClock(TextureJobReport& report, std::string name) : m_report(report), m_name(std::move(name)) {}
    // GPU timestamp scopes of one photo, summed per scope name for the debug line.
    void addGpu(const std::vector<std::pair<std::string, double>>& scopes) {
        for (const auto& [name, ms] : scopes) {
            m_gpu_ms += ms;
            auto it = std::find_if(m_scopes.begin(), m_scopes.end(), [&](const auto& s) { return s.first == name; });
            if (it == m_scopes.end()) m_scopes.emplace_back(name, ms);
            else it->second += ms;
        }
    }
    void done() {
        m_report.stages.push_back({m_name, msSince(m_start), m_gpu_ms});
        std::string scopes;
        for (const auto& [name, ms] : m_scopes) scopes += cat(scopes.empty() ? "; GPU " : ", ", name, " ", ms, " ms");
        const double wall = m_report.stages.back().wall_ms, cpu = processCpuMs() - m_cpu_start;
        log::debug(cat("stage ", m_name, ": ", wall, " ms, cpu ", cpu, " ms (", wall > 0 ? cpu / wall : 0.0,
                       " cores), resident ", residentMb(), " MB, peak so far ", peakMemoryMb(), " MB", scopes));
    }

private:
    TextureJobReport& m_report;
    std::string m_name;
    Clock::time_point m_start = Clock::now();
    double m_cpu_start = processCpuMs();
    double m_gpu_ms = 0;
    std::vector<std::pair<std::string, double>> m_scopes;
};

// Largest square page side the device can sample into (bytes_per_texel in
// one storage buffer), rounded down to a multiple of kPageAlign.
int devicePageSide(const vk::Context& context, int max_atlas, int bytes_per_texel) {
    const double texels = static_cast<double>(context.limits().maxStorageBufferRange) / bytes_per_texel;
    int side = static_cast<int>(std::floor(std::sqrt(texels)));
    side -= side % kPageAlign;
    return std::min(max_atlas, side);
}

void checkOptions(const TextureJobOptions& o) {
    if (o.feather_band < 0 || o.feather_band > 64)
        throw Error(cat("--feather expects 0 .. 64 texels, got ", o.feather_band));
    if (o.max_atlas < 64 || o.max_atlas > 65536)
        throw Error(cat("--max-atlas expects a page side of 64 .. 65536 texels, got ", o.max_atlas));
    if (!(o.texel_scale > 0.0) || !(o.texel_scale <= 16.0))
        throw Error(cat("--texel-scale expects a value in (0, 16], got ", o.texel_scale));
    checkTexelConsistencyOptions(o.texel_consistency_options);
    const std::string ext = o.output.extension().string();
    if (ext != ".glb" && ext != ".obj")
        throw Error(cat("output ", o.output.string(), ": expected a .glb or .obj file name"));
}

// Per face: the chart photo first, then the other candidates in selection
// order (at most kMaxCandidateRank + 1 in all).
TexelCandidates texelCandidates(const ViewSelection& selection, const ChartSet& charts) {
    TexelCandidates out;
    const size_t faces = charts.chart_photo.size();
    out.offsets.reserve(faces + 1);
    out.offsets.push_back(0);
    for (size_t f = 0; f < faces; ++f) {
        const uint32_t first = charts.chart_photo[f];
        if (first != ViewSelection::kNoPhoto) {
            out.photos.push_back(first);
            for (uint32_t p : selection.candidates(f)) {
                if (out.photos.size() - out.offsets.back() >= kMaxTexelCandidates) break;
                if (p != first) out.photos.push_back(p);
            }
        }
        out.offsets.push_back(static_cast<uint32_t>(out.photos.size()));
    }
    return out;
}

// Per face, every photo that sees it (as view selection counts them: some
// visible pixel or a sub-pixel sample, a positive score), best first by the
// data term (ties: lower photo index), the chart photo first: the photos the
// per-texel consistency test compares (view selection keeps only the chosen
// photo for a face it sees whole).
TexelCandidates checkedCandidates(const std::vector<FaceViewStats>& stats, const ChartSet& charts, DataTerm term) {
    TexelCandidates out;
    const size_t faces = charts.chart_photo.size();
    out.offsets.reserve(faces + 1);
    out.offsets.push_back(0);
    std::vector<std::pair<double, uint32_t>> scored;
    size_t next = 0;
    for (size_t f = 0; f < faces; ++f) {
        scored.clear();
        for (; next < stats.size() && stats[next].face == f; ++next) {
            const FaceViewStats& s = stats[next];
            if (s.visible_pixels == 0 && !s.subpixel) continue;
            const double score = dataTerm(s, term);
            if (std::isfinite(score) && score > 0.0) scored.emplace_back(score, s.photo);
        }
        const uint32_t first = charts.chart_photo[f];
        if (first != ViewSelection::kNoPhoto) {
            std::sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) {
                return a.first > b.first || (a.first == b.first && a.second < b.second);
            });
            out.photos.push_back(first);
            for (const auto& [score, p] : scored) {
                if (out.photos.size() - out.offsets.back() >= kMaxTexelCandidates) break;
                if (p != first) out.photos.push_back(p);
            }
        }
        out.offsets.push_back(static_cast<uint32_t>(out.photos.size()));
    }
    return out;
}

}  // namespace

TextureJobReport runTextureJob(vk::Context& context, const TextureJobOptions& options, Progress& progress) {
    const auto t_start = Clock::now();
    checkOptions(options);
    TextureJobReport report;
    report.output = options.output;
    report.device = context.info().name;
    report.visibility_method = visibilityMethodName(options.visibility);
    report.affine_transfer = options.affine_transfer.value_or(options.visibility == VisibilityMethod::Vertex);
    if (options.blend && report.affine_transfer)
        throw Error("--blend needs the rectified texel transfer (not --transfer affine, nor --visibility vertex's default)");
    report.blend = options.blend;
    std::error_code ec;
    const std::filesystem::path out_dir = options.output.parent_path();
    if (!out_dir.empty() && !std::filesystem::is_directory(out_dir, ec))
        throw Error(cat("output folder ", out_dir.string(), " does not exist"));
    // A folder at the output's own name was found only after all the work,
    // when the finished file could not be renamed over it (issue 18, defect 8).
    if (std::filesystem::is_directory(options.output, ec))
        throw Error(cat("output ", options.output.string(), " is a folder; expected a file name"));

    // ---- Scene I/O.
    StageClock load_clock(report, "load");
    MeshLoadReport mesh_report;
    const Mesh mesh = loadMesh(options.mesh, &mesh_report);
    const Scene scene = loadScene(options.scene);
    report.faces = mesh.faces.size();
    report.vertices_in = mesh.positions.size();
    report.mesh_degenerate_dropped = mesh_report.degenerate_dropped;
    report.mesh_bad_index_dropped = mesh_report.bad_index_dropped;
    report.photos_total = scene.photos.size();
    report.photos_found = scene.photosFound();
    report.photos_excluded = options.exclude_photos.size();
    const std::vector<size_t> photo_list = selectScenePhotos(scene, {}, options.exclude_photos);
    if (photo_list.empty()) throw Error("no photo to texture from (all missing or excluded)");
    load_clock.done();

    // ---- Face adjacency (photo consistency's ring, the MRF, charts): it
    // needs only the mesh, so it is built on a worker beside the visibility
    // pass (whose device threads leave a core idle part of the time). Its
    // stage entry is its own wall time, marked as overlapping.
    std::future<Timed<FaceAdjacency>> adjacency_job = onWorker([&mesh] { return buildFaceAdjacency(mesh); });

    // ---- Pass 1: visibility and per-(face, photo) statistics.
    StageClock vis_clock(report, "visibility");
    VisibilityMethodOptions vis_options;
    vis_options.method = options.visibility;
    vis_options.common.raster.cull_back_faces = options.cull_back_faces;
    vis_options.common.exclude_photos = options.exclude_photos;
    vis_options.common.prefetch_photos = options.prefetch_photos;
    // The gradient integral only serves the GMI data term.
    vis_options.common.gmi = options.data_term == DataTerm::Gmi;
    vis_options.threshold = options.threshold;
    std::vector<FaceViewStats> vis_stats;
    if (options.visibility == VisibilityMethod::ZBuffer) {
        VisibilityRun vis = computeVisibility(&context, mesh, scene, vis_options.common, progress,
                                              [&](const PhotoVisibility& v) {
            vis_clock.addGpu(v.gpu_ms);
        });
        vis_stats = std::move(vis.stats);
    } else {
        vis_stats = runVisibilityMethod(&context, mesh, scene, vis_options, progress).stats;
    }
    vis_clock.done();

    Timed<FaceAdjacency> built = adjacency_job.get();
    const FaceAdjacency adjacency = std::move(built.value);
    report.stages.push_back(StageTiming{"adjacency", built.wall_ms, 0.0, true});
    log::debug(cat("stage adjacency: ", built.wall_ms, " ms on a worker, beside the visibility pass"));

    // ---- Photo consistency: foreign occluders out before selection.
    const bool measures_colour = options.visibility == VisibilityMethod::ZBuffer;
    QualityReport& quality = report.quality;
    // The per-face test's measured exposure of each photo (a gain: 1.3 = 30 %
    // brighter than the others): without the exposure stage the per-texel
    // test compares the photos at it.
    std::vector<glm::vec3> measured_exposure(scene.photos.size(), glm::vec3(1.0f));
    if (options.photo_consistency && measures_colour) {
        StageClock clock(report, "photo consistency");
        ConsistencyResult consistency = rejectInconsistentPhotos(vis_stats, scene.photos.size());
        spreadRejections(consistency, vis_stats, mesh.faces.size(), adjacency.offsets, adjacency.neighbours);
        quality.consistency_run = true;
        quality.rejected_pairs = consistency.rejected_pairs;
        quality.faces_with_rejections = consistency.faces_with_rejections;
        quality.rejected_per_photo = consistency.rejected_per_photo;
        measured_exposure = consistency.exposure;
        vis_stats = std::move(consistency.kept);
        clock.done();
    }
    // ---- Exposure: per-photo gains, applied when sampling. Solved on a
    // worker while view selection and charts run here (they only read the
    // statistics too); joined before the atlas. Its stage entry is its own
    // wall time, marked as overlapping the stages after it.
    quality.gains.assign(scene.photos.size(), glm::vec3(1.0f));
    std::future<Timed<ExposureGains>> exposure;
    const size_t exposure_stage = report.stages.size();
    if (options.exposure && measures_colour)
        exposure = onWorker([&vis_stats, photos = scene.photos.size()] { return solveExposureGains(vis_stats, photos); });
    auto joinExposure = [&] {
        if (!exposure.valid()) return;
        const Timed<ExposureGains> done = exposure.get();
        quality.exposure_run = true;
        quality.gains = done.value.gains;
        quality.exposure_rms_before = done.value.rms_before;
        quality.exposure_rms_after = done.value.rms_after;
        StageTiming timing{"exposure", done.wall_ms, 0.0, true};
        report.stages.insert(report.stages.begin() + std::ptrdiff_t(exposure_stage), timing);
        log::debug(cat("stage exposure: ", done.wall_ms, " ms on a worker, beside the stages after it"));
    };

    // ---- View selection.
    StageClock select_clock(report, "view selection");
    ViewSelectionOptions select_options;
    select_options.term = options.data_term;
    // The silhouette guard can only hand a texel to another photo if the
    // face has one: faces near the mesh's borders keep their fallbacks.
    if (options.silhouette_px >= 0)
        select_options.keep_fallbacks = facesNearOpenEdges(mesh, adjacency, kSilhouetteRings);
    ViewSelection selection =
        selectViewsForMethod(options.visibility, vis_stats, mesh.faces.size(), scene.photos.size(), select_options);
    if (options.mrf && !isPerFaceMethod(options.visibility)) {
        MrfOptions mrf_options;
        mrf_options.term = options.data_term;
        mrf_options.smoothness = options.mrf_smoothness;
        MrfReport mrf;
        selection = mrfSelectViews(vis_stats, selection, adjacency.offsets, adjacency.neighbours,
                                   scene.photos.size(), mrf_options, &mrf);
        quality.mrf_run = true;
        quality.energy_before = mrf.energy_before;
        quality.energy_after = mrf.energy_after;
        quality.seams_before = mrf.seams_before;
        quality.seams_after = mrf.seams_after;
        quality.regions_before = mrf.components_before;
        quality.regions_after = mrf.components_after;
        quality.mrf_faces_changed = mrf.faces_changed;
    }
    select_clock.done();

    // Each face's chosen view colour (the fill's fallback; its photo's gain
    // is applied once the exposure worker is done).
    std::vector<glm::vec3> colours(mesh.faces.size(), glm::vec3(0.0f));
    std::vector<uint8_t> known(mesh.faces.size(), 0);
    std::vector<uint32_t> colour_photo(mesh.faces.size(), ViewSelection::kNoPhoto);
    if (options.visibility == VisibilityMethod::ZBuffer)
        for (size_t f = 0; f < mesh.faces.size(); ++f) {
            const uint32_t s = selection.chosen_stats[f];
            if (s == ViewSelection::kNoPhoto) continue;
            colours[f] = vis_stats[s].mean_colour;
            colour_photo[f] = vis_stats[s].photo;
            known[f] = 1;
        }

    // ---- Charts and atlas.
    StageClock chart_clock(report, "charts");
    report.non_manifold_edges = adjacency.non_manifold_edges;
    report.open_edges = adjacency.open_edges;
    std::vector<ViewProjection> views(scene.photos.size());
    for (size_t i = 0; i < scene.photos.size(); ++i) {
        const ColmapImage& image = scene.model.images[scene.photos[i].image_index];
        views[i].pose = image.pose;
        if (scene.photos[i].found) views[i].frame = idealFrame(scene.model.cameraOf(image));
    }
    const ChartSet charts = buildCharts(mesh, adjacency, selection, views, ChartOptions{options.texel_scale});
    report.charts = charts.charts.size();
    quality.seam_length = seamLength(mesh, adjacency, charts.chart_of_face, ChartSet::kNoChart);
    report.overlap_splits = charts.overlap_splits;
    report.recharted_faces = charts.recharted_faces;
    report.faces_untextured = charts.unseen_faces;
    chart_clock.done();

    // The per-texel consistency test compares every photo that sees a face.
    const bool texel_consistency = options.photo_consistency && options.texel_consistency && measures_colour;
    TexelCandidates checked;
    if (texel_consistency) checked = checkedCandidates(vis_stats, charts, options.data_term);

    // The statistics go once exposure is done with them: they are the job's
    // largest array until the atlas.
    joinExposure();
    std::vector<FaceViewStats>().swap(vis_stats);
    for (size_t f = 0; f < mesh.faces.size(); ++f)
        if (colour_photo[f] != ViewSelection::kNoPhoto) colours[f] *= quality.gains[colour_photo[f]];
    std::vector<uint32_t>().swap(colour_photo);

    StageClock pack_clock(report, "atlas");
    PackOptions pack_options;
    pack_options.page_side =
        devicePageSide(context, options.max_atlas, options.blend ? kBlendBytesPerTexel : kTexelBytes);
    pack_options.gutter = options.gutter;
    pack_options.flat_blocks = charts.unseen_faces;
    const AtlasLayout layout = packCharts(charts, pack_options);
    report.downscaled_charts = layout.downscaled_charts;
    report.atlas_fill_ratio = layout.fill_ratio;
    if (layout.downscaled_charts > 0)
        report.warnings.push_back(cat(layout.downscaled_charts, " chart(s) larger than an atlas page (",
                                      pack_options.page_side, " texels) were scaled down to fit"));
    for (const glm::ivec2& size : layout.page_sizes) report.pages.emplace_back(size.x, size.y);
    AtlasRaster raster = rasterizeAtlas(charts, layout, options.gutter);
    report.faces_without_texel = raster.faces_without_texel;
    pack_clock.done();

    // ---- Pass 2: texel sampling, photo after photo. With the per-texel
    // consistency test the photos are streamed twice: first its evidence
    // (stage "texel consistency", the sampler's set-up included), then, once
    // the consensus has decided per block which photos are foreign-occluded,
    // the texels themselves.
    std::optional<StageClock> consistency_clock;
    std::optional<StageClock> sample_clock;
    if (texel_consistency) consistency_clock.emplace(report, "texel consistency");
    else sample_clock.emplace(report, "texel sampling");
    const RasterMesh raster_mesh = makeRasterMesh(mesh);
    TexelCandidates candidates = texelCandidates(selection, charts);
    // The selection (every face's scored candidates) is not needed again: it
    // goes before the largest arrays of the job are allocated.
    selection = ViewSelection();
    std::vector<std::vector<uint32_t>> page_texels;
    TexelCandidates sampled;  // the sampler's candidates as they stood (the texels' codes rank them)
    std::vector<FeatherArea> feather_areas;  // per page, where the per-texel test switched photos
    {
        TexelSamplerOptions sampler_options;
        sampler_options.depth_test = !isPerFaceMethod(options.visibility);
        sampler_options.affine = report.affine_transfer;
        sampler_options.depth_tolerance_px = options.depth_tolerance_px;
        sampler_options.photo_gains = quality.gains;
        sampler_options.silhouette_px = options.silhouette_px;
        sampler_options.blend = options.blend;
        sampler_options.bicubic = options.bicubic;
        sampler_options.work_chunk_tiles = options.texel_work_chunk_tiles;
        if (texel_consistency) {
            sampler_options.consistency = options.texel_consistency_options;
            sampler_options.consistency.enabled = true;
            sampler_options.consistency.correct_exposure = quality.exposure_run;
            if (!quality.exposure_run)
                for (const glm::vec3& e : measured_exposure) sampler_options.evidence_gains.push_back(1.0f / e);
            sampler_options.chart_of_face = charts.chart_of_face;
            sampler_options.checked_candidates = std::move(checked);
        }
        // The sampler takes the owner maps; they come back after sampling.
        GpuTexelSampler sampler(context, raster, mesh, raster_mesh, std::move(candidates), sampler_options);
        report.photos.resize(scene.photos.size());
        for (size_t i = 0; i < scene.photos.size(); ++i)
            report.photos[i].name = scene.model.images[scene.photos[i].image_index].name;
        for (uint32_t p : charts.chart_photo)
            if (p != ViewSelection::kNoPhoto) ++report.photos[p].faces_chosen;
        // The photos the sampler needs now (the consistency evidence first,
        // when on, then the samples). Photos that texture many faces first:
        // once a texel holds a strict sample from its chart photo, its
        // fallbacks skip it at once, so fallback work mostly lands on texels
        // that really need it. (Any order gives the same atlas.)
        std::vector<size_t> needed;
        std::vector<PhotoToDecode> to_decode;
        // The consistency evidence reads the photos at a reduced size (its
        // option, texturing/texel_consistency.h), the texels at full size.
        bool evidence_phase = texel_consistency;
        const auto reduceOf = [&](size_t index) {
            if (!evidence_phase) return 1;
            const int wanted = options.texel_consistency_options.evidence_reduce;
            if (wanted != 0) return wanted;
            const Camera& camera = scene.model.cameraOf(scene.model.images[scene.photos[index].image_index]);
            return int64_t(camera.width) * int64_t(camera.height) >= kEvidenceReduceMinPixels ? 2 : 1;
        };
        const auto listNeeded = [&](bool may) {
            needed.clear();
            to_decode.clear();
            for (size_t index : photo_list)
                if (may ? sampler.mayNeedPhoto(static_cast<uint32_t>(index))
                        : sampler.needsPhoto(static_cast<uint32_t>(index)))
                    needed.push_back(index);
            for (size_t i = 0; i < scene.photos.size(); ++i)
                report.photos[i].sample_tiles = sampler.tilesOfPhoto(static_cast<uint32_t>(i));
            std::stable_sort(needed.begin(), needed.end(), [&](size_t a, size_t b) {
                return report.photos[a].faces_chosen > report.photos[b].faces_chosen;
            });
            for (size_t index : needed)
                to_decode.push_back({scene.photos[index].path, scene.photos[index].mask_path, reduceOf(index)});
        };
        listNeeded(false);
        {  // the photos, their buffers and the rasterizer go before the pages come down
            // The first photo decodes while the rasterizer's shaders compile.
            std::optional<PhotoStream> stream;
            stream.emplace(std::move(to_decode), options.prefetch_photos);
            GpuRasterizer rasterizer(context, raster_mesh);
            vk::GpuTimer timer(context, 512);
            RasterOptions raster_options;
            raster_options.cull_back_faces = options.cull_back_faces;
            // One pass over the photos: each rasterized, then handed band by
            // band to `use` (the consistency evidence, or the texel samples).
            const auto streamPhotos = [&](const char* what, StageClock& clock, auto use) {
                for (size_t n = 0; n < needed.size(); ++n) {
                    if (!sampler.needsPhoto(static_cast<uint32_t>(needed[n]))) {  // listed before it was known
                        stream->recycle(stream->next());
                        continue;
                    }
                    const ScenePhoto& scene_photo = scene.photos[needed[n]];
                    const ColmapImage& image = scene.model.images[scene_photo.image_index];
                    const Camera& full_camera = scene.model.cameraOf(image);
                    const int reduce = reduceOf(needed[n]);
                    const Camera camera = reduce == 1 ? full_camera : full_camera.scaled(1.0 / reduce);
                    progress.update(what, n, needed.size(), image.name);
                    DecodedPhoto decoded = stream->next();
                    const RasterView view = makeRasterView(raster_mesh, mesh, camera, image.pose, raster_options);
                    timer.clear();
                    sampler.beginPhoto(static_cast<uint32_t>(needed[n]), decoded.photo, camera, view);
                    // Copied to the device: the next photo decodes into these
                    // buffers while this one is sampled.
                    stream->recycle(std::move(decoded));
                    for (const RasterBand& band : rasterizer.bands(view.frame)) {
                        rasterizer.rasterizeBand(view, band, &timer);
                        use(band);
                    }
                    clock.addGpu(timer.millis());
                }
                progress.update(what, needed.size(), needed.size(), "");
                progress.finish(what);
            };
            if (texel_consistency) {
                streamPhotos("texel consistency", *consistency_clock,
                             [&](const RasterBand& band) { sampler.gatherConsistency(rasterizer.keys(), band, &timer); });
                // The sampling pass's photos start decoding while the test
                // decides: every photo a face may sample from once the test
                // has extended its candidates (one it turns out not to need
                // is decoded in vain, and skipped).
                stream.reset();
                evidence_phase = false;
                listNeeded(true);
                stream.emplace(std::move(to_decode), options.prefetch_photos);
                timer.clear();
                sampler.resolveConsistency(&timer);
                consistency_clock->addGpu(timer.millis());
                consistency_clock->done();
                sample_clock.emplace(report, "texel sampling");
                for (size_t i = 0; i < scene.photos.size(); ++i)
                    report.photos[i].sample_tiles = sampler.tilesOfPhoto(static_cast<uint32_t>(i));
            }
            streamPhotos("texel sampling", *sample_clock,
                         [&](const RasterBand& band) { sampler.sampleBand(rasterizer.keys(), band, &timer); });
            for (size_t index : needed) report.photos[index].used = sampler.needsPhoto(static_cast<uint32_t>(index));
        }
        for (size_t k = 0; k < layout.page_sizes.size(); ++k) {
            raster.pages[k].owner = sampler.takeOwner(k);
            page_texels.push_back(sampler.downloadPage(k));
            if (const GpuTexelConsistency* c = sampler.consistency()) {
                quality.texel_consistency.cpu_checked_blocks = c->cpuCheckedBlocks();
                quality.texel_consistency.evidence_check = sampler.evidenceCheck();
                quality.texel_consistency.extended_faces = sampler.extendedFaces();
                quality.texel_consistency.exposure_corrections = c->exposureCorrections();
                countConsistency(raster.pages[k].owner, raster.pages[k].width, page_texels.back(), c->blocks(k),
                                 c->verdicts(k), sampler.consistencyFaces(), sampler.samplingCandidates(),
                                 quality.texel_consistency);
            }
        }
        if (options.feather_band > 0 && sampler.consistency()) {
            sampled = sampler.samplingCandidates();
            for (size_t k = 0; k < layout.page_sizes.size(); ++k)
                feather_areas.push_back({sampler.consistency()->blocks(k).blocks_x, sampler.rejectionArea(k)});
        }
    }
    sample_clock->done();

    // ---- Colour adjustment: seams levelled in the sampled texels.
    if (options.seam_levelling) {
        StageClock clock(report, "seam levelling");
        SeamLevellingOptions seam_options;
        seam_options.local = options.seam_blend;
        levelSeams(mesh, adjacency, charts, raster, page_texels, seam_options, &quality.seam_levelling);
        quality.seam_levelling_run = true;
        clock.done();
    }

    // ---- Colour adjustment: where the per-texel test switched photos inside
    // a chart, the switch is feathered.
    if (!feather_areas.empty()) {
        StageClock clock(report, "feather");
        PhotoFeatherOptions feather;
        feather.band = options.feather_band;
        for (size_t k = 0; k < page_texels.size(); ++k)
            featherPhotoSwitches(raster.pages[k].owner, raster.pages[k].width, page_texels[k], sampled,
                                 charts.chart_of_face, feather_areas[k], feather, quality.feather);
        quality.feather_run = true;
        sampled = TexelCandidates();
        std::vector<FeatherArea>().swap(feather_areas);
        clock.done();
    }

    // ---- Hole fill, gutters, flat colours for faces no photo sees.
    StageClock fill_clock(report, "fill");
    const FaceCoverage coverage = faceCoverage(raster, page_texels, mesh.faces.size());
    report.faces_textured = coverage.complete;
    report.faces_partial = coverage.partial;
    if (options.visibility == VisibilityMethod::ZBuffer) {
        for (size_t f = 0; f < mesh.faces.size(); ++f)
            if (charts.chart_photo[f] == ViewSelection::kNoPhoto) known[f] = 0;
    } else {
        // The other methods never look at the photos: a face's colour is the
        // mean of its own sampled texels.
        sampledFaceColours(raster, page_texels, colours, known);
    }
    const std::vector<glm::vec3> face_colours = diffuseFaceColours(adjacency, colours, known, glm::vec3(0.5f));
    std::vector<RgbImage> pages;
    for (size_t k = 0; k < page_texels.size(); ++k) {
        pages.push_back(finishAtlasPage(page_texels[k], raster.pages[k], face_colours, AtlasFillOptions{}, report.fill));
        page_texels[k] = {};
    }
    paintFlatBlocks(charts, layout, face_colours, pages);
    fill_clock.done();
    // Nothing from the photos (issue 18, defect 2: a mesh in another frame
    // than the cameras, masks that exclude everything, an absurd distortion
    // gave exit 0 and a grey model): an error, and nothing is written.
    if (report.fill.sampled_texels == 0)
        throw Error(cat("no photo textured any part of the mesh (", report.faces, " faces, ", report.photos_found,
                        " photos found): check that the mesh and the cameras share one coordinate frame, the "
                        "masks, and the cameras' distortion; nothing was written"));
    // Little from them: a warning with the figures.
    const size_t with_photo = report.faces_textured + report.faces_partial;
    if (with_photo * 10 < report.faces)
        report.warnings.push_back(cat("only ", with_photo, " of ", report.faces,
                                      " faces got photo texels (under 10 %): check that the mesh and the cameras "
                                      "share one coordinate frame, and the masks"));

    // ---- Output.
    StageClock out_clock(report, "output");
    TexturedModel model = buildTexturedModel(mesh, charts, layout, raster, views, std::move(pages));
    raster = {};
    report.vertices_out = model.positions.size();
    ModelWriteOptions write_options;
    write_options.format = options.atlas_format;
    if (options.output.extension() == ".obj")
        writeObj(options.output, model, write_options);
    else
        writeGlb(options.output, model, write_options);
    out_clock.done();

    if (report.faces_untextured > 0)
        log::info(cat(report.faces_untextured, " of ", report.faces,
                      " faces are seen by no photo: given a colour diffused from their neighbours"));
    report.total_ms = msSince(t_start);
    report.peak_memory_mb = peakMemoryMb();
    return report;
}

}  // namespace vktex
