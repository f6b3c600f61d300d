#include "scene/scene.h"

#include <algorithm>
#include <string>
#include <system_error>
#include <utility>

#include "core/error.h"
#include "core/log.h"
#include "scene/photo.h"

namespace vktex {
namespace {

namespace fs = std::filesystem;

bool holdsModel(const fs::path& dir) {
    std::error_code ec;  // unreadable places count as "no model here"
    return fs::is_regular_file(dir / "cameras.txt", ec) || fs::is_regular_file(dir / "cameras.bin", ec);
}

// Probes one photo. Returns false (after a warning saying why) when it cannot be
// used; throws when it exists but contradicts its camera.
bool probePhoto(const ScenePhoto& photo, const Camera& camera, PhotoHeader& header) {
    std::error_code ec;
    if (!fs::exists(photo.path, ec)) {
        log::warn(cat("photo ", photo.path.string(), " is missing; its view is skipped"));
        return false;
    }
    // A FIFO would block the header probe forever and a link to a device
    // (/dev/zero) would feed it without end: only regular files are read.
    if (!fs::is_regular_file(photo.path, ec)) {
        log::warn(cat("photo ", photo.path.string(),
                      " is not a regular file (a folder, a FIFO or a device); its view is skipped"));
        return false;
    }
    try {
        header = readPhotoHeader(photo.path);
    } catch (const Error& e) {
        // The message already names the file and gives the decoder's reason.
        log::warn(cat("photo unreadable, its view is skipped: ", e.what()));
        return false;
    }
    if (header.width == camera.width && header.height == camera.height) return true;
    const bool swapped = header.width == camera.height && header.height == camera.width;
    throw Error(cat(photo.path.string(), " is ", header.width, "x", header.height, " but camera ",
                    camera.id, " is ", camera.width, "x", camera.height,
                    swapped ? " (width and height swapped: the photo is rotated by 90 degrees; "
                              "EXIF orientation is not applied, so the stored pixels must be "
                              "upright as the camera was calibrated)"
                            : ""));
}

}  // namespace

fs::path findSparseDir(const fs::path& scene_dir) {
    const fs::path places[] = {scene_dir / "sparse", scene_dir / "sparse" / "0", scene_dir};
    for (const fs::path& place : places)
        if (holdsModel(place)) return place;
    throw Error(cat("no COLMAP model (cameras.txt or cameras.bin) found in ", places[0].string(),
                    ", ", places[1].string(), " or ", places[2].string()));
}

size_t Scene::photosFound() const {
    return static_cast<size_t>(
        std::count_if(photos.begin(), photos.end(), [](const ScenePhoto& p) { return p.found; }));
}

size_t Scene::photosMissing() const { return photos.size() - photosFound(); }

Scene loadScene(const SceneOptions& options) {
    Scene scene;
    scene.sparse_dir = findSparseDir(options.scene_dir);
    scene.model = readColmapModel(scene.sparse_dir);
    scene.images_dir = options.images_dir.value_or(options.scene_dir / "images");
    std::error_code ec;
    if (!fs::is_directory(scene.images_dir, ec))
        throw Error(cat("photo directory ", scene.images_dir.string(), " does not exist"));

    if (options.masks_dir) {
        if (!fs::is_directory(*options.masks_dir, ec))
            throw Error(cat("mask directory ", options.masks_dir->string(), " does not exist"));
        scene.masks_dir = *options.masks_dir;
    } else if (fs::is_directory(options.scene_dir / "masks", ec)) {
        scene.masks_dir = options.scene_dir / "masks";
    }

    scene.photos.reserve(scene.model.images.size());
    for (size_t i = 0; i < scene.model.images.size(); ++i) {
        const ColmapImage& image = scene.model.images[i];
        const fs::path name(image.name);
        // images_dir / "/abs" would silently drop images_dir, and a name
        // that climbs out of it ("../../etc/passwd") would open any file
        // (issue 18, defect 10): subfolders inside it are fine.
        const fs::path inside = name.lexically_normal();
        if (name.empty() || name.is_absolute() || inside.empty() || *inside.begin() == "..")
            throw Error(cat(scene.sparse_dir.string(), ": image ", image.id, " has name '",
                            image.name, "', expected a path relative to the photo directory and inside it"));
        ScenePhoto photo;
        photo.image_index = i;
        photo.path = scene.images_dir / inside;
        PhotoHeader header;
        photo.found = probePhoto(photo, scene.model.cameraOf(image), header);
        if (photo.found) {
            photo.width = header.width;
            photo.height = header.height;
        }
        if (!scene.masks_dir.empty()) {
            fs::path mask = scene.masks_dir / inside;
            mask += ".png";
            if (fs::is_regular_file(mask, ec)) photo.mask_path = mask;
        }
        scene.photos.push_back(std::move(photo));
    }
    if (!scene.masks_dir.empty()) {
        size_t masks = 0;
        for (const ScenePhoto& p : scene.photos) masks += p.mask_path.empty() ? 0 : 1;
        if (masks == 0)
            log::warn(cat("mask directory ", scene.masks_dir.string(), " holds no mask for any photo (expected <image name>.png, e.g. ",
                          scene.model.images.empty() ? std::string("IMG.jpg") : scene.model.images[0].name, ".png)"));
        else
            log::info(cat("masks: ", masks, " of ", scene.photos.size(), " photos have one"));
    }

    const size_t missing = scene.photosMissing();
    if (missing > 0)
        log::warn(cat(missing, " of ", scene.photos.size(), " photos missing or unreadable in ",
                      scene.images_dir.string()));
    log::info(cat("scene: ", scene.model.cameras.size(), " camera(s), ", scene.photosFound(), " of ",
                  scene.photos.size(), " photos found, model from ", scene.sparse_dir.string()));
    return scene;
}

}  // namespace vktex
