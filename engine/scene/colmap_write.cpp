// COLMAP model writers (text and binary). Both emit cameras, images with no
// 2D observations, and an empty points3D file, which is all COLMAP and the
// readers here need to load the calibration.
#include "scene/colmap.h"

#include "core/error.h"

#include <bit>
#include <charconv>
#include <fstream>
#include <set>
#include <string>
#include <string_view>
#include <system_error>

namespace vktex {
namespace {

namespace fs = std::filesystem;

// Checks the invariants the readers guarantee, so whatever is written reads
// back as the same model.
void validateForWriting(const ColmapModel& model, const fs::path& dir) {
    const std::string prefix = cat("cannot write COLMAP model to ", dir.string(), ": ");
    for (size_t i = 0; i < model.cameras.size(); ++i) {
        const Camera& cam = model.cameras[i];
        if (i > 0 && model.cameras[i - 1].id >= cam.id)
            throw Error(cat(prefix, "cameras must be sorted by id with unique ids, got camera ",
                            model.cameras[i - 1].id, " before camera ", cam.id));
        try {
            cam.validate();
        } catch (const Error& e) {
            throw Error(cat(prefix, "camera ", cam.id, ": ", e.what()));
        }
    }
    std::set<uint32_t> image_ids;
    std::set<std::string> image_names;
    for (const ColmapImage& image : model.images) {
        const std::string what = cat(prefix, "image ", image.id, " (", image.name, "): ");
        if (!image_ids.insert(image.id).second) throw Error(cat(what, "duplicate image id"));
        if (!image_names.insert(image.name).second) throw Error(cat(what, "another image names the same photo"));
        if (!model.findCamera(image.camera_id))
            throw Error(cat(what, "references camera ", image.camera_id, ", which the model does not contain"));
        const std::string_view name = image.name;
        constexpr std::string_view kEdgeWhitespace = " \t\r\v\f";
        if (name.empty() || name.find_first_of(std::string_view("\n\r\0", 3)) != std::string_view::npos ||
            kEdgeWhitespace.find(name.front()) != std::string_view::npos ||
            kEdgeWhitespace.find(name.back()) != std::string_view::npos)
            throw Error(cat(what, "the name must be non-empty, without line breaks or NUL characters, and "
                                  "without leading or trailing whitespace"));
        const glm::dquat& q = image.pose.rotation;
        try {
            (void)Pose::fromColmap(q.w, q.x, q.y, q.z, image.pose.translation);
        } catch (const Error& e) {
            throw Error(cat(what, e.what()));
        }
    }
}

void writeFileAtomically(const fs::path& path, const std::string& content) {
    fs::path tmp = path;
    tmp += ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw Error(cat("cannot open ", tmp.string(), " for writing"));
        out.write(content.data(), static_cast<std::streamsize>(content.size()));
        out.close();
        if (!out) {
            std::error_code ignored;
            fs::remove(tmp, ignored);
            throw Error(cat("error writing ", tmp.string()));
        }
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(tmp, ignored);
        throw Error(cat("cannot rename ", tmp.string(), " to ", path.string(), ": ", ec.message()));
    }
}

void prepareDirectory(const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw Error(cat("cannot create directory ", dir.string(), ": ", ec.message()));
}

// Shortest representation that reads back as the same double.
void appendNumber(std::string& out, double v) {
    char buf[64];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
    if (ec != std::errc()) throw Error(cat("cannot format number ", v));
    out.append(buf, end);
}

template <class T>
void appendLittleEndian(std::string& out, T value) {
    using U = std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>;
    static_assert(sizeof(T) == sizeof(U));
    const U bits = std::bit_cast<U>(value);
    for (size_t i = 0; i < sizeof(U); ++i) out.push_back(static_cast<char>((bits >> (8 * i)) & 0xFFu));
}

}  // namespace

void writeColmapText(const ColmapModel& model, const fs::path& dir) {
    validateForWriting(model, dir);
    prepareDirectory(dir);

    std::string cams =
        "# Camera list with one line of data per camera:\n"
        "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
    cams += cat("# Number of cameras: ", model.cameras.size(), "\n");
    for (const Camera& cam : model.cameras) {
        cams += cat(cam.id, " ", cameraModelName(cam.model), " ", cam.width, " ", cam.height);
        for (double p : cam.params) {
            cams += ' ';
            appendNumber(cams, p);
        }
        cams += '\n';
    }

    std::string images =
        "# Image list with two lines of data per image:\n"
        "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
        "#   POINTS2D[] as (X, Y, POINT3D_ID)\n";
    images += cat("# Number of images: ", model.images.size(), ", mean observations per image: 0\n");
    for (const ColmapImage& image : model.images) {
        const glm::dquat& q = image.pose.rotation;
        const glm::dvec3& t = image.pose.translation;
        images += cat(image.id);
        for (double v : {q.w, q.x, q.y, q.z, t.x, t.y, t.z}) {
            images += ' ';
            appendNumber(images, v);
        }
        images += cat(" ", image.camera_id, " ", image.name, "\n\n");  // empty POINTS2D line
    }

    const std::string points =
        "# 3D point list with one line of data per point:\n"
        "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
        "# Number of points: 0, mean track length: 0\n";

    writeFileAtomically(dir / "cameras.txt", cams);
    writeFileAtomically(dir / "images.txt", images);
    writeFileAtomically(dir / "points3D.txt", points);
}

void writeColmapBinary(const ColmapModel& model, const fs::path& dir) {
    validateForWriting(model, dir);
    prepareDirectory(dir);

    std::string cams;
    appendLittleEndian<uint64_t>(cams, model.cameras.size());
    for (const Camera& cam : model.cameras) {
        appendLittleEndian<uint32_t>(cams, cam.id);
        appendLittleEndian<int32_t>(cams, colmapModelId(cam.model));
        appendLittleEndian<uint64_t>(cams, static_cast<uint64_t>(cam.width));
        appendLittleEndian<uint64_t>(cams, static_cast<uint64_t>(cam.height));
        for (double p : cam.params) appendLittleEndian<double>(cams, p);
    }

    std::string images;
    appendLittleEndian<uint64_t>(images, model.images.size());
    for (const ColmapImage& image : model.images) {
        const glm::dquat& q = image.pose.rotation;
        const glm::dvec3& t = image.pose.translation;
        appendLittleEndian<uint32_t>(images, image.id);
        for (double v : {q.w, q.x, q.y, q.z, t.x, t.y, t.z}) appendLittleEndian<double>(images, v);
        appendLittleEndian<uint32_t>(images, image.camera_id);
        images += image.name;
        images += '\0';
        appendLittleEndian<uint64_t>(images, 0);  // num_points2D
    }

    std::string points;
    appendLittleEndian<uint64_t>(points, 0);  // num_points3D

    writeFileAtomically(dir / "cameras.bin", cams);
    writeFileAtomically(dir / "images.bin", images);
    writeFileAtomically(dir / "points3D.bin", points);
}

}  // namespace vktex
