// Scene layout: where a scene's COLMAP model and photos live, and which photos
// are actually there. A scene directory DIR looks like
//
//     DIR/images/<name>          the photos, <name> as stored in the model
//     DIR/sparse/cameras.txt     the COLMAP model (text or .bin), or in
//     DIR/sparse/0/ or DIR/      (the other places COLMAP tools put it)
//
// loadScene reads the model and only the HEADER of every photo (size check, no
// decode): photos are decoded later one at a time (scene/photo.h), never all
// held in memory at once.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <vector>

#include "scene/colmap.h"

namespace vktex {

struct SceneOptions {
    std::filesystem::path scene_dir;
    // Where the photos are; DIR/images when unset.
    std::optional<std::filesystem::path> images_dir;
    // Where per-photo masks are; DIR/masks when unset (and then optional: no
    // such folder means no masks). A folder given here must exist.
    std::optional<std::filesystem::path> masks_dir;
};

// The folder holding the COLMAP model: the first of DIR/sparse, DIR/sparse/0
// and DIR that contains cameras.txt or cameras.bin. Throws Error listing the
// three places looked in if none does (or if DIR is not a directory).
std::filesystem::path findSparseDir(const std::filesystem::path& scene_dir);

// One registered image of the model and its photo on disk.
struct ScenePhoto {
    size_t image_index = 0;       // into Scene::model.images
    std::filesystem::path path;   // images_dir / image name
    bool found = false;           // the file exists and its header is readable
    int width = 0, height = 0;    // from the header when found (equal to its camera's), else 0
    // The photo's mask (COLMAP's convention: masks_dir / "<image name>.png",
    // zero = ignore that pixel), or empty when there is none.
    std::filesystem::path mask_path;
};

struct Scene {
    std::filesystem::path sparse_dir, images_dir;
    std::filesystem::path masks_dir;  // empty when the scene has no masks
    ColmapModel model;
    std::vector<ScenePhoto> photos;  // one per model.images entry, same order

    size_t photosFound() const;
    size_t photosMissing() const;  // photos.size() - photosFound()
};

// Finds and reads the model (findSparseDir, readColmapModel), then probes every
// image's photo header.
//  - Error if the images directory does not exist, or a model errors.
//  - A photo that is missing or whose header cannot be read: log::warn naming
//    it and why, found = false, the other photos go on. After the loop, if any
//    is missing, one summary warning "N of M photos missing or unreadable".
//    Even when no photo is found the scene is returned: the caller decides.
//  - A photo whose size differs from its camera's: Error naming the photo and
//    both sizes. A photo with width and height swapped is the same error (the
//    message says so): EXIF orientation is not applied, the stored raster must
//    match the camera as COLMAP calibrated it.
//  - Masks: each photo's mask path is set when the file exists; a masks
//    folder with none of the photos' masks is a warning (the names are
//    probably wrong: COLMAP's convention is "<image name>.png", e.g.
//    "IMG_1.jpg.png"). Mask contents are read with the photo (scene/mask.h).
//  - An image name that is absolute (not relative to the images directory):
//    Error naming the image.
Scene loadScene(const SceneOptions& options);

}  // namespace vktex
