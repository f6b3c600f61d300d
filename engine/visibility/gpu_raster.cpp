#include "visibility/gpu_raster.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <span>
#include <vector>

#include "core/error.h"
#include "spv/visibility_bin_spv.h"
#include "spv/visibility_clip_spv.h"
#include "spv/visibility_setup_spv.h"
#include "spv/visibility_tiles_spv.h"
#include "spv/visibility_vertex_spv.h"
#include "visibility/gpu_raster_plan.h"
#include "visibility_raster_shared.h"
#include "vk/barriers.h"
#include "vk/buffer_view.h"
#include "vk/descriptor_set.h"
#include "vk/pipeline.h"
#include "vk/transfer.h"

namespace vktex {
namespace {

using gpu_raster::kKeyBytes;
using shader::GpuCameraVertex;
using shader::GpuFaceRaster;
using shader::GpuRasterCounters;
using shader::GpuRasterTriangle;
using shader::GpuTileItem;

constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
constexpr VkBufferUsageFlags kTexels = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
// Starting work-list sizes (768 KiB and 2 MiB), small next to a key buffer; they
// grow on overflow and keep their size for later photos.
constexpr uint32_t kInitialTriangleCapacity = 1u << 14;
constexpr uint32_t kInitialItemCapacity = 1u << 18;
// On overflow a list grows to at least this multiple of its old size, so a
// sequence of growing photos causes few reruns.
constexpr uint64_t kGrowthFactor = 2;

// Orders this submission after everything the queue ran before (earlier bands
// still reading buffers this band rewrites, downloads of the previous keys).
void afterPreviousWork(VkCommandBuffer cmd) {
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT,
                      VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT);
}

template <class T>
VkDeviceSize bytesFor(uint64_t count) {
    return std::max<VkDeviceSize>(count, 1) * sizeof(T);  // Vulkan buffers are never empty
}

// The setup and clip passes' layout: storage buffers, the camera vertices
// and indices read as texel buffers (vk/buffer_view.h says why).
std::vector<vk::BindingKind> setupBindings() {
    std::vector<vk::BindingKind> kinds(shader::kSetupBindingCount, vk::BindingKind::StorageBuffer);
    kinds[shader::kSetupBindingCamera] = vk::BindingKind::UniformTexelBuffer;
    kinds[shader::kSetupBindingIndices] = vk::BindingKind::UniformTexelBuffer;
    return kinds;
}

// Scopes that are no-ops without a timer.
void beginScope(vk::GpuTimer* timer, VkCommandBuffer cmd, const char* name) {
    if (timer) timer->begin(cmd, name);
}
void endScope(vk::GpuTimer* timer, VkCommandBuffer cmd, const char* name) {
    if (timer) timer->end(cmd, name);
}

// Binds, pushes and dispatches one pass; an empty grid (nothing to do) records nothing.
template <class Push>
void dispatchIfAny(VkCommandBuffer cmd, const vk::ComputePipeline& pipeline, const vk::DescriptorSet& set,
                   const Push& push, const gpu_raster::Grid& g) {
    if (g.x == 0) return;
    pipeline.bind(cmd, set);
    pipeline.push(cmd, push);
    pipeline.dispatch(cmd, g.x, g.y);
}

}  // namespace

struct GpuRasterizer::Impl {
    Impl(vk::Context& context, const RasterMesh& mesh);

    VkDeviceSize storageRange() const { return context.limits().maxStorageBufferRange; }
    // A band's keys are one storage buffer (written) and one R32G32_UINT texel
    // buffer (read by the passes after the raster).
    VkDeviceSize keyBandLimit() const {
        return std::min<VkDeviceSize>(storageRange(), VkDeviceSize{context.limits().maxTexelBufferElements} * kKeyBytes);
    }
    void checkBinding(VkDeviceSize bytes, const char* what) const;
    void ensureKeyCapacity(VkDeviceSize bytes);
    void ensureWorkLists(uint64_t triangles, uint64_t items);
    bool runSetup(const RasterView& view, const RasterBand& band, vk::GpuTimer* timer);
    void runTiles(const RasterView& view, const RasterBand& band, vk::GpuTimer* timer);
    GpuRasterCounters readCounters();
    gpu_raster::Grid grid(uint64_t invocations, uint32_t group_size, const char* what) const;

    vk::Context& context;
    uint32_t vertex_count = 0;
    uint32_t face_count = 0;
    uint64_t max_band_bytes = std::numeric_limits<uint64_t>::max();

    vk::ComputePipeline vertex_pipeline, setup_pipeline, clip_pipeline, bin_pipeline, tile_pipeline;
    vk::DescriptorSet vertex_set, setup_set, clip_set, bin_set, tile_set;
    vk::Buffer positions, indices, camera_vertices, face_raster, clip_list, keys, triangles, items, counters;
    // The setup and clip passes read the indices and camera vertices as texel buffers.
    vk::BufferView index_texels, vertex_texels;
    // The tile pass reads the large triangles and its work items as texel buffers.
    vk::BufferView triangle_texels, item_texels;
    uint32_t triangle_capacity = kInitialTriangleCapacity;
    uint32_t item_capacity = kInitialItemCapacity;
    Counters last;
    RasterBand last_band;  // of the last rasterizeBand, for downloadKeys
    int last_width = 0;    // 0: nothing rasterized yet
};

GpuRasterizer::Impl::Impl(vk::Context& ctx, const RasterMesh& mesh)
    : context(ctx),
      vertex_count(static_cast<uint32_t>(mesh.positions.size())),
      face_count(mesh.faceCount()),
      vertex_pipeline(ctx, "visibility_vertex", visibility_vertex_spv, shader::kVertexBindingCount,
                      sizeof(shader::VertexPush)),
      setup_pipeline(ctx, "visibility_setup", visibility_setup_spv, setupBindings(), sizeof(shader::SetupPush)),
      clip_pipeline(ctx, "visibility_clip", visibility_clip_spv, setupBindings(), sizeof(shader::SetupPush)),
      bin_pipeline(ctx, "visibility_bin", visibility_bin_spv, shader::kBinBindingCount, sizeof(shader::SetupPush)),
      tile_pipeline(ctx, "visibility_tiles", visibility_tiles_spv,
                    {vk::BindingKind::UniformTexelBuffer, vk::BindingKind::UniformTexelBuffer,
                     vk::BindingKind::StorageBuffer},
                    sizeof(shader::TilePush)),
      vertex_set(ctx, vertex_pipeline),
      setup_set(ctx, setup_pipeline),
      clip_set(ctx, clip_pipeline),
      bin_set(ctx, bin_pipeline),
      tile_set(ctx, tile_pipeline) {
    if (mesh.positions.size() > std::numeric_limits<uint32_t>::max() || mesh.indices.size() % 3 != 0)
        throw Error(cat("GPU rasterizer: expected a mesh of at most 2^32 - 1 vertices and 3 indices per face, got ",
                        mesh.positions.size(), " vertices and ", mesh.indices.size(), " indices"));
    // An index past the vertex array would make the setup pass read out of bounds.
    for (size_t i = 0; i < mesh.indices.size(); ++i)
        if (mesh.indices[i] >= vertex_count)
            throw Error(cat("GPU rasterizer: face ", i / 3, " corner ", i % 3, " names vertex ", mesh.indices[i],
                            ", expected an index below the vertex count ", vertex_count));

    checkBinding(bytesFor<glm::vec4>(vertex_count), "mesh vertex positions");
    checkBinding(bytesFor<uint32_t>(mesh.indices.size()), "mesh face indices");
    checkBinding(bytesFor<GpuCameraVertex>(vertex_count), "camera-space vertices");
    checkBinding(bytesFor<GpuFaceRaster>(face_count), "per-face raster records");
    checkBinding(bytesFor<uint32_t>(face_count), "clip list");

    positions = vk::Buffer(ctx, bytesFor<glm::vec4>(vertex_count), kStorage, vk::MemoryKind::DeviceLocal,
                           "raster positions");
    indices = vk::Buffer(ctx, bytesFor<uint32_t>(mesh.indices.size()), kStorage | kTexels,
                         vk::MemoryKind::DeviceLocal, "raster indices");
    camera_vertices = vk::Buffer(ctx, bytesFor<GpuCameraVertex>(vertex_count), kStorage | kTexels,
                                 vk::MemoryKind::DeviceLocal, "raster camera vertices");
    index_texels = vk::BufferView(ctx, indices, VK_FORMAT_R32_UINT, 0, indices.size(), "raster indices");
    vertex_texels = vk::BufferView(ctx, camera_vertices, VK_FORMAT_R32G32B32A32_UINT, 0, camera_vertices.size(),
                                   "raster camera vertices");
    // Read back after every photo: on a CPU device host-visible memory is what
    // the shaders use anyway, and the read needs no staging buffer (a fresh
    // one per photo cost ~20 ms at 175k faces: allocation, page faults, copy).
    const vk::MemoryKind face_kind =
        ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? vk::MemoryKind::HostVisible : vk::MemoryKind::DeviceLocal;
    face_raster = vk::Buffer(ctx, bytesFor<GpuFaceRaster>(face_count), kStorage, face_kind, "raster faces");
    clip_list = vk::Buffer(ctx, bytesFor<uint32_t>(face_count), kStorage, vk::MemoryKind::DeviceLocal,
                           "raster clip list");
    counters = vk::Buffer(ctx, sizeof(GpuRasterCounters), kStorage, vk::MemoryKind::HostVisible, "raster counters");
    if (vertex_count > 0) vk::uploadSpan<glm::vec4>(ctx, positions, mesh.positions);
    if (!mesh.indices.empty()) vk::uploadSpan<uint32_t>(ctx, indices, mesh.indices);

    vertex_set.bindBuffer(shader::kVertexBindingPositions, positions);
    vertex_set.bindBuffer(shader::kVertexBindingCamera, camera_vertices);
    for (vk::DescriptorSet* set : {&setup_set, &clip_set}) {
        set->bindTexelBuffer(shader::kSetupBindingCamera, vertex_texels);
        set->bindTexelBuffer(shader::kSetupBindingIndices, index_texels);
        set->bindBuffer(shader::kSetupBindingFaces, face_raster);
        set->bindBuffer(shader::kSetupBindingClipList, clip_list);
        set->bindBuffer(shader::kSetupBindingCounters, counters);
    }
    bin_set.bindBuffer(shader::kBinBindingCounters, counters);
    ensureWorkLists(triangle_capacity, item_capacity);
}

void GpuRasterizer::Impl::checkBinding(VkDeviceSize bytes, const char* what) const {
    if (bytes > storageRange())
        throw Error(cat("GPU rasterizer: the ", what, " need ", bytes, " bytes, more than the device's ",
                        storageRange(), "-byte storage buffer limit (maxStorageBufferRange)"));
}

void GpuRasterizer::Impl::ensureKeyCapacity(VkDeviceSize bytes) {
    if (keys.valid() && keys.size() >= bytes) return;
    // Also read as a texel buffer (texel sampling).
    keys = vk::Buffer(context, bytes, kStorage | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT, vk::MemoryKind::DeviceLocal,
                      "raster keys");
    setup_set.bindBuffer(shader::kSetupBindingKeys, keys);
    clip_set.bindBuffer(shader::kSetupBindingKeys, keys);
    tile_set.bindBuffer(shader::kTileBindingKeys, keys);
}

// (Re)allocates the lists when they are smaller than asked, and binds them.
void GpuRasterizer::Impl::ensureWorkLists(uint64_t need_triangles, uint64_t need_items) {
    // Each list is a storage buffer and a texel buffer (3 RGBA32UI texels per
    // triangle, one RG32UI texel per item).
    const uint64_t texel_limit = context.limits().maxTexelBufferElements;
    const uint64_t max_triangles = std::min<uint64_t>(storageRange() / sizeof(GpuRasterTriangle), texel_limit / 3);
    const uint64_t max_items = std::min<uint64_t>({storageRange() / sizeof(GpuTileItem), texel_limit,
                                                   std::numeric_limits<uint32_t>::max()});
    if (need_triangles > max_triangles || need_items > max_items)
        throw Error(cat("GPU rasterizer: one band needs ", need_triangles, " large triangles and ", need_items,
                        " tile work items, more than one storage buffer holds (", max_triangles, " and ", max_items,
                        "); lower the band size"));
    if (!triangles.valid() || need_triangles > triangle_capacity) {
        triangle_capacity = static_cast<uint32_t>(need_triangles);
        triangle_texels = vk::BufferView();
        triangles = vk::Buffer(context, bytesFor<GpuRasterTriangle>(triangle_capacity), kStorage | kTexels,
                               vk::MemoryKind::DeviceLocal, "raster large triangles");
        triangle_texels = vk::BufferView(context, triangles, VK_FORMAT_R32G32B32A32_UINT, 0, triangles.size(),
                                         "raster large triangles");
        setup_set.bindBuffer(shader::kSetupBindingTriangles, triangles);
        clip_set.bindBuffer(shader::kSetupBindingTriangles, triangles);
        bin_set.bindBuffer(shader::kBinBindingTriangles, triangles);
        tile_set.bindTexelBuffer(shader::kTileBindingTriangles, triangle_texels);
    }
    if (!items.valid() || need_items > item_capacity) {
        item_capacity = static_cast<uint32_t>(need_items);
        item_texels = vk::BufferView();
        items = vk::Buffer(context, bytesFor<GpuTileItem>(item_capacity), kStorage | kTexels,
                           vk::MemoryKind::DeviceLocal, "raster tile items");
        item_texels = vk::BufferView(context, items, VK_FORMAT_R32G32_UINT, 0, items.size(), "raster tile items");
        bin_set.bindBuffer(shader::kBinBindingItems, items);
        tile_set.bindTexelBuffer(shader::kTileBindingItems, item_texels);
    }
}

gpu_raster::Grid GpuRasterizer::Impl::grid(uint64_t invocations, uint32_t group_size, const char* what) const {
    const auto& max_groups = context.limits().maxComputeWorkGroupCount;
    return gpu_raster::dispatchGrid((invocations + group_size - 1) / group_size, max_groups[0], max_groups[1], what);
}

GpuRasterCounters GpuRasterizer::Impl::readCounters() {
    counters.invalidate();
    GpuRasterCounters result{};
    std::memcpy(&result, counters.mapped(), sizeof(result));
    return result;
}

// Clear, vertex, setup, clip and bin passes, in two submissions (the clip and
// bin dispatch sizes come from the setup's counters). Returns false (work lists
// grown) when a list overflowed and the band must be rerun.
bool GpuRasterizer::Impl::runSetup(const RasterView& view, const RasterBand& band, vk::GpuTimer* timer) {
    const VkDeviceSize band_bytes = static_cast<VkDeviceSize>(band.height) * view.frame.width * kKeyBytes;
    const gpu_raster::Grid vertex_grid = grid(vertex_count, shader::kVertexGroupSize, "vertex");
    const gpu_raster::Grid setup_grid = grid(face_count, shader::kSetupGroupSize, "setup");
    const shader::VertexPush vertex_push = gpu_raster::vertexPush(view, band, vertex_count);
    const shader::SetupPush setup_push =
        gpu_raster::setupPush(view, band, face_count, triangle_capacity, item_capacity);

    context.submitAndWait([&](VkCommandBuffer cmd) {
        afterPreviousWork(cmd);
        beginScope(timer, cmd, "clear");
        vkCmdFillBuffer(cmd, keys.handle(), 0, band_bytes, 0xFFFFFFFFu);  // every word of kEmptyKey
        vkCmdFillBuffer(cmd, counters.handle(), 0, VK_WHOLE_SIZE, 0u);
        vk::transferToComputeBarrier(cmd);
        endScope(timer, cmd, "clear");

        beginScope(timer, cmd, "vertex");
        dispatchIfAny(cmd, vertex_pipeline, vertex_set, vertex_push, vertex_grid);
        vk::computeBarrier(cmd);
        endScope(timer, cmd, "vertex");

        beginScope(timer, cmd, "setup");
        dispatchIfAny(cmd, setup_pipeline, setup_set, setup_push, setup_grid);
        vk::computeBarrier(cmd);
        vk::deviceToHostBarrier(cmd);
        endScope(timer, cmd, "setup");
    });

    // Each clipped face yields at most kMaxClipVertices - 2 triangles; the bin
    // pass reads the real count from the counters and skips the excess.
    const GpuRasterCounters after_setup = readCounters();
    const gpu_raster::Grid clip_grid = grid(after_setup.clip_faces, shader::kSetupGroupSize, "clip");
    const uint64_t max_triangles = std::min<uint64_t>(
        after_setup.triangles + after_setup.clip_faces * (shader::kMaxClipVertices - 2), triangle_capacity);
    const gpu_raster::Grid bin_grid = grid(max_triangles, shader::kSetupGroupSize, "bin");
    context.submitAndWait([&](VkCommandBuffer cmd) {
        beginScope(timer, cmd, "clip");
        dispatchIfAny(cmd, clip_pipeline, clip_set, setup_push, clip_grid);
        vk::computeBarrier(cmd);
        endScope(timer, cmd, "clip");
        beginScope(timer, cmd, "bin");
        dispatchIfAny(cmd, bin_pipeline, bin_set, setup_push, bin_grid);
        vk::computeBarrier(cmd);
        vk::deviceToHostBarrier(cmd);
        endScope(timer, cmd, "bin");
    });

    const GpuRasterCounters result = readCounters();
    last.small_triangles = result.small_triangles;
    last.large_triangles = result.triangles;
    last.tile_items = result.tile_items;
    last.clipped_faces = result.clip_faces;
    if (result.triangles <= triangle_capacity && result.tile_items <= item_capacity) return true;
    // The items of unstored triangles were not counted: grow the triangle list
    // first, the item list grows on the rerun if it still overflows.
    ensureWorkLists(std::max(result.triangles, uint64_t{triangle_capacity} * kGrowthFactor),
                    result.tile_items <= item_capacity
                        ? item_capacity
                        : std::max(result.tile_items, uint64_t{item_capacity} * kGrowthFactor));
    return false;
}

void GpuRasterizer::Impl::runTiles(const RasterView& view, const RasterBand& band, vk::GpuTimer* timer) {
    const gpu_raster::Grid tile_grid = grid(last.tile_items, shader::kTileItemsPerGroup, "tile");
    shader::TilePush push{};
    push.item_count = static_cast<uint32_t>(last.tile_items);
    push.width = static_cast<uint32_t>(view.frame.width);
    push.band_height = static_cast<uint32_t>(band.height);
    context.submitAndWait([&](VkCommandBuffer cmd) {
        beginScope(timer, cmd, "tiles");
        dispatchIfAny(cmd, tile_pipeline, tile_set, push, tile_grid);
        // Later compute passes (face statistics) and transfers read the keys.
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                          VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT);
        endScope(timer, cmd, "tiles");
    });
}

GpuRasterizer::GpuRasterizer(vk::Context& context, const RasterMesh& mesh)
    : m_impl(std::make_unique<Impl>(context, mesh)) {}

GpuRasterizer::~GpuRasterizer() = default;

void GpuRasterizer::setMaxBandBytes(uint64_t bytes) { m_impl->max_band_bytes = bytes; }

void GpuRasterizer::setWorkListCapacity(uint32_t triangles, uint32_t tile_items) {
    // Reallocated at the requested (possibly smaller) size.
    m_impl->triangles = vk::Buffer();
    m_impl->items = vk::Buffer();
    m_impl->triangle_capacity = triangles;
    m_impl->item_capacity = tile_items;
    m_impl->ensureWorkLists(triangles, tile_items);
}

std::vector<RasterBand> GpuRasterizer::bands(const IdealFrame& frame) const {
    return gpu_raster::planBands(frame.width, frame.height, std::min<uint64_t>(m_impl->max_band_bytes,
                                                                               m_impl->keyBandLimit()));
}

void GpuRasterizer::rasterizeBand(const RasterView& view, const RasterBand& band, vk::GpuTimer* timer) {
    const IdealFrame& frame = view.frame;
    if (frame.width <= 0 || frame.height <= 0 || frame.width > kMaxIdealFrameSide || frame.height > kMaxIdealFrameSide)
        throw Error(cat("GPU rasterizer: expected a frame of 1 to ", kMaxIdealFrameSide, " pixels per side, got ",
                        frame.width, "x", frame.height));
    if (band.y0 < 0 || band.height <= 0 || band.y0 > frame.height - band.height)
        throw Error(cat("GPU rasterizer: band of rows [", band.y0, ", ", int64_t{band.y0} + band.height,
                        ") does not lie inside the frame's ", frame.height, " rows"));
    if (!(view.near_plane > 0.0f) || !std::isfinite(view.near_plane))
        throw Error(cat("GPU rasterizer: expected a positive finite near plane, got ", view.near_plane));
    const VkDeviceSize band_bytes = static_cast<VkDeviceSize>(band.height) * frame.width * kKeyBytes;
    const uint64_t limit = std::min<uint64_t>(m_impl->max_band_bytes, m_impl->keyBandLimit());
    if (band_bytes > limit)
        throw Error(cat("GPU rasterizer: a band of ", frame.width, "x", band.height, " pixels needs ", band_bytes,
                        " bytes of keys, more than the ", limit, " allowed per band (use bands())"));
    m_impl->ensureKeyCapacity(band_bytes);
    uint32_t reruns = 0;
    while (!m_impl->runSetup(view, band, timer)) ++reruns;
    m_impl->last.overflow_reruns = reruns;
    m_impl->last_band = band;
    m_impl->last_width = frame.width;
    m_impl->runTiles(view, band, timer);
}

const vk::Buffer& GpuRasterizer::keys() const { return m_impl->keys; }
const vk::Buffer& GpuRasterizer::faceRaster() const { return m_impl->face_raster; }
const vk::Buffer& GpuRasterizer::cameraVertices() const { return m_impl->camera_vertices; }
const vk::Buffer& GpuRasterizer::indices() const { return m_impl->indices; }
GpuRasterizer::Counters GpuRasterizer::lastCounters() const { return m_impl->last; }

void GpuRasterizer::downloadKeys(const RasterBand& band, VisibilityBuffer& into) const {
    const RasterBand& last = m_impl->last_band;
    if (m_impl->last_width == 0 || band.y0 != last.y0 || band.height != last.height)
        throw Error(cat("GPU rasterizer: downloadKeys asked for rows [", band.y0, ", ",
                        int64_t{band.y0} + band.height, "), but the last band rasterized is rows [", last.y0, ", ",
                        int64_t{last.y0} + last.height, ")"));
    if (into.width != m_impl->last_width || into.height < band.y0 + band.height ||
        into.keys.size() != static_cast<size_t>(into.width) * static_cast<size_t>(into.height))
        throw Error(cat("GPU rasterizer: downloadKeys needs a buffer of the frame's width ", m_impl->last_width,
                        " and at least ", band.y0 + band.height, " rows, got ", into.width, "x", into.height,
                        " with ", into.keys.size(), " keys"));
    const size_t first = static_cast<size_t>(band.y0) * static_cast<size_t>(into.width);
    const size_t count = static_cast<size_t>(band.height) * static_cast<size_t>(into.width);
    vk::download(m_impl->context, m_impl->keys, into.keys.data() + first, count * kKeyBytes);
}

std::vector<FaceRaster> GpuRasterizer::downloadFaceRaster() const {
    const Impl& s = *m_impl;
    std::vector<FaceRaster> faces(s.face_count);
    auto convert = [&faces](const GpuFaceRaster* gpu) {
        for (size_t f = 0; f < faces.size(); ++f) {
            faces[f].projected_area = gpu[f].projected_area;
            faces[f].in_front = (gpu[f].flags & shader::kFaceInFront) != 0;
            faces[f].back_facing = (gpu[f].flags & shader::kFaceBackFacing) != 0;
        }
    };
    if (s.face_raster.kind() == vk::MemoryKind::HostVisible) {
        // Every dispatch ended with a fence wait; make the writes visible and read in place.
        s.context.submitAndWait([](VkCommandBuffer cmd) { vk::deviceToHostBarrier(cmd); });
        s.face_raster.invalidate();
        convert(reinterpret_cast<const GpuFaceRaster*>(s.face_raster.mapped()));
    } else {
        convert(vk::downloadVector<GpuFaceRaster>(s.context, s.face_raster, s.face_count).data());
    }
    return faces;
}

VisibilityBuffer GpuRasterizer::rasterize(const RasterView& view, std::vector<FaceRaster>* faces,
                                          vk::GpuTimer* timer) {
    VisibilityBuffer out;
    out.width = view.frame.width;
    out.height = view.frame.height;
    const std::vector<RasterBand> plan = bands(view.frame);  // validates the frame size first
    out.keys.resize(static_cast<size_t>(out.width) * static_cast<size_t>(out.height));
    for (const RasterBand& band : plan) {
        rasterizeBand(view, band, timer);
        downloadKeys(band, out);
    }
    if (faces) *faces = downloadFaceRaster();  // the same after every band
    return out;
}

}  // namespace vktex
