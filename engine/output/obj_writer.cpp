// Wavefront OBJ + MTL + page images. Numbers are formatted with std::to_chars
// into a chunk that is flushed to the stream as it fills: models have millions
// of vertices, and per-number iostream formatting would dominate the write.
#include "output/obj_writer.h"

#include <algorithm>
#include <cctype>
#include <cfloat>
#include <cmath>
#include <charconv>
#include <cstring>
#include <string>
#include <system_error>
#include <vector>

#include "core/error.h"
#include "output/atomic_file.h"
#include "output/page_images.h"

namespace vktex {
namespace {

// Output is gathered in chunks of about this size before each stream write.
constexpr size_t kChunkBytes = size_t{1} << 20;
// Decimals when every position sits at the origin (no float spacing to match).
constexpr int kMaxPositionDecimals = 15;
// Room for the longest line formatted here: "v" and three fixed-point doubles
// of up to 309 integer digits (the largest double), sign, point and decimals.
constexpr size_t kMaxLineBytes = 1024;
static_assert(kMaxLineBytes >= 2 + 3 * (1 + 1 + 309 + 1 + kMaxPositionDecimals) + 1);

class ChunkedText {
public:
    explicit ChunkedText(std::ostream& out) : out_(out) { text_.reserve(kChunkBytes + kMaxLineBytes); }
    void append(const char* text, size_t n) {
        text_.append(text, n);
        if (text_.size() >= kChunkBytes) flush();
    }
    void raw(const std::string& s) { append(s.data(), s.size()); }
    void flush() {
        out_.write(text_.data(), static_cast<std::streamsize>(text_.size()));
        text_.clear();
    }

private:
    std::ostream& out_;
    std::string text_;
};

// One line of numbers, formatted with std::to_chars (locale-independent).
// kMaxLineBytes bounds every line built here, so no conversion can run out of room.
class Line {
public:
    explicit Line(const char* keyword) { word(keyword); }
    void word(const char* w) {
        const size_t n = std::strlen(w);
        std::memcpy(end_, w, n);
        end_ += n;
    }
    // The shortest text that reads back as the same float.
    void shortest(float v) {
        *end_++ = ' ';
        end_ = std::to_chars(end_, buf_ + sizeof buf_, v).ptr;
    }
    // Fixed point with `decimals`, trailing zeros dropped ("300.125", "5400000").
    void fixed(double v, int decimals) {
        *end_++ = ' ';
        char* start = end_;
        end_ = std::to_chars(end_, buf_ + sizeof buf_, v, std::chars_format::fixed, decimals).ptr;
        if (std::memchr(start, '.', size_t(end_ - start)) == nullptr) return;
        while (end_[-1] == '0') --end_;
        if (end_[-1] == '.') --end_;
    }
    void index(uint32_t v) { end_ = std::to_chars(end_, buf_ + sizeof buf_, v).ptr; }
    void appendTo(ChunkedText& text) {
        *end_++ = '\n';
        text.append(buf_, size_t(end_ - buf_));
    }

private:
    char buf_[kMaxLineBytes];
    char* end_ = buf_;
};

// Decimals that resolve half the float spacing of the largest relative
// coordinate: the absolute values (origin + position, in double) keep all the
// precision the float data has without printing 17 noisy digits. 9 significant
// digits would not do: at a UTM northing of 5400000 m they stop at centimetres.
int positionDecimals(const TexturedModel& model) {
    float largest = 0.0f;
    for (const glm::vec3& p : model.positions)
        largest = std::max({largest, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    if (largest == 0.0f) return kMaxPositionDecimals;
    const double halfSpacing = double(largest) * double(FLT_EPSILON) / 2.0;
    return std::clamp(static_cast<int>(std::ceil(-std::log10(halfSpacing))), 0, kMaxPositionDecimals);
}

// A comment line must stay one line whatever the generator string holds.
std::string oneLine(std::string s) {
    std::replace_if(s.begin(), s.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
    return s;
}

std::string materialName(size_t page) { return cat("page", page); }

void writeMtl(std::ostream& out, const TexturedModel& model, const std::vector<std::string>& imageNames) {
    ChunkedText text(out);
    text.raw(cat("# ", oneLine(model.generator), "\n"));
    for (size_t k = 0; k < imageNames.size(); ++k) {
        // Full ambient and diffuse, no specular, illumination model 1: the page
        // already holds the photographed lighting.
        text.raw(cat("\nnewmtl ", materialName(k), "\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nd 1\nillum 1\nmap_Kd ",
                     imageNames[k], "\n"));
    }
    text.flush();
}

void writeObjText(std::ostream& out, const TexturedModel& model, const std::string& mtlName,
                  const std::string& objectName) {
    ChunkedText text(out);
    const glm::dvec3& o = model.origin;
    text.raw(cat("# ", oneLine(model.generator), "\n# ", model.positions.size(), " vertices; world frame, "
                 "absolute coordinates (local origin ", o.x, " ", o.y, " ", o.z, ")\nmtllib ", mtlName,
                 "\no ", objectName, "\n"));
    const int decimals = positionDecimals(model);
    for (const glm::vec3& p : model.positions) {
        Line line("v");
        line.fixed(o.x + double(p.x), decimals);
        line.fixed(o.y + double(p.y), decimals);
        line.fixed(o.z + double(p.z), decimals);
        line.appendTo(text);
    }
    // OBJ's v grows upwards, the model's downwards. 1 - v in float is exact
    // for v >= 0.5 and within 2^-25 below: far under a texel of any page.
    for (const glm::vec2& uv : model.uvs) {
        Line line("vt");
        line.shortest(uv.x);
        line.shortest(1.0f - uv.y);
        line.appendTo(text);
    }
    for (const glm::vec3& n : model.normals) {
        Line line("vn");
        line.shortest(n.x);
        line.shortest(n.y);
        line.shortest(n.z);
        line.appendTo(text);
    }
    for (const TexturedModel::Primitive& prim : model.primitives) {
        if (prim.indices.empty()) continue;
        text.raw(cat("usemtl ", materialName(prim.page), "\n"));
        for (size_t t = 0; t + 2 < prim.indices.size(); t += 3) {
            // OBJ indices are 1-based; position, uv and normal share the vertex index.
            Line line("f");
            for (size_t k = 0; k < 3; ++k) {
                const uint32_t v = prim.indices[t + k] + 1u;
                line.word(" ");
                line.index(v);
                line.word("/");
                line.index(v);
                line.word("/");
                line.index(v);
            }
            line.appendTo(text);
        }
    }
    text.flush();
}

bool hasObjExtension(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".obj";
}

}  // namespace

void writeObj(const std::filesystem::path& path, const TexturedModel& model, const ModelWriteOptions& options) {
    const std::string file = path.string();
    try {
        validateTexturedModel(model);
    } catch (const Error& e) {
        throw Error(cat(file, ": cannot write an invalid model: ", e.what()));
    }
    // The companions are named after the OBJ; another extension could make the
    // OBJ's own name collide with the MTL's.
    if (!hasObjExtension(path)) throw Error(cat(file, ": expected a file name ending in .obj"));
    const std::filesystem::path dir = path.parent_path();
    std::error_code ec;
    if (!std::filesystem::is_directory(dir.empty() ? "." : dir, ec))
        throw Error(cat(file, ": cannot write: ", dir.string(), " is not an existing directory"));

    const std::string name = path.stem().string();
    const std::string mtlName = name + ".mtl";
    std::vector<std::string> imageNames;
    for (size_t k = 0; k < model.pages.size(); ++k)
        imageNames.push_back(cat(name, "_page", k, detail::pageExtension(options.format)));

    std::vector<std::vector<unsigned char>> encoded;
    try {
        encoded = detail::encodePages(model.pages, options);
    } catch (const Error& e) {
        throw Error(cat(file, ": ", e.what()));
    }

    std::vector<std::filesystem::path> written;
    try {
        for (size_t k = 0; k < encoded.size(); ++k) {
            const std::filesystem::path image = dir / imageNames[k];
            writeFileAtomically(image, [&](std::ostream& out) {
                out.write(reinterpret_cast<const char*>(encoded[k].data()),
                          static_cast<std::streamsize>(encoded[k].size()));
            });
            written.push_back(image);
            encoded[k] = {};  // release each page's bytes once on disk
        }
        writeFileAtomically(dir / mtlName, [&](std::ostream& out) { writeMtl(out, model, imageNames); });
        written.push_back(dir / mtlName);
        writeFileAtomically(path, [&](std::ostream& out) { writeObjText(out, model, mtlName, name); });
    } catch (...) {
        for (const std::filesystem::path& f : written) {
            std::error_code ignored;
            std::filesystem::remove(f, ignored);
        }
        throw;
    }
}

}  // namespace vktex
