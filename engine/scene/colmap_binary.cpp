// COLMAP binary model reader: cameras.bin and images.bin (little-endian).
#include "scene/colmap.h"

#include "core/error.h"
#include "core/log.h"

#include <algorithm>
#include <bit>
#include <climits>
#include <cstring>
#include <fstream>
#include <string>
#include <unordered_map>

namespace vktex {
namespace {

// Smallest possible records, used to reject counts the file cannot hold
// before reserving memory for them.
constexpr uint64_t kMinCameraRecordBytes = 4 + 4 + 8 + 8 + 3 * 8;  // id, model, w, h, 3 params
constexpr uint64_t kMinImageRecordBytes = 4 + 7 * 8 + 4 + 1 + 8;   // id, pose, camera, "\0", count
constexpr uint64_t kPoint2DBytes = 8 + 8 + 8;                      // x, y, point3D_id

// Sequential, bounds-checked little-endian reads. Every failure names the
// file, the byte offset and the record being read.
class BinaryFile {
public:
    explicit BinaryFile(const std::filesystem::path& path) : path_(path), in_(path, std::ios::binary) {
        if (!in_) throw Error(cat("cannot open ", path.string(), " for reading"));
        std::error_code ec;
        size_ = std::filesystem::file_size(path, ec);
        if (ec) throw Error(cat("cannot determine the size of ", path.string(), ": ", ec.message()));
    }

    // Describes the record being read, for error messages.
    void setRecord(std::string record) {
        record_ = std::move(record);
        record_start_ = offset_;
    }

    uint64_t offset() const { return offset_; }
    uint64_t remaining() const { return size_ - offset_; }
    uint64_t size() const { return size_; }

    template <class T>
    T read(const char* field) {
        static_assert(std::is_trivially_copyable_v<T> && (sizeof(T) == 4 || sizeof(T) == 8));
        unsigned char bytes[sizeof(T)];
        readBytes(bytes, sizeof(T), field);
        using U = std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>;
        U value = 0;
        for (size_t i = sizeof(T); i-- > 0;) value = static_cast<U>((value << 8) | bytes[i]);
        return std::bit_cast<T>(value);
    }

    std::string readString(const char* field) {
        std::string s;
        for (;;) {
            unsigned char c = 0;
            readBytes(&c, 1, field);
            if (c == '\0') return s;
            s.push_back(static_cast<char>(c));
        }
    }

    void skip(uint64_t n, const char* field) {
        if (n > remaining()) truncated(field, n);
        in_.seekg(static_cast<std::streamoff>(n), std::ios::cur);
        offset_ += n;
    }

    // Error located at the start of the current record.
    [[noreturn]] void fail(const std::string& message) const {
        throw Error(cat(path_.string(), ": ", record_, " (byte offset ", record_start_, "): ", message));
    }

    // Rejects a count whose records could not fit in the rest of the file.
    void checkCount(uint64_t count, uint64_t min_record_bytes, const char* what) const {
        if (count > remaining() / min_record_bytes)
            throw Error(cat(path_.string(), ": ", record_, ": ", what, " ", count, " at byte offset ",
                            offset_ - sizeof(uint64_t), " needs at least ", min_record_bytes,
                            " bytes each but only ", remaining(), " bytes remain (file is ", size_,
                            " bytes): corrupt or not a COLMAP binary file"));
    }

    std::string path() const { return path_.string(); }

private:
    void readBytes(unsigned char* out, uint64_t n, const char* field) {
        if (n > remaining()) truncated(field, n);
        in_.read(reinterpret_cast<char*>(out), static_cast<std::streamsize>(n));
        if (!in_) throw Error(cat("error reading ", path_.string(), " at byte offset ", offset_));
        offset_ += n;
    }

    [[noreturn]] void truncated(const char* field, uint64_t n) const {
        throw Error(cat(path_.string(), ": truncated at byte offset ", offset_, ": ", field, " of ", record_,
                        " (starting at byte offset ", record_start_, ") needs ", n, " bytes but only ",
                        remaining(), " remain (file is ", size_, " bytes)"));
    }

    std::filesystem::path path_;
    std::ifstream in_;
    uint64_t size_ = 0;
    uint64_t offset_ = 0;
    std::string record_ = "header";
    uint64_t record_start_ = 0;
};

void warnTrailing(const BinaryFile& file) {
    if (file.remaining() > 0)
        log::warn(cat(file.path(), ": ignoring ", file.remaining(), " bytes after the last record (byte offset ",
                      file.offset(), ")"));
}

void readCameras(const std::filesystem::path& path, ColmapModel& model) {
    BinaryFile file(path);
    const uint64_t count = file.read<uint64_t>("camera count");
    file.checkCount(count, kMinCameraRecordBytes, "camera count");
    model.cameras.reserve(count);
    std::unordered_map<uint32_t, uint64_t> first_record;
    for (uint64_t i = 0; i < count; ++i) {
        file.setRecord(cat("camera record ", i + 1, " of ", count));
        Camera cam;
        cam.id = file.read<uint32_t>("CAMERA_ID");
        const int32_t model_id = file.read<int32_t>("model_id");
        const uint64_t width = file.read<uint64_t>("width");
        const uint64_t height = file.read<uint64_t>("height");
        try {
            cam.model = cameraModelFromColmapId(model_id);
        } catch (const Error& e) {
            file.fail(cat("camera ", cam.id, ": ", e.what()));
        }
        if (width == 0 || height == 0 || width > INT_MAX || height > INT_MAX)
            file.fail(cat("camera ", cam.id, ": expected width and height in 1..", INT_MAX, ", got ", width,
                          "x", height));
        cam.width = static_cast<int>(width);
        cam.height = static_cast<int>(height);
        cam.params.resize(paramCount(cam.model));
        for (double& p : cam.params) p = file.read<double>("camera parameter");
        try {
            cam.validate();
        } catch (const Error& e) {
            file.fail(cat("camera ", cam.id, ": ", e.what()));
        }
        const auto [it, inserted] = first_record.emplace(cam.id, i + 1);
        if (!inserted) file.fail(cat("duplicate CAMERA_ID ", cam.id, " (first in record ", it->second, ")"));
        model.cameras.push_back(std::move(cam));
    }
    warnTrailing(file);
    std::sort(model.cameras.begin(), model.cameras.end(),
              [](const Camera& a, const Camera& b) { return a.id < b.id; });
}

void readImages(const std::filesystem::path& path, const std::string& cameras_name, ColmapModel& model) {
    BinaryFile file(path);
    const uint64_t count = file.read<uint64_t>("image count");
    file.checkCount(count, kMinImageRecordBytes, "image count");
    model.images.reserve(count);
    std::unordered_map<uint32_t, uint64_t> first_record;
    std::unordered_map<std::string, uint64_t> first_name;
    for (uint64_t i = 0; i < count; ++i) {
        file.setRecord(cat("image record ", i + 1, " of ", count));
        ColmapImage image;
        image.id = file.read<uint32_t>("IMAGE_ID");
        double v[7];
        const char* names[] = {"QW", "QX", "QY", "QZ", "TX", "TY", "TZ"};
        for (size_t k = 0; k < 7; ++k) v[k] = file.read<double>(names[k]);
        image.camera_id = file.read<uint32_t>("CAMERA_ID");
        image.name = file.readString("NUL-terminated NAME");
        const uint64_t points = file.read<uint64_t>("num_points2D");
        file.checkCount(points, kPoint2DBytes, "num_points2D");
        file.skip(points * kPoint2DBytes, "POINTS2D");

        try {
            image.pose = Pose::fromColmap(v[0], v[1], v[2], v[3], {v[4], v[5], v[6]});
        } catch (const Error& e) {
            file.fail(cat("image ", image.id, ": ", e.what()));
        }
        if (image.name.empty()) file.fail(cat("image ", image.id, " has an empty NAME"));
        if (!model.findCamera(image.camera_id))
            file.fail(cat("image ", image.id, " references CAMERA_ID ", image.camera_id, ", which ",
                          cameras_name, " does not define"));
        const auto [it, inserted] = first_record.emplace(image.id, i + 1);
        if (!inserted) file.fail(cat("duplicate IMAGE_ID ", image.id, " (first in record ", it->second, ")"));
        // One photo with two poses would be projected from both.
        const auto [named, fresh] = first_name.emplace(image.name, i + 1);
        if (!fresh)
            file.fail(cat("image ", image.id, " names the photo '", image.name, "' that record ", named->second,
                          " already gave a pose"));
        model.images.push_back(std::move(image));
    }
    warnTrailing(file);
}

}  // namespace

ColmapModel readColmapBinary(const std::filesystem::path& dir) {
    ColmapModel model;
    const std::filesystem::path cameras = dir / "cameras.bin";
    readCameras(cameras, model);
    readImages(dir / "images.bin", cameras.string(), model);
    return model;
}

}  // namespace vktex
