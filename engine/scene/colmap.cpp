#include "scene/colmap.h"

#include "core/error.h"
#include "core/log.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace vktex {

const Camera* ColmapModel::findCamera(uint32_t id) const {
    const auto it = std::lower_bound(cameras.begin(), cameras.end(), id,
                                     [](const Camera& c, uint32_t value) { return c.id < value; });
    return it != cameras.end() && it->id == id ? &*it : nullptr;
}

const Camera& ColmapModel::cameraOf(const ColmapImage& image) const {
    const Camera* cam = findCamera(image.camera_id);
    if (!cam)
        throw Error(cat("image ", image.id, " (", image.name, ") references camera ", image.camera_id,
                        ", which the model does not contain"));
    return *cam;
}

namespace {

bool near(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)}); }

// The first difference between two models of one folder (the text and the
// binary one), or empty: text exports round numbers to ~17 digits, so values
// are compared to 1e-9, relative.
std::string firstDifference(const ColmapModel& text, const ColmapModel& binary) {
    if (text.cameras.size() != binary.cameras.size())
        return cat(text.cameras.size(), " cameras against ", binary.cameras.size());
    for (size_t i = 0; i < text.cameras.size(); ++i) {
        const Camera &a = text.cameras[i], &b = binary.cameras[i];
        bool same = a.id == b.id && a.model == b.model && a.width == b.width && a.height == b.height &&
                    a.params.size() == b.params.size();
        for (size_t k = 0; same && k < a.params.size(); ++k) same = near(a.params[k], b.params[k]);
        if (!same) return cat("camera ", a.id, " differs");
    }
    if (text.images.size() != binary.images.size())
        return cat(text.images.size(), " images against ", binary.images.size());
    for (size_t i = 0; i < text.images.size(); ++i) {
        const ColmapImage &a = text.images[i], &b = binary.images[i];
        bool same = a.id == b.id && a.camera_id == b.camera_id && a.name == b.name;
        for (int k = 0; same && k < 4; ++k) same = near(a.pose.rotation[k], b.pose.rotation[k]);
        for (int k = 0; same && k < 3; ++k) same = near(a.pose.translation[k], b.pose.translation[k]);
        if (!same) return cat("image ", a.id, " (", a.name, ") differs");
    }
    return {};
}

}  // namespace

ColmapModel readColmapModel(const std::filesystem::path& dir) {
    std::error_code ec;
    const bool text = std::filesystem::exists(dir / "cameras.txt", ec);
    const bool binary = std::filesystem::exists(dir / "cameras.bin", ec);
    if (text && binary) {
        // Both (issue 18, defect 7: the text one won silently): the same
        // model is read from the text files, with a line saying so; models
        // that disagree are an error.
        ColmapModel model = readColmapText(dir);
        const std::string difference = firstDifference(model, readColmapBinary(dir));
        if (!difference.empty())
            throw Error(cat(dir.string(), " holds a text model (cameras.txt, images.txt) and a binary one "
                                          "(cameras.bin, images.bin) that disagree (",
                            difference, "); remove the one that is out of date"));
        log::info(cat(dir.string(), ": text and binary models agree; reading the text one"));
        return model;
    }
    if (text) return readColmapText(dir);
    if (binary) return readColmapBinary(dir);
    throw Error(cat("no COLMAP sparse model in ", dir.string(), ": expected cameras.txt + images.txt (text) or ",
                    "cameras.bin + images.bin (binary), found neither cameras.txt nor cameras.bin"));
}

}  // namespace vktex
