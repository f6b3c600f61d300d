// COLMAP text model reader: cameras.txt and images.txt.
#include "scene/colmap.h"

#include "core/error.h"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cstdint>
#include <cmath>
#include <fstream>
#include <string_view>
#include <string>
#include <unordered_map>

namespace vktex {
namespace {

constexpr std::string_view kWhitespace = " \t\r\v\f";
constexpr size_t kImageFields = 10;  // IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME
constexpr size_t kCameraFixedFields = 4;  // CAMERA_ID MODEL WIDTH HEIGHT
constexpr size_t kPoint2DFields = 3;      // X Y POINT3D_ID

std::string_view trim(std::string_view s) {
    const size_t begin = s.find_first_not_of(kWhitespace);
    if (begin == std::string_view::npos) return {};
    return s.substr(begin, s.find_last_not_of(kWhitespace) - begin + 1);
}

// Splits off up to max_fields whitespace-separated fields; rest receives the
// trimmed remainder of the line after them.
std::vector<std::string_view> split(std::string_view line, size_t max_fields, std::string_view* rest) {
    std::vector<std::string_view> fields;
    size_t pos = 0;
    while (fields.size() < max_fields) {
        const size_t begin = line.find_first_not_of(kWhitespace, pos);
        if (begin == std::string_view::npos) {
            pos = line.size();
            break;
        }
        const size_t end = std::min(line.find_first_of(kWhitespace, begin), line.size());
        fields.push_back(line.substr(begin, end - begin));
        pos = end;
    }
    if (rest) *rest = trim(line.substr(pos));
    return fields;
}

bool isSkippable(std::string_view line) {
    const std::string_view t = trim(line);
    return t.empty() || t.front() == '#';
}

// One text file read line by line, with the "file:line" of the current line.
class TextFile {
public:
    explicit TextFile(const std::filesystem::path& path) : path_(path), in_(path, std::ios::binary) {
        if (!in_) throw Error(cat("cannot open ", path.string(), " for reading"));
    }

    bool next(std::string& line) {
        if (!std::getline(in_, line)) {
            if (in_.bad()) throw Error(cat("error reading ", path_.string(), " after line ", line_));
            return false;
        }
        ++line_;
        return true;
    }

    // Next line that is neither blank nor a comment.
    bool nextData(std::string& line) {
        while (next(line))
            if (!isSkippable(line)) return true;
        return false;
    }

    int line() const { return line_; }
    std::string where() const { return cat(path_.string(), ":", line_); }

private:
    std::filesystem::path path_;
    std::ifstream in_;
    int line_ = 0;
};

// Runs f, prefixing any Error it throws with "file:line: ".
template <class F>
auto located(const TextFile& file, F&& f) {
    try {
        return f();
    } catch (const Error& e) {
        throw Error(cat(file.where(), ": ", e.what()));
    }
}

uint32_t parseId(const TextFile& file, std::string_view field, const char* what) {
    uint64_t value = 0;
    const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
    if (ec != std::errc() || end != field.data() + field.size() || value > UINT32_MAX)
        throw Error(cat(file.where(), ": expected ", what, " as an unsigned 32-bit integer, got '",
                        field, "'"));
    return static_cast<uint32_t>(value);
}

int parseSize(const TextFile& file, std::string_view field, const char* what) {
    int64_t value = 0;
    const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
    if (ec != std::errc() || end != field.data() + field.size() || value <= 0 || value > INT_MAX)
        throw Error(cat(file.where(), ": expected ", what, " as a positive integer, got '", field, "'"));
    return static_cast<int>(value);
}

double parseNumber(const TextFile& file, std::string_view field, std::string_view what) {
    double value = 0;
    const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
    if (ec != std::errc() || end != field.data() + field.size())
        throw Error(cat(file.where(), ": expected ", what, " as a number, got '", field, "'"));
    if (!std::isfinite(value))
        throw Error(cat(file.where(), ": expected ", what, " as a finite number, got '", field, "'"));
    return value;
}

Camera parseCamera(const TextFile& file, std::string_view line) {
    const std::vector<std::string_view> f = split(line, SIZE_MAX, nullptr);
    if (f.size() < kCameraFixedFields)
        throw Error(cat(file.where(), ": expected at least ", kCameraFixedFields,
                        " fields (CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]), got ", f.size()));
    Camera cam;
    cam.id = parseId(file, f[0], "CAMERA_ID");
    cam.model = located(file, [&] { return parseCameraModel(f[1]); });
    cam.width = parseSize(file, f[2], "WIDTH");
    cam.height = parseSize(file, f[3], "HEIGHT");
    const size_t given = f.size() - kCameraFixedFields;
    if (given != paramCount(cam.model))
        throw Error(cat(file.where(), ": ", cameraModelName(cam.model), " expects ",
                        paramCount(cam.model), " parameters (", cameraParamNames(cam.model), "), got ",
                        given));
    std::string_view names = cameraParamNames(cam.model);
    for (size_t i = kCameraFixedFields; i < f.size(); ++i) {
        const size_t end = std::min(names.find(' '), names.size());
        cam.params.push_back(parseNumber(file, f[i], cat("parameter ", names.substr(0, end))));
        names.remove_prefix(std::min(end + 1, names.size()));
    }
    located(file, [&] { cam.validate(); });
    return cam;
}

void readCameras(const std::filesystem::path& path, ColmapModel& model) {
    TextFile file(path);
    std::unordered_map<uint32_t, int> first_line;
    std::string line;
    while (file.nextData(line)) {
        Camera cam = parseCamera(file, line);
        const auto [it, inserted] = first_line.emplace(cam.id, file.line());
        if (!inserted)
            throw Error(cat(file.where(), ": duplicate CAMERA_ID ", cam.id, " (first defined on line ",
                            it->second, ")"));
        model.cameras.push_back(std::move(cam));
    }
    std::sort(model.cameras.begin(), model.cameras.end(),
              [](const Camera& a, const Camera& b) { return a.id < b.id; });
}

ColmapImage parseImage(const TextFile& file, std::string_view line, const ColmapModel& model,
                       const std::string& cameras_name) {
    std::string_view rest;
    const std::vector<std::string_view> f = split(line, kImageFields - 1, &rest);
    const size_t got = f.size() + (rest.empty() ? 0 : 1);
    if (got != kImageFields)
        throw Error(cat(file.where(), ": expected ", kImageFields,
                        " fields (IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME), got ", got));
    ColmapImage image;
    image.id = parseId(file, f[0], "IMAGE_ID");
    const char* names[] = {"QW", "QX", "QY", "QZ", "TX", "TY", "TZ"};
    double v[7];
    for (size_t i = 0; i < 7; ++i) v[i] = parseNumber(file, f[i + 1], names[i]);
    image.pose = located(file, [&] { return Pose::fromColmap(v[0], v[1], v[2], v[3], {v[4], v[5], v[6]}); });
    image.camera_id = parseId(file, f[8], "CAMERA_ID");
    if (!model.findCamera(image.camera_id))
        throw Error(cat(file.where(), ": image ", image.id, " references CAMERA_ID ", image.camera_id,
                        ", which ", cameras_name, " does not define"));
    image.name = std::string(rest);
    return image;
}

template <class T>
bool parsesAs(std::string_view field) {
    T value{};
    const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
    return ec == std::errc() && end == field.data() + field.size();
}

// The observations are not kept, but the line is checked to be X Y
// POINT3D_ID triples with an integer id: that catches a missing POINTS2D line
// (the next image line would be taken for it, and its QX is not an integer).
void checkPointsLine(const TextFile& file, std::string_view line, uint32_t image_id, int image_line) {
    const std::vector<std::string_view> f = split(line, SIZE_MAX, nullptr);
    const std::string expected = cat(file.where(), ": expected the POINTS2D line of image ", image_id, " (line ",
                                     image_line, ") as X Y POINT3D_ID triples, got ");
    const char* hint = " (is the line after an image line missing?)";
    if (f.size() % kPoint2DFields != 0) throw Error(cat(expected, f.size(), " fields", hint));
    for (size_t i = 0; i < f.size(); ++i) {
        const bool is_id = i % kPoint2DFields == kPoint2DFields - 1;
        if (is_id ? !parsesAs<int64_t>(f[i]) : !parsesAs<double>(f[i]))
            throw Error(cat(expected, "'", f[i], "' as field ", i + 1, " (", is_id ? "POINT3D_ID" : "coordinate",
                            ")", hint));
    }
}

void readImages(const std::filesystem::path& path, const std::string& cameras_name, ColmapModel& model) {
    TextFile file(path);
    std::unordered_map<uint32_t, int> first_line;
    std::unordered_map<std::string, int> first_name;
    std::string line;
    while (file.nextData(line)) {
        ColmapImage image = parseImage(file, line, model, cameras_name);
        const auto [it, inserted] = first_line.emplace(image.id, file.line());
        if (!inserted)
            throw Error(cat(file.where(), ": duplicate IMAGE_ID ", image.id, " (first defined on line ",
                            it->second, ")"));
        // One photo with two poses would be projected from both.
        const auto [named, fresh] = first_name.emplace(image.name, file.line());
        if (!fresh)
            throw Error(cat(file.where(), ": image ", image.id, " names the photo '", image.name,
                            "' that line ", named->second, " already gave a pose"));
        const int image_line = file.line();
        // The POINTS2D line follows unconditionally, even when it is empty.
        if (file.next(line)) checkPointsLine(file, line, image.id, image_line);
        model.images.push_back(std::move(image));
    }
}

}  // namespace

ColmapModel readColmapText(const std::filesystem::path& dir) {
    ColmapModel model;
    const std::filesystem::path cameras = dir / "cameras.txt";
    readCameras(cameras, model);
    readImages(dir / "images.txt", cameras.string(), model);
    return model;
}

}  // namespace vktex
