// vktex visibility: per photo, the visibility image (a colour per visible face),
// a 16-bit depth image and the per-(face, photo) statistics as CSV — the visual
// control of the visibility stage.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "cli.h"
#include "commands.h"
#include "core/error.h"
#include "output/atomic_file.h"
#include "output/visibility_images.h"
#include "progress_line.h"
#include "scene/mesh.h"
#include "scene/scene.h"
#include "visibility/visibility_pass.h"
#include "vk/context.h"

namespace vktex::cli {

static VisibilityBackend parseBackend(const std::string& name) {
    if (name == "gpu") return VisibilityBackend::Gpu;
    if (name == "cpu") return VisibilityBackend::Cpu;
    throw UsageError(cat("--backend expects 'gpu' or 'cpu', got '", name, "'"));
}

int runVisibility(const ArgList& argv) {
    Args args("visibility", "--scene DIR --mesh FILE --out DIR [--photo NAME] [--backend gpu|cpu]",
              "Rasterizes each photo's visibility buffer and writes, per photo, NAME_faces.png (each visible\n"
              "face in its own colour: face + 1 = (0xRRGGBB * inverse of 0x9E3779) mod 2^24), NAME_depth.png\n"
              "(16 bit: 0 = nothing, else linear from z_min to z_max, listed in photos.csv), and\n"
              "face_stats.csv with one row per face a photo sees. Images are in the photo's ideal\n"
              "(undistorted) image plane.",
              {{"scene", "DIR", "COLMAP scene: DIR/sparse/, DIR/sparse/0/ or DIR/ holds the model"},
               {"mesh", "FILE", "mesh: .ply, .obj, .gltf or .glb"},
               {"out", "DIR", "output folder (created if missing)"},
               {"images", "DIR", "photo folder (default: DIR/images)"},
               {"photo", "NAME", "only this photo (as named in images.txt)"},
               {"backend", "gpu|cpu", "rasterizer: the GPU (default) or the CPU reference"},
               {"cull-back-faces", "", "skip faces seen from behind (default: keep, flag them)"}});
    args.parse(argv);
    if (args.flag("help")) {
        std::fputs(args.help().c_str(), stdout);
        return kExitOk;
    }
    args.applyLogLevel();
    const std::filesystem::path out_dir = args.required("out");
    VisibilityOptions options;
    options.backend = parseBackend(args.value("backend").value_or("gpu"));
    options.raster.cull_back_faces = args.flag("cull-back-faces");
    options.keep_buffers = true;
    if (auto photo = args.value("photo")) options.photos.push_back(*photo);

    const Mesh mesh = loadMesh(args.required("mesh"));
    SceneOptions scene_options{args.required("scene"), std::nullopt, std::nullopt};
    if (auto images = args.value("images")) scene_options.images_dir = *images;
    const Scene scene = loadScene(scene_options);

    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) throw Error(cat(out_dir.string(), ": cannot create output folder: ", ec.message()));

    std::unique_ptr<vk::Context> context;
    if (options.backend == VisibilityBackend::Gpu)
        context = std::make_unique<vk::Context>(
            vk::ContextOptions{args.flag("validate"), args.value("device").value_or("")});

    std::vector<std::string> names;
    for (const ScenePhoto& p : scene.photos) names.push_back(scene.model.images[p.image_index].name);

    std::ostringstream summary;
    summary << "photo,frame_width,frame_height,faces_seen,z_min,z_max,decode_ms,raster_ms,stats_ms\n";
    ProgressLine progress(!args.flag("quiet"));
    std::printf("%-24s %-11s %10s %10s %10s %10s\n", "photo", "frame", "faces seen", "decode ms", "raster ms",
                "stats ms");
    const VisibilityRun run = computeVisibility(context.get(), mesh, scene, options, progress,
                                                [&](const PhotoVisibility& v) {
        const std::string stem = std::filesystem::path(names[v.photo]).stem().string();
        writeFaceImage(out_dir / (stem + "_faces.png"), v.buffer);
        const DepthRange range = writeDepthImage(out_dir / (stem + "_depth.png"), v.buffer);
        char line[256];
        std::snprintf(line, sizeof line, "%s,%d,%d,%zu,%.6g,%.6g,%.2f,%.2f,%.2f\n", names[v.photo].c_str(),
                      v.frame.width, v.frame.height, v.stats.size(), double(range.z_min), double(range.z_max),
                      v.decode_ms, v.raster_ms, v.stats_ms);
        summary << line;
        char frame[32];
        std::snprintf(frame, sizeof frame, "%dx%d", v.frame.width, v.frame.height);
        std::printf("%-24s %-11s %10zu %10.1f %10.1f %10.1f\n", names[v.photo].c_str(), frame, v.stats.size(),
                    v.decode_ms, v.raster_ms, v.stats_ms);
    });
    writeFaceStatsCsv(out_dir / "face_stats.csv", run.stats, names);
    writeFileAtomically(out_dir / "photos.csv", [&](std::ostream& o) { o << summary.str(); });
    std::printf("total: %zu photos, %zu (face, photo) pairs, %.1f ms (decode %.1f, raster %.1f, stats %.1f)\n",
                run.photos_processed, run.stats.size(), run.total_ms, run.decode_ms, run.raster_ms, run.stats_ms);
    if (context && context->validationMessageCount() > 0)
        throw Error(cat(context->validationMessageCount(), " Vulkan validation message(s) (see above)"));
    return kExitOk;
}

}  // namespace vktex::cli
