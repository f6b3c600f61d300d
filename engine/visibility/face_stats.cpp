#include "visibility/face_stats.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <span>
#include <vector>

#include "core/error.h"
#include "face_stats_shared.h"
#include "spv/face_stats_accumulate_spv.h"
#include "spv/face_stats_runs_spv.h"
#include "spv/face_stats_subpixel_spv.h"
#include "spv/photo_gradient_spv.h"
#include "visibility/face_stats_cpu.h"
#include "visibility_shared.h"
#include "vk/barriers.h"
#include "vk/buffer_view.h"
#include "vk/descriptor_set.h"
#include "vk/pipeline.h"
#include "vk/transfer.h"

namespace vktex {
namespace {

using shader::FaceStatsPush;
using shader::PhotoGradientPush;

constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;

// Workgroups for `items` invocations of grid-stride shaders: at least one, at
// most what one dispatch dimension is guaranteed to hold.
uint32_t strideGroups(uint64_t items, uint32_t group_size) {
    const uint64_t groups = std::max<uint64_t>(1, vk::groupCount(items, group_size));
    return static_cast<uint32_t>(std::min<uint64_t>(groups, shader::kMaxGroupsPerDimension));
}

// On a CPU device (lavapipe) host-visible memory is the memory the shaders
// read anyway, so the photo and the sums live in mapped buffers and need no
// staging copies. Elsewhere they stay device-local (the accumulate pass
// gathers and atomics would crawl over a bus) and one persistent staging /
// readback buffer is copied in the same submission as the work.
bool sharesHostMemory(const vk::Context& context) {
    return context.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU;
}

// The accumulate and sub-pixel passes' specialization: kWithGmi.
std::span<const uint32_t> gmiSpecialization(bool gmi) {
    static_assert(shader::kFaceStatsSpecWithGmi == 0, "the specialization list is indexed by constant_id");
    static constexpr std::array<uint32_t, 1> kWith{1}, kWithout{0};
    return gmi ? std::span<const uint32_t>(kWith) : std::span<const uint32_t>(kWithout);
}

// The accumulate, sub-pixel and runs passes' layout: storage buffers, and the
// band's keys, the photo and its gradient read as texel buffers.
std::vector<vk::BindingKind> faceStatsBindings() {
    std::vector<vk::BindingKind> kinds(shader::kFaceStatsBindingCount, vk::BindingKind::StorageBuffer);
    for (uint32_t b : {shader::kFaceStatsBindingKeys, shader::kFaceStatsBindingPhoto, shader::kFaceStatsBindingGradient})
        kinds[b] = vk::BindingKind::UniformTexelBuffer;
    return kinds;
}

}  // namespace

struct GpuFaceStats::Impl {
    Impl(vk::Context& context, uint32_t faces, bool gmi);

    void bindShared(vk::DescriptorSet& set);
    void checkBand(const BandBuffers& buffers, const RasterView& view, const RasterBand& band) const;
    void timed(VkCommandBuffer cmd, vk::GpuTimer* timer, const char* scope, const vk::ComputePipeline& pipeline,
               const vk::DescriptorSet& set, const FaceStatsPush& push, uint32_t groups);

    vk::Context& ctx;
    uint32_t face_count;
    bool with_gmi;
    bool host_memory;
    vk::ComputePipeline gradient_pipeline, accumulate_pipeline, subpixel_pipeline, runs_pipeline;
    // The band's runs that hold a key (face_stats_runs.comp) and their count.
    vk::Buffer runs, run_count;
    // gmi, cos, r, g, b, visible, subpixel: bindings kFaceStatsBindingSumGmi.. in order.
    std::array<vk::Buffer, 7> sums;
    std::array<VkDeviceSize, 7> sum_bytes{};
    vk::Buffer photo, gradient;
    vk::BufferView photo_texels, gradient_texels;  // remade with `photo` and `gradient`
    vk::BufferViewCache keys_view;                 // of the band's keys (the caller's buffer)
    vk::Buffer normals;  // vec4 per face, see kSubpixelModeNormals
    // Devices without shared host memory only: the photo on its way up, and
    // all sums (in binding order, packed) on their way down.
    vk::Buffer photo_staging, readback;
    // The host copy of the sums, reused across photos (fresh multi-megabyte
    // allocations cost a page fault per 4 KiB every photo).
    FaceStatsSums host_sums;
    vk::DescriptorSet gradient_set, accumulate_set, subpixel_set, runs_set;

    // The photo between beginPhoto and finishPhoto.
    bool photo_open = false;
    Camera camera;
    // The last band accumulated (its buffers and push constants are reused by
    // the sub-pixel sample pass in finishPhoto).
    bool have_band = false;
    IdealFrame frame;
    FaceStatsPush last_push{};
};

GpuFaceStats::Impl::Impl(vk::Context& context, uint32_t faces, bool gmi)
    : ctx(context),
      face_count(faces),
      with_gmi(gmi),
      host_memory(sharesHostMemory(context)),
      gradient_pipeline(context, "photo_gradient", photo_gradient_spv, 2, sizeof(PhotoGradientPush)),
      accumulate_pipeline(context, "face_stats_accumulate", face_stats_accumulate_spv, faceStatsBindings(),
                          sizeof(FaceStatsPush), gmiSpecialization(gmi)),
      subpixel_pipeline(context, "face_stats_subpixel", face_stats_subpixel_spv, faceStatsBindings(),
                        sizeof(FaceStatsPush), gmiSpecialization(gmi)),
      runs_pipeline(context, "face_stats_runs", face_stats_runs_spv, faceStatsBindings(), sizeof(FaceStatsPush)) {
    const VkDeviceSize range = ctx.limits().maxStorageBufferRange;
    const VkDeviceSize bytes = VkDeviceSize{faces} * sizeof(uint64_t);
    if (bytes > range)
        throw Error(cat("photo statistics: ", faces, " faces need ", bytes,
                        " bytes per per-face sum buffer, more than this device's maxStorageBufferRange of ", range,
                        " bytes (at most ", range / sizeof(uint64_t), " faces); split the mesh"));
    // A buffer cannot be empty; a mesh without faces still gets one element.
    const VkDeviceSize elements = std::max<VkDeviceSize>(faces, 1);
    static constexpr std::array<const char*, 7> kNames{"face stats gmi",     "face stats cos",
                                                       "face stats red",     "face stats green",
                                                       "face stats blue",    "face stats visible",
                                                       "face stats subpixel"};
    const vk::MemoryKind sum_kind = host_memory ? vk::MemoryKind::HostVisible : vk::MemoryKind::DeviceLocal;
    VkDeviceSize total = 0;
    for (size_t i = 0; i < sums.size(); ++i) {
        const VkDeviceSize element = i < 5 ? sizeof(uint64_t) : sizeof(uint32_t);
        sum_bytes[i] = elements * element;
        total += sum_bytes[i];
        sums[i] = vk::Buffer(ctx, sum_bytes[i], kStorage, sum_kind, kNames[i]);
    }
    normals = vk::Buffer(ctx, elements * 4 * sizeof(float), kStorage, vk::MemoryKind::DeviceLocal,
                         "face stats normals");
    host_sums = FaceStatsSums(faces);
    if (!host_memory) readback = vk::Buffer(ctx, total, 0, vk::MemoryKind::HostVisible, "face stats readback");
    runs = vk::Buffer(ctx, sizeof(uint32_t), kStorage, vk::MemoryKind::DeviceLocal, "face stats runs");
    run_count = vk::Buffer(ctx, sizeof(uint32_t), kStorage | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                           vk::MemoryKind::HostVisible, "face stats run count");
    gradient_set = vk::DescriptorSet(ctx, gradient_pipeline);
    accumulate_set = vk::DescriptorSet(ctx, accumulate_pipeline);
    subpixel_set = vk::DescriptorSet(ctx, subpixel_pipeline);
    runs_set = vk::DescriptorSet(ctx, runs_pipeline);
    bindShared(accumulate_set);
    bindShared(subpixel_set);
    bindShared(runs_set);
}

void GpuFaceStats::Impl::bindShared(vk::DescriptorSet& set) {
    for (uint32_t i = 0; i < sums.size(); ++i) set.bindBuffer(shader::kFaceStatsBindingSumGmi + i, sums[i]);
    set.bindBuffer(shader::kFaceStatsBindingNormals, normals);
    set.bindBuffer(shader::kFaceStatsBindingRuns, runs);
    set.bindBuffer(shader::kFaceStatsBindingRunCount, run_count);
}

void GpuFaceStats::Impl::checkBand(const BandBuffers& buffers, const RasterView& view, const RasterBand& band) const {
    if (!photo_open) throw Error("photo statistics: accumulateBand called without beginPhoto");
    if (!buffers.keys || !buffers.camera_vertices || !buffers.indices || !buffers.face_raster)
        throw Error("photo statistics: accumulateBand needs the keys, camera vertices, indices and face raster "
                    "buffers, got a null one");
    const IdealFrame& f = view.frame;
    if (f.width <= 0 || f.height <= 0 || band.height <= 0 || band.y0 < 0 || band.y0 + band.height > f.height)
        throw Error(cat("photo statistics: expected a band of rows inside the ", f.width, "x", f.height,
                        " ideal frame, got rows ", band.y0, " .. ", band.y0 + band.height - 1));
    if (have_band && (f.width != frame.width || f.height != frame.height))
        throw Error(cat("photo statistics: band of a ", f.width, "x", f.height, " frame after bands of a ",
                        frame.width, "x", frame.height, " frame in the same photo"));
    auto need = [](const vk::Buffer& b, VkDeviceSize bytes, const char* what) {
        if (b.size() < bytes)
            throw Error(cat("photo statistics: the ", what, " buffer holds ", b.size(), " bytes, expected at least ",
                            bytes));
    };
    need(*buffers.keys, VkDeviceSize(band.height) * VkDeviceSize(f.width) * sizeof(uint64_t), "band keys");
    need(*buffers.indices, VkDeviceSize{face_count} * 3 * sizeof(uint32_t), "face indices");
    need(*buffers.face_raster, VkDeviceSize{face_count} * sizeof(shader::GpuFaceRaster), "face raster");
}

void GpuFaceStats::Impl::timed(VkCommandBuffer cmd, vk::GpuTimer* timer, const char* scope,
                               const vk::ComputePipeline& pipeline, const vk::DescriptorSet& set,
                               const FaceStatsPush& push, uint32_t groups) {
    if (timer) timer->begin(cmd, scope);
    pipeline.bind(cmd, set);
    pipeline.push(cmd, push);
    pipeline.dispatch(cmd, groups);
    if (timer) timer->end(cmd, scope);
}

GpuFaceStats::GpuFaceStats(vk::Context& context, uint32_t face_count, bool with_gmi)
    : m_impl(std::make_unique<Impl>(context, face_count, with_gmi)) {}

GpuFaceStats::~GpuFaceStats() = default;

bool GpuFaceStats::prefersHostGradient(const vk::Context& context) { return sharesHostMemory(context); }

void GpuFaceStats::beginPhoto(const Photo& photo, const Camera& camera, vk::GpuTimer* timer,
                              std::span<const float> gradient) {
    Impl& s = *m_impl;
    s.photo_open = false;
    s.have_band = false;
    camera.validate();
    checkPhotoMatchesCamera(photo, camera);
    const VkDeviceSize bytes = packedPhotoBytes(photo, s.ctx.limits().maxStorageBufferRange, "photo statistics");
    // Buffers are kept across photos and only grow (the shaders index by the
    // push-constant size, so a larger buffer is fine).
    if (!s.photo.valid() || s.photo.size() < bytes) {
        const vk::MemoryKind photo_kind = s.host_memory ? vk::MemoryKind::HostVisible : vk::MemoryKind::DeviceLocal;
        constexpr VkBufferUsageFlags kRead = kStorage | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
        s.photo_texels = vk::BufferView();
        s.gradient_texels = vk::BufferView();
        s.photo = vk::Buffer(s.ctx, bytes, kRead, photo_kind, "face stats photo");
        if (!s.host_memory)
            s.photo_staging = vk::Buffer(s.ctx, bytes, 0, vk::MemoryKind::HostVisible, "face stats photo staging");
        // Host-visible where the host may write it (a CPU device: the same
        // memory). Without GMI the shaders never read it: one element.
        s.gradient = vk::Buffer(s.ctx, s.with_gmi ? bytes : sizeof(float), kRead | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                s.host_memory ? vk::MemoryKind::HostVisible : vk::MemoryKind::DeviceLocal,
                                "face stats gradient");
        s.gradient_set.bindBuffer(shader::kGradientBindingPhoto, s.photo);
        s.gradient_set.bindBuffer(shader::kGradientBindingGradient, s.gradient);
        s.photo_texels = vk::BufferView(s.ctx, s.photo, VK_FORMAT_R32_UINT, 0, s.photo.size(), "face stats photo");
        s.gradient_texels =
            vk::BufferView(s.ctx, s.gradient, VK_FORMAT_R32_SFLOAT, 0, s.gradient.size(), "face stats gradient");
        for (vk::DescriptorSet* set : {&s.accumulate_set, &s.subpixel_set, &s.runs_set}) {
            set->bindTexelBuffer(shader::kFaceStatsBindingPhoto, s.photo_texels);
            set->bindTexelBuffer(shader::kFaceStatsBindingGradient, s.gradient_texels);
        }
    }
    // Packed straight into mapped memory. No GPU work of an earlier photo is
    // pending here: every call of this class ends with submitAndWait.
    const vk::Buffer& host_photo = s.host_memory ? s.photo : s.photo_staging;
    packPhotoRgba8(photo, std::span<uint32_t>(reinterpret_cast<uint32_t*>(host_photo.mapped()),
                                              static_cast<size_t>(bytes / sizeof(uint32_t))));
    host_photo.flush(0, bytes);

    const bool host_gradient = !gradient.empty();
    if (host_gradient && !s.with_gmi)
        throw Error("photo statistics: a gradient image was given to statistics made without GMI");
    if (host_gradient) {
        if (gradient.size() != static_cast<size_t>(photo.width) * static_cast<size_t>(photo.height))
            throw Error(cat("photo statistics: expected a gradient image of ", photo.width, "x", photo.height,
                            " values, got ", gradient.size()));
        if (s.host_memory) {
            std::memcpy(s.gradient.mapped(), gradient.data(), gradient.size_bytes());
            s.gradient.flush(0, gradient.size_bytes());
        } else {
            vk::upload(s.ctx, s.gradient, gradient.data(), gradient.size_bytes());
        }
    }
    PhotoGradientPush push{};
    push.width = static_cast<uint32_t>(photo.width);
    push.height = static_cast<uint32_t>(photo.height);
    const uint64_t strips = uint64_t{vk::groupCount(push.width, shader::kGradientStripWidth)} *
                            vk::groupCount(push.height, shader::kGradientStripRows);
    s.ctx.submitAndWait([&](VkCommandBuffer cmd) {
        vk::allBeforeBarrier(cmd);
        if (!s.host_memory) {
            const VkBufferCopy region{0, 0, bytes};
            vkCmdCopyBuffer(cmd, s.photo_staging.handle(), s.photo.handle(), 1, &region);
        }
        for (vk::Buffer& b : s.sums) vkCmdFillBuffer(cmd, b.handle(), 0, VK_WHOLE_SIZE, 0);
        vk::transferToComputeBarrier(cmd);
        if (host_gradient || !s.with_gmi) return;
        if (timer) timer->begin(cmd, "face stats gradient");
        s.gradient_pipeline.bind(cmd, s.gradient_set);
        s.gradient_pipeline.push(cmd, push);
        s.gradient_pipeline.dispatch(cmd, strideGroups(strips, 1));
        if (timer) timer->end(cmd, "face stats gradient");
    });
    s.camera = camera;
    s.photo_open = true;
}

void GpuFaceStats::accumulateBand(const GpuRasterizer& raster, const RasterView& view, const RasterBand& band,
                                  vk::GpuTimer* timer) {
    accumulateBand(BandBuffers{&raster.keys(), &raster.cameraVertices(), &raster.indices(), &raster.faceRaster()},
                   view, band, timer);
}

void GpuFaceStats::accumulateBand(const BandBuffers& buffers, const RasterView& view, const RasterBand& band,
                                  vk::GpuTimer* timer) {
    Impl& s = *m_impl;
    s.checkBand(buffers, view, band);
    const IdealFrame& f = view.frame;
    FaceStatsPush push{};
    push.camera = cameraModelGpu(s.camera, f);
    push.ideal_projection = {static_cast<float>(f.fx), static_cast<float>(f.fy), static_cast<float>(f.cx),
                             static_cast<float>(f.cy)};
    push.photo_width = static_cast<uint32_t>(s.camera.width);
    push.photo_height = static_cast<uint32_t>(s.camera.height);
    push.frame_width = static_cast<uint32_t>(f.width);
    push.band_y0 = static_cast<uint32_t>(band.y0);
    push.band_rows = static_cast<uint32_t>(band.height);
    push.face_count = s.face_count;
    push.depth_tolerance = subpixelRelativeTolerance(f);
    push.mode = shader::kSubpixelModeTest;

    const uint64_t runs_per_row = (uint64_t{push.frame_width} + shader::kFaceStatsRunLength - 1) /
                                  shader::kFaceStatsRunLength;
    const uint64_t band_runs = runs_per_row * push.band_rows;
    if (s.runs.size() < band_runs * sizeof(uint32_t)) {  // grows only; the shaders read run_count entries
        s.runs = vk::Buffer(s.ctx, band_runs * sizeof(uint32_t), kStorage, vk::MemoryKind::DeviceLocal,
                            "face stats runs");
        for (vk::DescriptorSet* set : {&s.accumulate_set, &s.subpixel_set, &s.runs_set})
            set->bindBuffer(shader::kFaceStatsBindingRuns, s.runs);
    }
    const vk::BufferView& key_texels =
        s.keys_view.view(s.ctx, *buffers.keys, VK_FORMAT_R32G32_UINT,
                         VkDeviceSize(band.height) * VkDeviceSize(f.width) * sizeof(uint64_t), "face stats keys");
    for (vk::DescriptorSet* set : {&s.accumulate_set, &s.subpixel_set, &s.runs_set}) {
        set->bindTexelBuffer(shader::kFaceStatsBindingKeys, key_texels);
        set->bindBuffer(shader::kFaceStatsBindingCameraVertices, *buffers.camera_vertices);
        set->bindBuffer(shader::kFaceStatsBindingIndices, *buffers.indices);
        set->bindBuffer(shader::kFaceStatsBindingFaceRaster, *buffers.face_raster);
    }
    const uint32_t run_groups = strideGroups(band_runs, shader::kFaceStatsGroupSize);
    const uint32_t face_groups = strideGroups(s.face_count, shader::kFaceStatsGroupSize);
    const bool first_band = !s.have_band;
    // The runs that hold a key first: lavapipe runs a shader's whole code for
    // every vector, so accumulate invocations with empty runs would cost as
    // much as the others; the count sizes the accumulate dispatch.
    s.ctx.submitAndWait([&](VkCommandBuffer cmd) {
        vk::allBeforeBarrier(cmd);
        if (first_band) {
            FaceStatsPush normals_push = push;
            normals_push.mode = shader::kSubpixelModeNormals;
            s.timed(cmd, timer, "face stats normals", s.subpixel_pipeline, s.subpixel_set, normals_push, face_groups);
        }
        vkCmdFillBuffer(cmd, s.run_count.handle(), 0, VK_WHOLE_SIZE, 0);
        vk::transferToComputeBarrier(cmd);
        s.timed(cmd, timer, "face stats runs", s.runs_pipeline, s.runs_set, push, run_groups);
        vk::deviceToHostBarrier(cmd);
    });
    s.run_count.invalidate(0, sizeof(uint32_t));
    uint32_t listed = 0;
    std::memcpy(&listed, s.run_count.mapped(), sizeof(uint32_t));
    s.ctx.submitAndWait([&](VkCommandBuffer cmd) {
        vk::allBeforeBarrier(cmd);
        if (listed > 0) {
            s.timed(cmd, timer, "face stats accumulate", s.accumulate_pipeline, s.accumulate_set, push,
                    strideGroups(listed, shader::kFaceStatsGroupSize));
            vk::computeBarrier(cmd);
        }
        s.timed(cmd, timer, "face stats subpixel", s.subpixel_pipeline, s.subpixel_set, push, face_groups);
    });
    s.frame = f;
    s.last_push = push;
    s.have_band = true;
}

std::vector<FaceViewStats> GpuFaceStats::finishPhoto(uint32_t photo_index, const std::vector<FaceRaster>& faces) {
    Impl& s = *m_impl;
    if (!s.photo_open) throw Error("photo statistics: finishPhoto called without beginPhoto");
    if (faces.size() != s.face_count)
        throw Error(cat("photo statistics: expected the FaceRaster of each of the ", s.face_count, " faces, got ",
                        faces.size()));
    finishPhotoSums(s.host_sums);
    return compactFaceStats(s.host_sums, faces, photo_index);
}

void GpuFaceStats::finishPhotoSums(FaceStatsSums& sums) {
    Impl& s = *m_impl;
    if (!s.photo_open) throw Error("photo statistics: finishPhotoSums called without beginPhoto");
    s.photo_open = false;
    if (!s.have_band || s.face_count == 0) {  // nothing accumulated: no face seen, all sums zero
        sums = FaceStatsSums(s.face_count);
        return;
    }
    if (sums.visible.size() != s.face_count) sums = FaceStatsSums(s.face_count);
    s.have_band = false;
    FaceStatsPush push = s.last_push;
    push.mode = shader::kSubpixelModeSample;
    // One submission: the samples, then (without shared memory) every sum
    // copied into the readback buffer; then one pass over mapped memory.
    s.ctx.submitAndWait([&](VkCommandBuffer cmd) {
        vk::allBeforeBarrier(cmd);
        s.timed(cmd, nullptr, nullptr, s.subpixel_pipeline, s.subpixel_set, push,
                strideGroups(s.face_count, shader::kFaceStatsGroupSize));
        if (!s.host_memory) {
            vk::computeToTransferBarrier(cmd);
            VkDeviceSize offset = 0;
            for (size_t i = 0; i < s.sums.size(); ++i) {
                const VkBufferCopy region{0, offset, s.sum_bytes[i]};
                vkCmdCopyBuffer(cmd, s.sums[i].handle(), s.readback.handle(), 1, &region);
                offset += s.sum_bytes[i];
            }
        }
        vk::deviceToHostBarrier(cmd);
    });
    const std::array<void*, 7> out{sums.gmi.data(), sums.cos.data(), sums.r.data(),       sums.g.data(),
                                   sums.b.data(),   sums.visible.data(), sums.subpixel.data()};
    VkDeviceSize offset = 0;
    for (size_t i = 0; i < s.sums.size(); ++i) {
        const size_t element = i < 5 ? sizeof(uint64_t) : sizeof(uint32_t);
        const size_t n = size_t{s.face_count} * element;
        if (s.host_memory) {
            s.sums[i].invalidate(0, n);
            std::memcpy(out[i], s.sums[i].mapped(), n);
        } else {
            s.readback.invalidate(offset, n);
            std::memcpy(out[i], s.readback.mapped() + offset, n);
        }
        offset += s.sum_bytes[i];
    }
}

}  // namespace vktex
