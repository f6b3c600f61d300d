#include "render/model_render.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <optional>
#include <thread>

#include "core/error.h"
#include "core/log.h"
#include "render/face_hit.h"
#include "render/page_sample.h"
#include "scene/mesh.h"
#include "visibility/cpu_raster.h"
#include "visibility/gpu_raster.h"
#include "visibility/ideal_frame.h"
#include "visibility/raster_input.h"
#include "vk/context.h"

namespace vktex {
namespace {

// Rows per work block of the per-pixel pass: large enough that handing out a
// block costs nothing next to its pixels, small enough that the last blocks
// balance the workers. Every pixel is computed independently of the others, so
// the image is the same for any partition and any thread count.
constexpr int kRowsPerBlock = 16;
// Upper bound on the worker threads one render starts, whatever the machine reports.
constexpr unsigned kMaxWorkers = 64;

// What the per-pixel pass needs, prepared once per render.
struct RenderInput {
    const TexturedModel* model = nullptr;
    const Camera* camera = nullptr;
    IdealFrame frame;
    const VisibilityBuffer* buffer = nullptr;
    std::vector<glm::dvec3> camera_vertices;  // per model vertex, camera space, double
    std::vector<uint32_t> face_vertex;        // 3 per face (all primitives concatenated)
    std::vector<uint32_t> face_page;          // per face
    // Camera::pixelToNormalized's affine map, hoisted out of the pixel loop
    // (the accessors re-check the parameters on every call); same arithmetic.
    double fx = 0, fy = 0, cx = 0, cy = 0;
    bool distorted = false;
    glm::u8vec3 background{0, 0, 0};
};

Mesh worldMesh(const TexturedModel& model) {
    Mesh mesh;
    mesh.positions.reserve(model.positions.size());
    for (const glm::vec3& p : model.positions) mesh.positions.push_back(model.origin + glm::dvec3(p));
    for (const TexturedModel::Primitive& prim : model.primitives)
        for (size_t i = 0; i + 2 < prim.indices.size(); i += 3)
            mesh.faces.emplace_back(prim.indices[i], prim.indices[i + 1], prim.indices[i + 2]);
    return mesh;
}

void writeColour(RenderedView& out, size_t pixel, glm::u8vec3 colour) {
    out.rgb[3 * pixel] = colour.x;
    out.rgb[3 * pixel + 1] = colour.y;
    out.rgb[3 * pixel + 2] = colour.z;
}

// The face the ray through `ideal` sees, and where. The key is looked up at the
// nearest ideal pixel; its face is taken if the ray meets that triangle. If it
// misses (the ray is up to half an ideal pixel from that pixel's centre, so near
// an edge it may belong to the neighbour face), the faces of the 3x3 ideal
// pixels around are tried and the nearest one the ray hits wins, so edges
// between faces stay seamless under distortion. If none is hit, the nearest
// pixel's face with barycentrics clamped to it. nullopt: nothing there.
struct PixelHit {
    uint32_t face = 0;
    glm::dvec3 bary{0.0};
};

std::optional<PixelHit> findHit(const RenderInput& in, glm::dvec2 ideal) {
    const glm::dvec2 ideal_pixel = in.frame.toPixel(ideal);
    const double px = std::floor(ideal_pixel.x), py = std::floor(ideal_pixel.y);
    // Outside the frame by more than the neighbourhood: nothing rasterized there.
    if (!(px >= -1.0 && py >= -1.0 && px <= in.frame.width && py <= in.frame.height)) return std::nullopt;
    const int ix = static_cast<int>(px), iy = static_cast<int>(py);
    const glm::dvec3 dir(ideal, 1.0);
    const auto faceAt = [&](int x, int y) {
        if (x < 0 || y < 0 || x >= in.frame.width || y >= in.frame.height) return VisibilityBuffer::kNoFace;
        const uint32_t f = in.buffer->face(x, y);
        return f < in.face_page.size() ? f : VisibilityBuffer::kNoFace;
    };
    const auto hitOf = [&](uint32_t face, int x, int y) {
        const uint32_t* v = &in.face_vertex[3 * static_cast<size_t>(face)];
        return render_detail::hitFace(in.camera_vertices[v[0]], in.camera_vertices[v[1]], in.camera_vertices[v[2]],
                                      dir, static_cast<double>(in.buffer->depth(x, y)));
    };
    const uint32_t nearest = faceAt(ix, iy);
    render_detail::FaceHit nearest_hit;
    if (nearest != VisibilityBuffer::kNoFace) {
        nearest_hit = hitOf(nearest, ix, iy);
        if (nearest_hit.inside) return PixelHit{nearest, nearest_hit.bary};
    }
    std::optional<PixelHit> best;
    double best_distance = 0;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            const uint32_t f = faceAt(ix + dx, iy + dy);
            if (f == VisibilityBuffer::kNoFace || f == nearest || (best && best->face == f)) continue;
            const render_detail::FaceHit hit = hitOf(f, ix + dx, iy + dy);
            if (hit.inside && (!best || hit.distance < best_distance)) {
                best = PixelHit{f, hit.bary};
                best_distance = hit.distance;
            }
        }
    if (best || nearest == VisibilityBuffer::kNoFace) return best;
    const uint32_t* v = &in.face_vertex[3 * static_cast<size_t>(nearest)];
    return PixelHit{nearest, render_detail::closestPointBarycentrics(in.camera_vertices[v[0]], in.camera_vertices[v[1]],
                                                                     in.camera_vertices[v[2]], nearest_hit.point)};
}

void renderPixel(const RenderInput& in, int x, int y, RenderedView& out) {
    const size_t pixel = static_cast<size_t>(y) * static_cast<size_t>(out.width) + static_cast<size_t>(x);
    glm::dvec2 ideal{(x + 0.5 - in.cx) / in.fx, (y + 0.5 - in.cy) / in.fy};
    if (in.distorted) ideal = in.camera->undistort(ideal);
    const std::optional<PixelHit> hit = findHit(in, ideal);
    if (!hit) {
        writeColour(out, pixel, in.background);
        return;
    }
    const uint32_t* v = &in.face_vertex[3 * static_cast<size_t>(hit->face)];
    const std::vector<glm::vec2>& uvs = in.model->uvs;
    const glm::dvec3& w = hit->bary;
    const glm::dvec2 uv = w.x * glm::dvec2(uvs[v[0]]) + w.y * glm::dvec2(uvs[v[1]]) + w.z * glm::dvec2(uvs[v[2]]);
    writeColour(out, pixel, render_detail::sampleBilinear(in.model->pages[in.face_page[hit->face]], uv));
    out.covered[pixel] = 1;
}

void renderRows(const RenderInput& in, RenderedView& out) {
    const int blocks = (out.height + kRowsPerBlock - 1) / kRowsPerBlock;
    std::atomic<int> next_block{0};
    auto work = [&] {
        for (int b = next_block++; b < blocks; b = next_block++) {
            const int y_end = std::min(out.height, (b + 1) * kRowsPerBlock);
            for (int y = b * kRowsPerBlock; y < y_end; ++y)
                for (int x = 0; x < out.width; ++x) renderPixel(in, x, y, out);
        }
    };
    const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
    const unsigned workers = std::min({hardware, kMaxWorkers, static_cast<unsigned>(blocks)});
    std::vector<std::thread> threads;
    for (unsigned i = 1; i < workers; ++i) threads.emplace_back(work);
    work();
    for (std::thread& t : threads) t.join();
}

}  // namespace

size_t RenderedView::coveredPixels() const {
    return static_cast<size_t>(std::count(covered.begin(), covered.end(), uint8_t{1}));
}

RenderedView renderModel(vk::Context* context, const TexturedModel& model, const Camera& camera, const Pose& pose,
                         const RenderOptions& options) {
    validateTexturedModel(model);
    try {
        camera.validate();
    } catch (const Error& e) {
        throw Error(cat("camera ", camera.id, ": ", e.what()));
    }
    const Mesh mesh = worldMesh(model);
    if (mesh.faces.empty()) throw Error("textured model has no triangle to render");
    const RasterMesh raster_mesh = makeRasterMesh(mesh);
    const RasterView view = makeRasterView(raster_mesh, mesh, camera, pose);

    VisibilityBuffer buffer;
    if (context) {
        GpuRasterizer rasterizer(*context, raster_mesh);
        buffer = rasterizer.rasterize(view);
    } else {
        buffer = rasterizeCpu(raster_mesh, view);
    }

    RenderInput in;
    in.model = &model;
    in.camera = &camera;
    in.frame = view.frame;
    in.buffer = &buffer;
    in.fx = camera.fx();
    in.fy = camera.fy();
    in.cx = camera.cx();
    in.cy = camera.cy();
    in.distorted = camera.hasDistortion();
    in.background = options.background;
    // Camera space in double, relative to the model's origin first so that
    // georeferenced origins cancel before any rounding: X = R p + (R o + t).
    const glm::dmat3 r = pose.rotationMatrix();
    const glm::dvec3 t = r * model.origin + pose.translation;
    in.camera_vertices.reserve(model.positions.size());
    for (const glm::vec3& p : model.positions) in.camera_vertices.push_back(r * glm::dvec3(p) + t);
    in.face_vertex.reserve(3 * mesh.faces.size());
    in.face_page.reserve(mesh.faces.size());
    for (const TexturedModel::Primitive& prim : model.primitives) {
        const size_t faces = prim.indices.size() / 3;
        in.face_vertex.insert(in.face_vertex.end(), prim.indices.begin(),
                              prim.indices.begin() + static_cast<std::ptrdiff_t>(3 * faces));
        in.face_page.insert(in.face_page.end(), faces, prim.page);
    }

    RenderedView out;
    out.width = camera.width;
    out.height = camera.height;
    const size_t pixels = static_cast<size_t>(out.width) * static_cast<size_t>(out.height);
    out.rgb.assign(3 * pixels, 0);
    out.covered.assign(pixels, 0);
    renderRows(in, out);
    log::debug(cat("rendered camera ", camera.id, ": ", out.coveredPixels(), " of ", pixels, " pixels covered"));
    return out;
}

}  // namespace vktex
