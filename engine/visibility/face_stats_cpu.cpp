#include "visibility/face_stats_cpu.h"

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstring>

#include "core/error.h"
#include "face_stats_shared.h"
#include "visibility_shared.h"

namespace vktex {
namespace {

using shader::vec2;
using shader::vec3;

// 16-bit samples to 8 bits, rounded to nearest: v * 255 / 65535.
constexpr uint32_t k16BitMax = 65535;
constexpr uint32_t k8BitMax = 255;

size_t pixelCount(const Photo& photo) {
    if (photo.width <= 0 || photo.height <= 0)
        throw Error(cat("photo statistics: expected a photo of positive size, got ", photo.width, "x", photo.height));
    return static_cast<size_t>(photo.width) * static_cast<size_t>(photo.height);
}

// Everything the per-pixel arithmetic reads, on the host.
struct Frame {
    const std::vector<uint32_t>& texels;
    const std::vector<float>& gradient;
    uint32_t width, height;
};

struct Sample {
    float gmi, cos, r, g, b;
};

Sample sampleAt(const Frame& photo, vec2 pos, vec3 unit_normal, vec3 ray) {
    const shader::BilinearTaps t = shader::bilinearTaps(pos, photo.width, photo.height);
    const vec3 colour = shader::bilerpRgb8(photo.texels[t.i00], photo.texels[t.i10], photo.texels[t.i01],
                                           photo.texels[t.i11], t.tx, t.ty);
    const float g = shader::bilerp(photo.gradient[t.i00], photo.gradient[t.i10], photo.gradient[t.i01],
                                   photo.gradient[t.i11], t.tx, t.ty);
    return {g, shader::viewCosine(unit_normal, ray), colour.x, colour.y, colour.z};
}

void add(FaceStatsSums& sums, uint32_t face, const Sample& s) {
    sums.gmi[face] += shader::toFixed(s.gmi);
    sums.cos[face] += shader::toFixed(s.cos);
    sums.r[face] += shader::toFixed(s.r);
    sums.g[face] += shader::toFixed(s.g);
    sums.b[face] += shader::toFixed(s.b);
}

std::vector<vec3> cameraSpaceVertices(const RasterMesh& mesh, const RasterView& view) {
    std::vector<vec3> out(mesh.positions.size());
    for (size_t i = 0; i < out.size(); ++i)
        out[i] = shader::toCameraSpace(vec3(mesh.positions[i]), view.rotation_rows[0], view.rotation_rows[1],
                                       view.rotation_rows[2], view.translation);
    return out;
}

}  // namespace

void packPhotoRgba8(const Photo& photo, std::span<uint32_t> out) {
    const size_t pixels = pixelCount(photo);
    if (out.size() != pixels)
        throw Error(cat("photo statistics: expected room for ", pixels, " texels of a ", photo.width, "x",
                        photo.height, " photo, got ", out.size()));
    if (photo.bits == 8) {
        if (photo.rgba8.size() != 4 * pixels)
            throw Error(cat("photo statistics: expected ", 4 * pixels, " 8-bit samples for a ", photo.width, "x",
                            photo.height, " RGBA photo, got ", photo.rgba8.size()));
        // On a little-endian host the interleaved R, G, B, A bytes already are
        // the packed texels (R in the low byte): one copy, no per-pixel loop.
        if constexpr (std::endian::native == std::endian::little) {
            if (pixels > 0) std::memcpy(out.data(), photo.rgba8.data(), 4 * pixels);
        } else {
            for (size_t i = 0; i < pixels; ++i) {
                const uint8_t* p = &photo.rgba8[4 * i];
                out[i] = uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
            }
        }
    } else if (photo.bits == 16) {
        if (photo.rgba16.size() != 4 * pixels)
            throw Error(cat("photo statistics: expected ", 4 * pixels, " 16-bit samples for a ", photo.width, "x",
                            photo.height, " RGBA photo, got ", photo.rgba16.size()));
        for (size_t i = 0; i < pixels; ++i) {
            uint32_t texel = 0;
            for (size_t c = 0; c < 4; ++c) {
                const uint32_t v = (uint32_t{photo.rgba16[4 * i + c]} * k8BitMax + k16BitMax / 2) / k16BitMax;
                texel |= v << (8 * c);
            }
            out[i] = texel;
        }
    } else {
        throw Error(cat("photo statistics: expected an 8- or 16-bit photo, got ", photo.bits, " bits"));
    }
}

std::vector<uint32_t> packPhotoRgba8(const Photo& photo) {
    std::vector<uint32_t> out(pixelCount(photo));
    packPhotoRgba8(photo, out);
    return out;
}

uint64_t packedPhotoBytes(const Photo& photo, uint64_t max_storage_buffer_range, const char* stage) {
    const uint64_t bytes = uint64_t(photo.width) * uint64_t(photo.height) * sizeof(uint32_t);
    if (bytes > max_storage_buffer_range)
        throw Error(cat(stage, ": a ", photo.width, "x", photo.height, " photo needs ", bytes,
                        " bytes in one storage buffer, more than this device's maxStorageBufferRange of ",
                        max_storage_buffer_range, " bytes (", max_storage_buffer_range / sizeof(uint32_t),
                        " pixels); downscale the photos"));
    return bytes;
}

void photoGradientCpu(const Photo& photo, std::vector<float>& out) {
    const std::vector<uint32_t> packed = photo.bits == 8 ? std::vector<uint32_t>() : packPhotoRgba8(photo);
    const size_t pixels = pixelCount(photo);
    if (photo.bits == 8 && photo.rgba8.size() != 4 * pixels)
        throw Error(cat("photo statistics: expected ", 4 * pixels, " 8-bit samples for a ", photo.width, "x",
                        photo.height, " RGBA photo, got ", photo.rgba8.size()));
    const size_t w = static_cast<size_t>(photo.width);
    const int h = photo.height;
    out.resize(pixels);
    if (pixels == 0) return;
    // Luminance of one row, from the packed texels (R in the low byte), as
    // the shader computes it.
    auto luminanceRow = [&](int y, std::vector<float>& row) {
        const size_t first = static_cast<size_t>(y) * w;
        if (photo.bits != 8) {
            for (size_t x = 0; x < w; ++x) row[x] = shader::luminance8(packed[first + x]);
            return;
        }
        const uint8_t* p = photo.rgba8.data() + 4 * first;
        for (size_t x = 0; x < w; ++x)
            row[x] = shader::luminance8(uint32_t{p[4 * x]} | uint32_t{p[4 * x + 1]} << 8 | uint32_t{p[4 * x + 2]} << 16);
    };
    // Three rows of luminance slide down the photo; edges clamp.
    std::vector<float> above(w), centre(w), below(w);
    luminanceRow(0, centre);
    above = centre;
    for (int y = 0; y < h; ++y) {
        if (y + 1 < h)
            luminanceRow(y + 1, below);
        else
            below = centre;
        float* row_out = out.data() + static_cast<size_t>(y) * w;
        auto clamped = [&](size_t x) {
            const size_t l = x == 0 ? 0 : x - 1, r = x + 1 < w ? x + 1 : w - 1;
            row_out[x] = shader::sobelMagnitude(glm::vec3(above[l], above[x], above[r]),
                                                glm::vec3(centre[l], centre[x], centre[r]),
                                                glm::vec3(below[l], below[x], below[r]));
        };
        clamped(0);
        // Interior columns: sobelMagnitude's arithmetic written out on plain
        // floats, in its order, so the compiler vectorizes it (same values:
        // no contraction in this module, and this file does not set errno
        // for sqrt, see engine/CMakeLists.txt).
        const float* a = above.data();
        const float* c = centre.data();
        const float* b = below.data();
        for (size_t x = 1; x + 1 < w; ++x) {
            const float gx = (a[x + 1] + 2.0f * c[x + 1] + b[x + 1]) - (a[x - 1] + 2.0f * c[x - 1] + b[x - 1]);
            const float gy = (b[x - 1] + 2.0f * b[x] + b[x + 1]) - (a[x - 1] + 2.0f * a[x] + a[x + 1]);
            row_out[x] = std::sqrt(gx * gx + gy * gy) * shader::kSobelNormalization;
        }
        if (w > 1) clamped(w - 1);
        std::swap(above, centre);
        std::swap(centre, below);
    }
}

std::vector<float> photoGradientCpu(const Photo& photo) {
    std::vector<float> out;
    photoGradientCpu(photo, out);
    return out;
}

void checkPhotoMatchesCamera(const Photo& photo, const Camera& camera) {
    if (photo.width != camera.width || photo.height != camera.height)
        throw Error(cat("photo statistics: the photo is ", photo.width, "x", photo.height, " but camera ", camera.id,
                        " expects ", camera.width, "x", camera.height));
}

shader::CameraModelGpu cameraModelGpu(const Camera& camera, const IdealFrame& frame) {
    camera.validate();
    if (!(frame.fx > 0.0 && frame.fy > 0.0))
        throw Error(cat("photo statistics: expected positive ideal-frame focal lengths, got ", frame.fx, ", ",
                        frame.fy));
    const std::vector<double>& p = camera.params;
    double k1 = 0, k2 = 0, k3 = 0, k4 = 0, k5 = 0, k6 = 0, p1 = 0, p2 = 0;
    switch (camera.model) {
        case CameraModel::SimplePinhole:
        case CameraModel::Pinhole: break;
        case CameraModel::SimpleRadial: k1 = p[3]; break;
        case CameraModel::Radial:
            k1 = p[3];
            k2 = p[4];
            break;
        case CameraModel::FullOpenCV:
            k3 = p[8];
            k4 = p[9];
            k5 = p[10];
            k6 = p[11];
            [[fallthrough]];
        case CameraModel::OpenCV:
            k1 = p[4];
            k2 = p[5];
            p1 = p[6];
            p2 = p[7];
            break;
    }
    auto f = [](double v) { return static_cast<float>(v); };
    shader::CameraModelGpu out{};
    out.ideal = {f(1.0 / frame.fx), f(1.0 / frame.fy), f(frame.cx), f(frame.cy)};
    out.photo = {f(camera.fx()), f(camera.fy()), f(camera.cx()), f(camera.cy())};
    out.radial = {f(k1), f(k2), f(k3), f(k4)};
    out.rational = {f(k5), f(k6), f(p1), f(p2)};
    return out;
}

float subpixelRelativeTolerance(const IdealFrame& frame) {
    return static_cast<float>(kSubpixelDepthTolerance / (0.5 * (frame.fx + frame.fy)));
}

FaceStatsSums::FaceStatsSums(size_t face_count)
    : gmi(face_count), cos(face_count), r(face_count), g(face_count), b(face_count), visible(face_count),
      subpixel(face_count) {}

std::vector<FaceViewStats> compactFaceStats(const FaceStatsSums& sums, const std::vector<FaceRaster>& faces,
                                            uint32_t photo_index) {
    const size_t count = sums.visible.size();
    if (faces.size() != count)
        throw Error(cat("photo statistics: expected the FaceRaster of each of the ", count, " faces, got ",
                        faces.size()));
    const double scale = 1.0 / static_cast<double>(shader::kFixedScale);
    size_t seen = 0;
    // The centroid test only speaks for faces too small to win a pixel: a
    // larger face that wins none is hidden (or a sliver between pixel
    // centres), however close its centroid lies to the surface in front.
    auto isSubpixel = [&](size_t f) {
        return sums.visible[f] == 0 && sums.subpixel[f] != 0 && faces[f].projected_area < kSubpixelMaxArea;
    };
    for (size_t f = 0; f < count; ++f) seen += (sums.visible[f] != 0 || isSubpixel(f)) ? 1 : 0;
    std::vector<FaceViewStats> out;
    out.reserve(seen);  // one allocation: growing by push_back page-faults heavily on big meshes
    for (size_t f = 0; f < count; ++f) {
        const uint32_t visible = sums.visible[f];
        const bool subpixel = isSubpixel(f);
        if (visible == 0 && !subpixel) continue;
        const double samples = subpixel ? 1.0 : static_cast<double>(visible);  // a sub-pixel face: one sample
        FaceViewStats s;
        s.face = static_cast<uint32_t>(f);
        s.photo = photo_index;
        s.visible_pixels = visible;
        s.projected_area = faces[f].projected_area;
        s.visible_fraction =
            s.projected_area > 0.0f ? static_cast<float>(std::min(1.0, samples / double{s.projected_area})) : 1.0f;
        s.mean_cos = static_cast<float>(static_cast<double>(sums.cos[f]) * scale / samples);
        s.gmi = static_cast<double>(sums.gmi[f]) * scale;
        s.mean_colour = glm::vec3(glm::dvec3(static_cast<double>(sums.r[f]), static_cast<double>(sums.g[f]),
                                             static_cast<double>(sums.b[f])) *
                                  (scale / samples));
        s.subpixel = subpixel;
        s.back_facing = faces[f].back_facing;
        out.push_back(s);
    }
    return out;
}

std::vector<FaceViewStats> faceStatsCpu(const RasterMesh& mesh, const RasterView& view,
                                        const VisibilityBuffer& buffer, const std::vector<FaceRaster>& faces,
                                        const Photo& photo, const Camera& camera, uint32_t photo_index,
                                        int band_rows) {
    checkPhotoMatchesCamera(photo, camera);
    const IdealFrame& frame = view.frame;
    if (buffer.width != frame.width || buffer.height != frame.height ||
        buffer.keys.size() != static_cast<size_t>(frame.width) * static_cast<size_t>(frame.height))
        throw Error(cat("photo statistics: expected a ", frame.width, "x", frame.height,
                        " visibility buffer (the ideal frame), got ", buffer.width, "x", buffer.height, " with ",
                        buffer.keys.size(), " keys"));
    const uint32_t face_count = mesh.faceCount();
    if (faces.size() != face_count)
        throw Error(cat("photo statistics: expected the FaceRaster of each of the ", face_count, " faces, got ",
                        faces.size()));
    for (size_t i = 0; i < mesh.indices.size(); ++i)
        if (mesh.indices[i] >= mesh.positions.size())
            throw Error(cat("photo statistics: face ", i / 3, " corner ", i % 3, " names vertex ", mesh.indices[i],
                            " of ", mesh.positions.size()));

    const std::vector<uint32_t> texels = packPhotoRgba8(photo);
    const std::vector<float> gradient = photoGradientCpu(photo);
    const Frame data{texels, gradient, static_cast<uint32_t>(photo.width), static_cast<uint32_t>(photo.height)};
    const shader::CameraModelGpu cam = cameraModelGpu(camera, frame);
    const std::vector<vec3> vertices = cameraSpaceVertices(mesh, view);
    auto corner = [&](uint32_t f, uint32_t k) { return vertices[mesh.indices[3 * size_t{f} + k]]; };

    const float tolerance = subpixelRelativeTolerance(frame);
    FaceStatsSums sums(face_count);
    for (int y = 0; y < frame.height; ++y) {
        const float py = static_cast<float>(y) + 0.5f;
        uint32_t current = VisibilityBuffer::kNoFace;
        vec3 normal(0.0f);
        for (int x = 0; x < frame.width; ++x) {
            const uint64_t key = buffer.key(x, y);
            const uint32_t face = shader::keyFace(key);
            if (key == VisibilityBuffer::kEmptyKey || face >= face_count) continue;
            if (face != current) {
                current = face;
                normal = shader::faceNormal(corner(face, 0), corner(face, 1), corner(face, 2));
            }
            const vec2 ideal = shader::idealPixelToNormalized(cam, vec2(static_cast<float>(x) + 0.5f, py));
            const vec2 pos = shader::normalizedToPhotoPixel(cam, ideal);
            if (!shader::insidePhoto(pos, data.width, data.height)) continue;
            if (shader::maskedTexel(data.texels[shader::nearestTexel(pos, data.width)])) continue;
            Sample sample = sampleAt(data, pos, normal, vec3(ideal, 1.0f));
            // The GPU sees one band at a time: rows outside y's band count as
            // the same surface (shader::sameSurface).
            const int band_first = band_rows > 0 ? y - y % band_rows : 0;
            const int band_last = band_rows > 0 ? std::min(band_first + band_rows, frame.height) - 1 : frame.height - 1;
            const bool inside = (x == 0 || shader::sameSurface(key, buffer.key(x - 1, y), tolerance)) &&
                                (x + 1 == frame.width || shader::sameSurface(key, buffer.key(x + 1, y), tolerance)) &&
                                (y == band_first || shader::sameSurface(key, buffer.key(x, y - 1), tolerance)) &&
                                (y == band_last || shader::sameSurface(key, buffer.key(x, y + 1), tolerance));
            if (!inside) sample.gmi = 0.0f;
            add(sums, face, sample);
            ++sums.visible[face];
        }
    }

    // Sub-pixel faces: the rule of face_stats.h, as face_stats_subpixel.comp.
    const shader::vec4 proj{static_cast<float>(frame.fx), static_cast<float>(frame.fy), static_cast<float>(frame.cx),
                            static_cast<float>(frame.cy)};
    for (uint32_t f = 0; f < face_count; ++f) {
        if (sums.visible[f] != 0 || !faces[f].in_front) continue;
        const vec3 a = corner(f, 0), b = corner(f, 1), c = corner(f, 2);
        const vec3 centre = shader::triangleCentroid(a, b, c);
        if (!(centre.z > 0.0f)) continue;
        const vec2 ideal = shader::cameraToNormalized(centre);
        const vec2 pos = shader::normalizedToPhotoPixel(cam, ideal);
        if (!shader::insidePhoto(pos, data.width, data.height)) continue;
        if (shader::maskedTexel(data.texels[shader::nearestTexel(pos, data.width)])) continue;
        const vec2 pixel = shader::normalizedToIdealPixel(proj, ideal);
        const float px = shader::floor(pixel.x), py = shader::floor(pixel.y);
        if (!(px >= 0.0f && px < static_cast<float>(frame.width) && py >= 0.0f &&
              py < static_cast<float>(frame.height)))
            continue;
        if (!shader::subpixelDepthPasses(centre.z, buffer.key(static_cast<int>(px), static_cast<int>(py)), tolerance))
            continue;
        sums.subpixel[f] = 1;
        const Sample s = sampleAt(data, pos, shader::faceNormal(a, b, c), centre);
        add(sums, f, s);
    }
    return compactFaceStats(sums, faces, photo_index);
}

void checkStatsOrder(const std::vector<FaceViewStats>& stats, size_t photo_count, const char* who) {
    for (size_t i = 0; i < stats.size(); ++i) {
        const FaceViewStats& s = stats[i];
        if (s.photo >= photo_count)
            throw Error(cat(who, ": stats entry ", i, " (face ", s.face, ", photo ", s.photo,
                            "): photo index out of range; expected < ", photo_count, " (the photo count)"));
        if (i > 0) {
            const FaceViewStats& p = stats[i - 1];
            if (s.face < p.face || (s.face == p.face && s.photo <= p.photo))
                throw Error(cat(who, ": stats entry ", i, " (face ", s.face, ", photo ", s.photo, ") follows entry ",
                                i - 1, " (face ", p.face, ", photo ", p.photo,
                                "); expected entries sorted by (face, photo) without duplicates"));
        }
    }
}

}  // namespace vktex
