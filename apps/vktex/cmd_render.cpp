// vktex render: the textured model seen from one photo's camera (virtual
// rephotography), optionally compared with the photo itself — with a photo left
// out of texturing, the error measures texture quality without ground truth.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "core/error.h"
#include "render/model_render.h"
#include "scene/mask.h"
#include "scene/photo.h"
#include "scene/scene.h"
#include "scene/textured_model_read.h"
#include "vk/context.h"

namespace vktex::cli {
namespace {

// How many photo names an "unknown photo" error lists.
constexpr size_t kListedNames = 5;

bool parseGpuBackend(const std::string& name) {
    if (name == "gpu") return true;
    if (name == "cpu") return false;
    throw UsageError(cat("--backend expects 'gpu' or 'cpu', got '", name, "'"));
}

const ScenePhoto& findPhoto(const Scene& scene, const std::string& name) {
    for (const ScenePhoto& p : scene.photos)
        if (scene.model.images[p.image_index].name == name) return p;
    std::string listed;
    for (size_t i = 0; i < scene.photos.size() && i < kListedNames; ++i)
        listed += cat(i ? ", " : "", scene.model.images[scene.photos[i].image_index].name);
    if (scene.photos.size() > kListedNames) listed += ", ...";
    throw Error(cat("photo '", name, "' is not in the scene's model (", scene.photos.size(), " photos",
                    scene.photos.empty() ? "" : ": ", listed, ")"));
}

// One byte per pixel, 0 where the photo's alpha is 0 (its mask, applied by
// applyMask, or transparency in the file itself).
std::vector<uint8_t> maskFromAlpha(const Photo& photo) {
    const size_t pixels = static_cast<size_t>(photo.width) * static_cast<size_t>(photo.height);
    std::vector<uint8_t> mask(pixels, 1);
    for (size_t i = 0; i < pixels; ++i) {
        const bool transparent = photo.bits == 16 ? photo.rgba16[4 * i + 3] == 0 : photo.rgba8[4 * i + 3] == 0;
        if (transparent) mask[i] = 0;
    }
    return mask;
}

}  // namespace

int runRender(const ArgList& argv) {
    Args args("render", "--model FILE --scene DIR --photo NAME --out FILE [--compare] [--backend gpu|cpu]",
              "Renders the textured model from the photo's camera (its lens distortion included) into an\n"
              "8-bit RGB image of the photo's size; pixels the model does not cover are black. With\n"
              "--compare, also compares the render with the photo over the pixels the model covers and\n"
              "the photo's mask (DIR/masks/NAME.png, zero = ignore; transparent pixels are ignored too)\n"
              "allows, and prints one line: NAME pixels=N coverage=C rmse=R psnr=P mae=M (8-bit units;\n"
              "coverage = compared / unmasked pixels).",
              {{"model", "FILE", "textured model: .glb or .gltf (as 'vktex texture' writes it)"},
               {"scene", "DIR", "COLMAP scene: DIR/sparse/, DIR/sparse/0/ or DIR/ holds the model"},
               {"photo", "NAME", "the photo whose camera renders (as named in images.txt)"},
               {"out", "FILE", "rendered image (.png recommended; its folder is created if missing)"},
               {"images", "DIR", "photo folder (default: DIR/images)"},
               {"masks", "DIR", "mask folder (default: DIR/masks when it exists)"},
               {"compare", "", "compare with the photo and print the error line"},
               {"backend", "gpu|cpu", "visibility rasterizer: the GPU (default) or the CPU reference"}});
    args.parse(argv);
    if (args.flag("help")) {
        std::fputs(args.help().c_str(), stdout);
        return kExitOk;
    }
    args.applyLogLevel();
    const std::filesystem::path model_path = args.required("model");
    const std::filesystem::path out_path = args.required("out");
    const std::string photo_name = args.required("photo");
    SceneOptions scene_options{args.required("scene"), std::nullopt, std::nullopt};
    const bool gpu = parseGpuBackend(args.value("backend").value_or("gpu"));
    const bool compare = args.flag("compare");
    if (auto images = args.value("images")) scene_options.images_dir = *images;
    if (auto masks = args.value("masks")) scene_options.masks_dir = *masks;

    const Scene scene = loadScene(scene_options);
    const ScenePhoto& scene_photo = findPhoto(scene, photo_name);
    const ColmapImage& image = scene.model.images[scene_photo.image_index];
    if (compare && !scene_photo.found)
        throw Error(cat("photo ", scene_photo.path.string(), " is missing or unreadable; --compare needs it"));
    const TexturedModel model = readTexturedModel(model_path);  // its errors name the file
    try {
        validateTexturedModel(model);
    } catch (const Error& e) {
        throw Error(cat(model_path.string(), ": ", e.what()));
    }

    std::unique_ptr<vk::Context> context;
    if (gpu)
        context = std::make_unique<vk::Context>(vk::ContextOptions{args.flag("validate"), args.value("device").value_or("")});
    const RenderedView view = renderModel(context.get(), model, scene.model.cameraOf(image), image.pose);

    const std::filesystem::path out_dir = out_path.parent_path();
    if (!out_dir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(out_dir, ec);
        if (ec) throw Error(cat(out_dir.string(), ": cannot create output folder: ", ec.message()));
    }
    writeImageFile(out_path, view.width, view.height, 3, 8, view.rgb.data());

    if (compare) {
        Photo photo = loadPhoto(scene_photo.path);
        if (!scene_photo.mask_path.empty()) applyMask(photo, scene_photo.mask_path);
        const ViewComparison c = compareWithPhoto(view, photo, maskFromAlpha(photo));
        std::printf("%s pixels=%zu coverage=%.6f rmse=%.4f psnr=%.3f mae=%.4f\n", photo_name.c_str(), c.pixels,
                    c.coverage, c.rmse, c.psnr_db, c.mean_abs);
    } else {
        std::printf("%s: %dx%d, %zu of %zu pixels covered, written to %s\n", photo_name.c_str(), view.width,
                    view.height, view.coveredPixels(),
                    static_cast<size_t>(view.width) * static_cast<size_t>(view.height), out_path.string().c_str());
    }
    if (context && context->validationMessageCount() > 0)
        throw Error(cat(context->validationMessageCount(), " Vulkan validation message(s) (see above)"));
    return kExitOk;
}

}  // namespace vktex::cli
