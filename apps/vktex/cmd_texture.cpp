// vktex texture: the tool's main job. Textures a mesh from the scene's photos
// and writes a .glb (or .obj + .mtl + .png) and, on request, a JSON report.
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <utility>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "core/error.h"
#include "pipeline/texture_job.h"
#include "pipeline/texture_report.h"
#include "texturing/texel_sampler.h"
#include "progress_line.h"
#include "vk/context.h"

namespace vktex::cli {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> splitList(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

int intOption(const Args& args, const std::string& name, int fallback) {
    const double v = args.number(name, fallback);
    if (v != static_cast<double>(static_cast<int>(v))) throw UsageError(cat("--", name, " expects a whole number, got ", v));
    return static_cast<int>(v);
}

}  // namespace

int runTexture(const ArgList& argv) {
    Args args("texture", "--scene DIR --mesh FILE --out OUT.glb|OUT.obj [--report report.json] [options]",
              "Textures the mesh from the scene's photos: per-pixel visibility on the GPU, a photo per face\n"
              "(view selection), charts packed into atlas pages, and every texel sampled through the full\n"
              "camera model from the best photo that really sees its point (the next best where the first\n"
              "is occluded). Faces no photo sees get a colour diffused from their neighbours and are counted.",
              {{"scene", "DIR", "COLMAP scene: DIR/sparse/, DIR/sparse/0/ or DIR/ holds the model"},
               {"mesh", "FILE", "mesh: .ply, .obj, .gltf or .glb"},
               {"out", "FILE", "output model: .glb (glTF binary) or .obj (+ .mtl + page images)"},
               {"report", "FILE", "write a JSON report of what was done"},
               {"images", "DIR", "photo folder (default: DIR/images)"},
               {"masks", "DIR", "mask folder, <photo name>.png, zero = ignore (default: DIR/masks if present)"},
               {"max-atlas", "N", "largest atlas page side in texels (default 8192; capped by the device)"},
               {"texel-scale", "S", "texels per source pixel of the chosen photo (default 1.0)"},
               {"visibility", "METHOD",
                "vertex | threshold | zbuffer (default) | raycast: which method decides what each photo sees"},
               {"transfer", "affine|rectified",
                "texel transfer (default: affine for --visibility vertex, as ML3DImage did; rectified otherwise)"},
               {"depth-tolerance", "PX", "texel depth test tolerance in pixel footprints (default 2; zbuffer, raycast)"},
               {"t1", "D", "threshold method: T1, object-space depth threshold (default: from the mesh's edges)"},
               {"t2", "PX", "threshold method: T2, image-space search size in pixels (default: per photo)"},
               {"no-consistency", "", "keep photos whose colour of a face or texel block disagrees with the others (occluders)"},
               {"no-texel-consistency", "", "only the per-face consistency test, not the per-texel one"},
               {"consistency-tolerance", "D",
                "per-texel test: log-RGB distance two photos may differ by (default 0.3; plus noise and gradient)"},
               {"misregistration", "PX", "per-texel test: photo misregistration allowed, pixels (default 1)"},
               {"feather", "TEXELS", "where the photo changes inside a chart, blend the colour offset over TEXELS (default 8; 0 off)"},
               {"no-exposure", "", "no per-photo exposure / white-balance gains"},
               {"no-mrf", "", "per-face best photo instead of the MRF view selection (neighbours prefer one photo)"},
               {"silhouette-guard", "PX",
                "texels whose photo footprint has background within PX pixels come from another photo (default 2)"},
               {"no-silhouette-guard", "", "background next to a sample does not matter"},
               {"filter", "bicubic|bilinear", "photo sampling filter (default bicubic: Catmull-Rom over 4x4 photo pixels)"},
               {"blend", "", "each texel the weighted mean of all photos that see it (angle, resolution, border) instead of a mosaic"},
               {"seam-levelling", "", "level colours across seams (experimental: lowers PSNR on the synthetic scenes)"},
               {"no-seam-blend", "", "seam levelling without its local blend along seams"},
               {"smoothness", "W", "MRF: cost of a seam between two faces, in data-cost units (default 0.03)"},
               {"data-term", "area|gmi", "view selection: visible area x cos (default) or gradient integral x cos^2"},
               {"atlas-format", "png|jpg", "atlas page images (default png)"},
               {"exclude-photo", "NAMES", "photos to leave out, comma-separated (for vktex render --compare)"},
               {"cull-back-faces", "", "ignore faces seen from behind (default: keep, for inconsistent winding)"},
               {"no-prefetch", "", "decode photos on the main thread (no overlap; for measuring)"}});
    args.parse(argv);
    if (args.flag("help")) {
        std::fputs(args.help().c_str(), stdout);
        return kExitOk;
    }
    args.applyLogLevel();
    TextureJobOptions options;
    options.scene.scene_dir = args.required("scene");
    if (auto images = args.value("images")) options.scene.images_dir = *images;
    if (auto masks = args.value("masks")) options.scene.masks_dir = *masks;
    options.mesh = args.required("mesh");
    options.output = args.required("out");
    options.max_atlas = intOption(args, "max-atlas", options.max_atlas);
    options.texel_scale = args.number("texel-scale", options.texel_scale);
    options.visibility = parseVisibilityMethod(args.value("visibility").value_or("zbuffer"));
    if (auto transfer = args.value("transfer")) {
        if (*transfer != "affine" && *transfer != "rectified")
            throw UsageError(cat("--transfer expects 'affine' or 'rectified', got '", *transfer, "'"));
        options.affine_transfer = *transfer == "affine";
    }
    options.depth_tolerance_px = args.number("depth-tolerance", options.depth_tolerance_px);
    if (!(options.depth_tolerance_px >= 0.0) || !(options.depth_tolerance_px < 1e6))
        throw UsageError(cat("--depth-tolerance expects pixels >= 0, got ", options.depth_tolerance_px));
    options.photo_consistency = !args.flag("no-consistency");
    options.texel_consistency = !args.flag("no-texel-consistency");
    options.feather_band = intOption(args, "feather", options.feather_band);
    if (options.feather_band < 0 || options.feather_band > 64)
        throw UsageError(cat("--feather expects 0 .. 64 texels, got ", options.feather_band));
    options.texel_consistency_options.base_tolerance =
        args.number("consistency-tolerance", options.texel_consistency_options.base_tolerance);
    if (!(options.texel_consistency_options.base_tolerance > 0.0) || !(options.texel_consistency_options.base_tolerance <= 4.0))
        throw UsageError(cat("--consistency-tolerance expects a log-RGB distance in (0, 4], got ",
                             options.texel_consistency_options.base_tolerance));
    options.texel_consistency_options.misregistration_px =
        args.number("misregistration", options.texel_consistency_options.misregistration_px);
    if (!(options.texel_consistency_options.misregistration_px >= 0.0) ||
        !(options.texel_consistency_options.misregistration_px <= 16.0))
        throw UsageError(cat("--misregistration expects 0 .. 16 pixels, got ",
                             options.texel_consistency_options.misregistration_px));
    options.exposure = !args.flag("no-exposure");
    options.mrf = !args.flag("no-mrf");
    options.seam_levelling = args.flag("seam-levelling");
    options.blend = args.flag("blend");
    if (auto filter = args.value("filter")) {
        if (*filter != "bilinear" && *filter != "bicubic")
            throw UsageError(cat("--filter expects 'bilinear' or 'bicubic', got '", *filter, "'"));
        options.bicubic = *filter == "bicubic";
    }
    options.silhouette_px = intOption(args, "silhouette-guard", options.silhouette_px);
    if (options.silhouette_px < 0 || options.silhouette_px > kMaxSilhouettePx)
        throw UsageError(cat("--silhouette-guard expects 0 .. ", kMaxSilhouettePx, " pixels, got ", options.silhouette_px));
    if (args.flag("no-silhouette-guard")) options.silhouette_px = -1;
    options.seam_blend = !args.flag("no-seam-blend");
    options.mrf_smoothness = args.number("smoothness", options.mrf_smoothness);
    if (!(options.mrf_smoothness >= 0.0) || !(options.mrf_smoothness < 1e6))
        throw UsageError(cat("--smoothness expects a weight >= 0, got ", options.mrf_smoothness));
    options.threshold.t1 = args.number("t1", 0.0);
    options.threshold.t2 = args.number("t2", 0.0);
    if (!(options.threshold.t1 >= 0.0) || !(options.threshold.t2 >= 0.0))
        throw UsageError("--t1 and --t2 expect positive values (0 or absent: the defaults)");
    options.data_term = parseDataTerm(args.value("data-term").value_or("area"));
    const std::string format = args.value("atlas-format").value_or("png");
    if (format == "png")
        options.atlas_format = AtlasFormat::Png;
    else if (format == "jpg" || format == "jpeg")
        options.atlas_format = AtlasFormat::Jpeg;
    else
        throw UsageError(cat("--atlas-format expects 'png' or 'jpg', got '", format, "'"));
    if (auto excluded = args.value("exclude-photo")) options.exclude_photos = splitList(*excluded);
    options.cull_back_faces = args.flag("cull-back-faces");
    options.prefetch_photos = !args.flag("no-prefetch");

    // Up front: no output may be an input or another output (issue 18,
    // defect 5: --report equal to --out replaced the model with the JSON,
    // --out equal to --mesh overwrote the input).
    {
        std::vector<std::pair<std::string, fs::path>> outputs = {{"--out", options.output}};
        if (auto path = args.value("report")) outputs.emplace_back("--report", *path);
        const std::vector<std::pair<std::string, fs::path>> inputs = {{"--mesh", options.mesh}};
        const auto same = [](const fs::path& a, const fs::path& b) {
            std::error_code ec;
            if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
            return fs::weakly_canonical(fs::absolute(a), ec) == fs::weakly_canonical(fs::absolute(b), ec);
        };
        for (size_t i = 0; i < outputs.size(); ++i) {
            for (const auto& [flag, input] : inputs)
                if (same(outputs[i].second, input))
                    throw UsageError(cat(outputs[i].first, " ", outputs[i].second.string(), " is the same file as ", flag,
                                         " ", input.string(), ": it would be overwritten"));
            for (size_t j = i + 1; j < outputs.size(); ++j)
                if (same(outputs[i].second, outputs[j].second))
                    throw UsageError(cat(outputs[j].first, " ", outputs[j].second.string(), " is the same file as ",
                                         outputs[i].first, " ", outputs[i].second.string(),
                                         ": one output would replace the other"));
        }
    }

    // The report's place, up front too: it was found wrong only after the
    // model had been written (issue 18, defect 8).
    if (auto path = args.value("report")) {
        const fs::path report_path(*path), folder = report_path.parent_path();
        std::error_code ec;
        if (!folder.empty() && !fs::is_directory(folder, ec))
            throw Error(cat("--report ", report_path.string(), ": folder ", folder.string(), " does not exist"));
        if (fs::is_directory(report_path, ec))
            throw Error(cat("--report ", report_path.string(), " is a folder; expected a file name"));
    }

    vk::Context context(vk::ContextOptions{args.flag("validate"), args.value("device").value_or("")});
    ProgressLine progress(!args.flag("quiet"));
    const TextureJobReport report = runTextureJob(context, options, progress);
    if (context.validationMessageCount() > 0)
        throw Error(cat(context.validationMessageCount(), " Vulkan validation message(s) (see above)"));
    if (auto path = args.value("report")) writeTextureReport(*path, report);
    if (!args.flag("quiet")) {
        std::fputs(textureReportSummary(report).c_str(), stderr);
        for (const std::string& w : report.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    }
    std::printf("%s\n", options.output.string().c_str());
    return kExitOk;
}

}  // namespace vktex::cli
