#include "texturing/texel_sampler.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <future>
#include <optional>
#include <span>
#include <utility>

#include "core/error.h"
#include "spv/texel_compact_spv.h"
#include "spv/texel_consistency_sample_spv.h"
#include "spv/texel_sample_spv.h"
#include "texel_consistency_shared.h"
#include "texel_sample_shared.h"
#include "texturing/evidence_cpu.h"
#include "texturing/photo_noise.h"
#include "texturing/silhouette_map.h"
#include "visibility/face_stats_cpu.h"
#include "vk/barriers.h"
#include "vk/buffer.h"
#include "vk/buffer_view.h"
#include "vk/descriptor_set.h"
#include "vk/pipeline.h"
#include "vk/transfer.h"

namespace vktex {
namespace {

using shader::TexelAffineGpu;
using shader::TexelFaceGpu;
using shader::TexelPhotoParams;
using shader::TexelSamplePush;

constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
constexpr uint32_t kTile = shader::kTexelTileSide;
static_assert(kMaxTexelCandidates == shader::kMaxCandidateRank + 1);

uint32_t tilesAcross(int extent) { return (static_cast<uint32_t>(extent) + kTile - 1) / kTile; }

// The affine map page texel position -> 3D point of one face (see
// TexelFaceGpu), solved in double. A face whose page triangle is degenerate
// (it owns at most its centroid texel) maps every texel to its centroid.
TexelFaceGpu faceMap(const FaceTexels& t, const glm::dvec3 p[3]) {
    const glm::dvec2 e1 = t.corners[1] - t.corners[0];
    const glm::dvec2 e2 = t.corners[2] - t.corners[0];
    const double det = e1.x * e2.y - e1.y * e2.x;
    const double scale = std::max({std::abs(e1.x), std::abs(e1.y), std::abs(e2.x), std::abs(e2.y), 1e-300});
    TexelFaceGpu out{};
    if (!(std::abs(det) > 1e-12 * scale * scale)) {
        const glm::dvec3 c = (p[0] + p[1] + p[2]) / 3.0;
        out.p0 = glm::vec4(glm::vec3(c), 0.0f);
        return out;
    }
    const glm::dvec3 db = p[1] - p[0], dc = p[2] - p[0];
    const glm::dvec3 pu = (db * e2.y - dc * e1.y) / det;
    const glm::dvec3 pv = (dc * e1.x - db * e2.x) / det;
    const glm::dvec3 p0 = p[0] - pu * t.corners[0].x - pv * t.corners[0].y;
    out.p0 = glm::vec4(glm::vec3(p0), 0.0f);
    out.pu = glm::vec4(glm::vec3(pu), 0.0f);
    out.pv = glm::vec4(glm::vec3(pv), 0.0f);
    return out;
}

// A pass's layout: the per-photo parameters a uniform buffer, the arrays it
// only reads texel buffers (vk/buffer_view.h says why), the rest storage
// buffers. The compact pass reads the texel codes and the tile list, and
// writes the work list the sample pass reads; the sample pass writes the
// texels; the consistency evidence pass reads the tile list and writes the
// evidence slots. A binding a pass does not use keeps the kind of its stub.
enum class TexelPass { Compact, Sample, Evidence };

std::vector<vk::BindingKind> texelBindings(TexelPass pass) {
    using enum vk::BindingKind;
    std::vector<vk::BindingKind> kinds(shader::kTexelBindingCount, StorageBuffer);
    kinds[shader::kTexelBindingParams] = UniformBuffer;
    for (uint32_t b : {shader::kTexelBindingOwner, shader::kTexelBindingRanks, shader::kTexelBindingKeys,
                       shader::kTexelBindingPhoto, shader::kTexelBindingVerdicts, shader::kTexelBindingReps,
                       shader::kTexelBindingCheckRanks})
        kinds[b] = UniformTexelBuffer;
    if (pass == TexelPass::Compact) {
        kinds[shader::kTexelBindingTexels] = UniformTexelBuffer;
        kinds[shader::kTexelBindingTiles] = UniformTexelBuffer;
    } else if (pass == TexelPass::Sample) {
        kinds[shader::kTexelBindingWork] = UniformTexelBuffer;
        kinds[shader::kTexelBindingFaces] = UniformTexelBuffer;
        kinds[shader::kTexelBindingSilhouette] = UniformTexelBuffer;
    } else {
        kinds[shader::kTexelBindingTiles] = UniformTexelBuffer;
        kinds[shader::kTexelBindingFaces] = UniformTexelBuffer;
        kinds[shader::kTexelBindingSilhouette] = UniformTexelBuffer;
    }
    return kinds;
}

constexpr VkBufferUsageFlags kTexels = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;

// Per tile (CSR over tile indices, empty: none), photos a tile needs beyond
// its owners' candidates.
struct TileExtras {
    std::vector<uint32_t> offsets, photos;
};

}  // namespace

struct GpuTexelSampler::Impl {
    vk::Context& ctx;
    uint32_t face_count = 0;
    TexelCandidates candidates;
    TexelSamplerOptions options;
    vk::ComputePipeline pipeline;
    vk::ComputePipeline compact_pipeline;
    // The compact pass's output: page texel indices and their count.
    vk::Buffer work, work_count;
    vk::BufferView work_texels;
    struct Page {
        int width = 0, height = 0;
        vk::Buffer owner, texels, tiles, accum;
        vk::BufferView owner_texels, texel_codes, tile_texels;  // texel-buffer views of owner, texels, tiles
        vk::DescriptorSet set, compact_set;
        vk::DescriptorSet evidence_set;  // the consistency test's evidence pass (test on)
        vk::Buffer evidence_blocks;      // its list of blocks for the current photo
        vk::BufferView evidence_block_texels;
        // Per photo index, the blocks whose representative face checks it:
        // blocks_of_photo[offsets[p] .. offsets[p + 1]) (freed at resolve).
        std::vector<uint32_t> evidence_offsets, blocks_of_photo;
        // Per photo index, the tiles to sample.
        std::vector<std::vector<uint32_t>> tiles_of_photo;
    };
    std::vector<Page> pages;
    vk::Buffer faces, ranks, photo, params;
    vk::BufferView face_map_texels, rank_texels;
    vk::BufferView photo_texels;  // the photo's packed RGBA8 as R32_UINT texels, remade with `photo`
    // The silhouette guard's per-band map (guard on), else a stub binding.
    std::optional<GpuSilhouetteMap> silhouette;
    vk::Buffer silhouette_stub;
    // The band's keys as a texel buffer (sampleBand: the rasterizer's buffer),
    // and a one-texel stub for the texel-buffer bindings a pass never reads.
    vk::BufferViewCache keys_view;
    vk::BufferView stub_texels;
    // Affine mode: per face its page corners and local 3D corners (to map
    // each photo's corner projections), and the per-photo maps.
    std::vector<FaceTexels> face_texels;
    std::vector<std::array<glm::dvec3, 3>> face_points;
    vk::Buffer affine;
    void writeAffineMaps(const Camera& camera, const RasterView& view, const uint32_t* face_ranks);
    // The per-texel consistency test (options.consistency.enabled): its
    // evidence pass, and the blocks, evidence and verdicts.
    std::optional<vk::ComputePipeline> evidence_pipeline;
    std::unique_ptr<GpuTexelConsistency> consistency;
    ConsistencyFaces consistency_faces;
    void allocateTexels(Page& page);
    // Shared by sampleBand and gatherConsistency: the band's bounds, the
    // band's silhouette map (built once per photo, before the first page
    // that needs it, into the sample or the evidence sets), the band's keys
    // in a set, and the push constants of a page and band.
    void checkBand(const RasterBand& band, const char* call) const;
    void buildSilhouetteMap(const RasterBand& band, bool evidence);
    void bindBandKeys(vk::DescriptorSet& set, const vk::Buffer& keys, const RasterBand& band);
    TexelSamplePush bandPush(const Page& page, const RasterBand& band) const;
    void buildTileLists(Page& page, const uint32_t* owner, const TexelCandidates& c, const TileExtras* extras = nullptr);
    // Per face, this photo's slot among its checked candidates (consistency test).
    vk::Buffer check_ranks;
    vk::BufferView check_rank_texels;
    size_t extended_faces = 0;
    // Per photo index, the blocks it gathers consistency evidence for.
    std::vector<uint64_t> evidence_block_count;
    // consistency.cpu_check: the face maps kept on the host, and what the
    // comparison of the evidence with its CPU reference found.
    std::vector<TexelFaceGpu> host_face_maps;
    EvidenceCheck evidence_check;
    void checkEvidence(size_t page, const std::span<const uint32_t> listed, const vk::Buffer& keys, const RasterBand& band);
    void setUpConsistency(std::vector<ConsistencyBlocks> blocks);
    uint32_t photo_count = 0;
    bool host_memory = false;  // a CPU device: host-visible memory is what the shaders read anyway
    // Between beginPhoto and the next beginPhoto.
    bool photo_open = false;
    uint32_t current_photo = 0;
    int frame_height = 0, frame_width = 0;

    Impl(vk::Context& context, TexelCandidates c, const TexelSamplerOptions& o)
        : ctx(context),
          candidates(std::move(c)),
          options(o),
          pipeline(context, "texel_sample", texel_sample_spv, texelBindings(TexelPass::Sample),
                   sizeof(TexelSamplePush)),
          compact_pipeline(context, "texel_compact", texel_compact_spv, texelBindings(TexelPass::Compact),
                           sizeof(TexelSamplePush)),
          host_memory(context.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU) {}
};

namespace {
// Per photo, the tiles (index ty * tiles_x + tx, increasing) of tile rows
// [ty0, ty1) of a page whose owners have the photo among their candidates, or
// whose `extras` name it.
std::vector<std::vector<uint32_t>> tileLists(const uint32_t* owner, int width, int height,
                                             const TexelCandidates& candidates, uint32_t photo_count, uint32_t ty0,
                                             uint32_t ty1, const TileExtras* extras = nullptr) {
    std::vector<std::vector<uint32_t>> lists(photo_count);
    std::vector<uint32_t> photos_here;
    const uint32_t tiles_x = tilesAcross(width);
    for (uint32_t ty = ty0; ty < ty1; ++ty) {
        for (uint32_t tx = 0; tx < tiles_x; ++tx) {
            photos_here.clear();
            if (extras && !extras->offsets.empty()) {
                const size_t t = size_t(ty) * tiles_x + tx;
                photos_here.insert(photos_here.end(), extras->photos.begin() + extras->offsets[t],
                                   extras->photos.begin() + extras->offsets[t + 1]);
            }
            uint32_t last_owner = AtlasPageMap::kFree;
            const uint32_t y1 = std::min<uint32_t>((ty + 1) * kTile, static_cast<uint32_t>(height));
            const uint32_t x1 = std::min<uint32_t>((tx + 1) * kTile, static_cast<uint32_t>(width));
            for (uint32_t y = ty * kTile; y < y1; ++y) {
                const uint32_t* row = owner + static_cast<size_t>(y) * static_cast<size_t>(width);
                for (uint32_t x = tx * kTile; x < x1; ++x) {
                    const uint32_t own = row[x];
                    if (own == AtlasPageMap::kFree || own == last_owner) continue;
                    last_owner = own;
                    const uint32_t f = own - 1;
                    for (uint32_t i = candidates.offsets[f]; i < candidates.offsets[f + 1]; ++i)
                        photos_here.push_back(candidates.photos[i]);
                }
            }
            std::sort(photos_here.begin(), photos_here.end());
            photos_here.erase(std::unique(photos_here.begin(), photos_here.end()), photos_here.end());
            for (uint32_t p : photos_here) lists[p].push_back(ty * tiles_x + tx);
        }
    }
    return lists;
}
}  // namespace

GpuTexelSampler::GpuTexelSampler(vk::Context& context, AtlasRaster& raster, const Mesh& mesh,
                                 const RasterMesh& raster_mesh, TexelCandidates candidates_in,
                                 const TexelSamplerOptions& options)
    : m_impl(std::make_unique<Impl>(context, std::move(candidates_in), options)) {
    const TexelCandidates& candidates = m_impl->candidates;
    Impl& s = *m_impl;
    if (!(options.depth_tolerance_px >= 0.0) || !std::isfinite(options.depth_tolerance_px))
        throw Error(cat("texel sampling: the depth tolerance must be a finite number of pixels >= 0, got ",
                        options.depth_tolerance_px));
    if (options.blend && options.affine)
        throw Error("texel sampling: blend mode needs the rectified transfer, not the affine one");
    if (options.silhouette_px > kMaxSilhouettePx)
        throw Error(cat("texel sampling: the silhouette guard reaches ", options.silhouette_px,
                        " pixels; expected at most ", kMaxSilhouettePx, " (or negative: off)"));
    for (const std::vector<glm::vec3>* gains : {&options.photo_gains, &options.evidence_gains})
        for (size_t p = 0; p < gains->size(); ++p)
            for (int c = 0; c < 3; ++c)
                if (!((*gains)[p][c] > 0.0f) || !std::isfinite((*gains)[p][c]))
                    throw Error(cat("texel sampling: photo ", p, " has exposure gain ", (*gains)[p][c], " in channel ",
                                    c, "; expected a finite value > 0"));
    if (options.consistency.enabled) {
        if (!options.depth_test || options.affine)
            throw Error("texel sampling: the consistency test needs the per-texel depth test and the rectified transfer");
        if (options.chart_of_face.size() != mesh.faces.size())
            throw Error(cat("texel sampling: the consistency test needs a chart for each of the ", mesh.faces.size(),
                            " faces, got ", options.chart_of_face.size()));
        checkTexelConsistencyOptions(options.consistency);
    }
    std::vector<ConsistencyBlocks> consistency_blocks;
    s.face_count = static_cast<uint32_t>(mesh.faces.size());
    if (raster.faces.size() != mesh.faces.size())
        throw Error(cat("texel sampler: the atlas raster has ", raster.faces.size(), " faces, the mesh ",
                        mesh.faces.size()));
    if (candidates.offsets.size() != mesh.faces.size() + 1 || candidates.offsets.back() != candidates.photos.size())
        throw Error(cat("texel sampler: expected candidate offsets for ", mesh.faces.size(), " faces"));
    for (size_t f = 0; f < mesh.faces.size(); ++f)
        if (candidates.offsets[f + 1] - candidates.offsets[f] > shader::kMaxCandidateRank + 1)
            throw Error(cat("texel sampler: face ", f, " has more than ", shader::kMaxCandidateRank + 1,
                            " candidate photos"));
    for (uint32_t p : candidates.photos) s.photo_count = std::max(s.photo_count, p + 1);
    if (options.consistency.enabled) {
        const TexelCandidates& checked = s.options.checked_candidates;
        if (checked.offsets.size() != mesh.faces.size() + 1 || checked.offsets.back() != checked.photos.size())
            throw Error(cat("texel sampler: expected checked candidate offsets for ", mesh.faces.size(), " faces"));
        for (size_t f = 0; f < mesh.faces.size(); ++f)
            if (checked.offsets[f + 1] < checked.offsets[f] ||
                checked.offsets[f + 1] - checked.offsets[f] > shader::kMaxCandidateRank + 1)
                throw Error(cat("texel sampler: face ", f, " has more than ", shader::kMaxCandidateRank + 1,
                                " checked candidate photos"));
        for (uint32_t p : checked.photos) s.photo_count = std::max(s.photo_count, p + 1);
    }

    // Per-face maps, relative to the raster origin (the frame RasterView's
    // translation is expressed in).
    std::vector<TexelFaceGpu> maps(std::max<size_t>(mesh.faces.size(), 1));
    for (size_t f = 0; f < mesh.faces.size(); ++f) {
        if (raster.faces[f].page == FaceTexels::kNoPage) continue;
        const glm::dvec3 p[3] = {mesh.positions[mesh.faces[f][0]] - raster_mesh.origin,
                                 mesh.positions[mesh.faces[f][1]] - raster_mesh.origin,
                                 mesh.positions[mesh.faces[f][2]] - raster_mesh.origin};
        maps[f] = faceMap(raster.faces[f], p);
    }
    // One entry per face in affine mode (rewritten per photo), else a stub
    // the binding can point at.
    const size_t affine_entries = options.affine ? std::max<size_t>(mesh.faces.size(), 1) : 1;
    s.affine = vk::Buffer(s.ctx, affine_entries * sizeof(TexelAffineGpu), kStorage, vk::MemoryKind::HostVisible,
                          "texel affine maps");
    std::memset(s.affine.mapped(), 0, affine_entries * sizeof(TexelAffineGpu));
    s.affine.flush();
    if (options.affine) {
        s.face_texels = raster.faces;
        s.face_points.resize(mesh.faces.size());
        for (size_t f = 0; f < mesh.faces.size(); ++f)
            for (int k = 0; k < 3; ++k) s.face_points[f][k] = mesh.positions[mesh.faces[f][k]] - raster_mesh.origin;
    }
    const VkDeviceSize map_bytes = maps.size() * sizeof(TexelFaceGpu);
    if (options.consistency.enabled && options.consistency.cpu_check) s.host_face_maps = maps;
    s.faces = vk::Buffer(s.ctx, map_bytes, kStorage | kTexels | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                         vk::MemoryKind::DeviceLocal, "texel face maps");
    vk::upload(s.ctx, s.faces, maps.data(), map_bytes);
    s.face_map_texels = vk::BufferView(s.ctx, s.faces, VK_FORMAT_R32G32B32A32_SFLOAT, 0, map_bytes, "texel face maps");
    s.ranks = vk::Buffer(s.ctx, std::max<size_t>(mesh.faces.size(), 1) * sizeof(uint32_t), kTexels,
                         vk::MemoryKind::HostVisible, "texel ranks");
    s.rank_texels = vk::BufferView(s.ctx, s.ranks, VK_FORMAT_R32_UINT, 0, s.ranks.size(), "texel ranks");
    s.check_ranks = vk::Buffer(s.ctx, options.consistency.enabled ? s.ranks.size() : 4, kTexels,
                               vk::MemoryKind::HostVisible, "texel check ranks");
    std::memset(s.check_ranks.mapped(), 0xFF, s.check_ranks.size());
    s.check_ranks.flush();
    s.check_rank_texels =
        vk::BufferView(s.ctx, s.check_ranks, VK_FORMAT_R32_UINT, 0, s.check_ranks.size(), "texel check ranks");
    s.params = vk::Buffer(s.ctx, sizeof(TexelPhotoParams), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                          vk::MemoryKind::HostVisible, "texel params");

    constexpr uint32_t kTileTexels = shader::kTexelTileSide * shader::kTexelTileSide;
    if (options.work_chunk_tiles == 0) throw Error("texel sampler: the work list must hold at least one tile");
    s.work = vk::Buffer(s.ctx, VkDeviceSize{options.work_chunk_tiles} * kTileTexels * sizeof(uint32_t),
                        kStorage | kTexels, vk::MemoryKind::DeviceLocal, "texel work list");
    s.work_texels = vk::BufferView(s.ctx, s.work, VK_FORMAT_R32_UINT, 0, s.work.size(), "texel work list");
    s.work_count = vk::Buffer(s.ctx, sizeof(uint32_t), kStorage | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                              vk::MemoryKind::HostVisible, "texel work count");

    if (options.silhouette_px >= 0) s.silhouette.emplace(s.ctx);
    s.silhouette_stub = vk::Buffer(s.ctx, 16, kStorage | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT,
                                   vk::MemoryKind::DeviceLocal, "silhouette map stub");
    s.stub_texels = vk::BufferView(s.ctx, s.silhouette_stub, VK_FORMAT_R32_UINT, 0, 4, "texel stub");

    const VkDeviceSize range = s.ctx.limits().maxStorageBufferRange;
    for (size_t k = 0; k < raster.pages.size(); ++k) {
        AtlasPageMap& map = raster.pages[k];
        Impl::Page page;
        page.width = map.width;
        page.height = map.height;
        const VkDeviceSize bytes = VkDeviceSize(map.width) * VkDeviceSize(map.height) * sizeof(uint32_t);
        if (bytes == 0 || map.owner.size() != static_cast<size_t>(map.width) * map.height)
            throw Error(cat("texel sampler: atlas page ", k, " is empty or its owner map has the wrong size"));
        const VkDeviceSize largest = options.blend ? bytes / kTexelBytes * kBlendBytesPerTexel : bytes;
        if (largest > range)
            throw Error(cat("texel sampler: atlas page ", k, " (", map.width, "x", map.height, ") needs ", largest,
                            " bytes in one buffer, more than this device's maxStorageBufferRange of ", range, " bytes"));
        // On a CPU device the pages live in mapped host memory: no staging
        // copies of tens of megabytes each way, and half the peak memory.
        const vk::MemoryKind kind = s.host_memory ? vk::MemoryKind::HostVisible : vk::MemoryKind::DeviceLocal;
        const VkBufferUsageFlags usage =
            kStorage | kTexels | VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
        page.owner = vk::Buffer(s.ctx, bytes, usage, kind, "atlas owner map");
        page.owner_texels = vk::BufferView(s.ctx, page.owner, VK_FORMAT_R32_UINT, 0, bytes, "atlas owner map");
        // The sampler holds the owner map now (takeOwner gives it back): the
        // host copy goes as soon as the device's exists (on a CPU device the
        // tile scan below reads the mapped one), so the two largest arrays of
        // a job never exist three times at once.
        const uint32_t* owner = map.owner.data();
        if (s.host_memory) {
            std::memcpy(page.owner.mapped(), map.owner.data(), bytes);
            page.owner.flush();
            std::vector<uint32_t>().swap(map.owner);
            owner = reinterpret_cast<const uint32_t*>(page.owner.mapped());
        } else {
            vk::upload(s.ctx, page.owner, map.owner.data(), bytes);
        }

        // The tiles each photo works on: with the consistency test, first
        // those of its evidence (the checked candidates), the sampling ones
        // once it is resolved (resolveConsistency).
        if (!options.consistency.enabled) s.buildTileLists(page, owner, candidates);
        if (options.consistency.enabled) consistency_blocks.push_back(consistencyBlocks(owner, map.width, map.height));
        std::vector<uint32_t>().swap(map.owner);  // (already gone on a CPU device)
        // The band's keys, the photo and the silhouette map reach the sample
        // pass's set later (sampleBand, beginPhoto); the compact pass never
        // reads them and keeps stubs (texelBindings has each pass's kinds).
        page.set = vk::DescriptorSet(s.ctx, s.pipeline);
        page.compact_set = vk::DescriptorSet(s.ctx, s.compact_pipeline);
        for (vk::DescriptorSet* set : {&page.set, &page.compact_set}) {
            set->bindTexelBuffer(shader::kTexelBindingOwner, page.owner_texels);
            set->bindTexelBuffer(shader::kTexelBindingRanks, s.rank_texels);
            set->bindUniformBuffer(shader::kTexelBindingParams, s.params);
            set->bindBuffer(shader::kTexelBindingAffine, s.affine);
            set->bindBuffer(shader::kTexelBindingWorkCount, s.work_count);
            // The consistency test's bindings: stubs until its verdicts exist.
            set->bindTexelBuffer(shader::kTexelBindingVerdicts, s.stub_texels);
            set->bindTexelBuffer(shader::kTexelBindingReps, s.stub_texels);
            set->bindTexelBuffer(shader::kTexelBindingCheckRanks, s.check_rank_texels);
            set->bindBuffer(shader::kTexelBindingSlots, s.silhouette_stub);
        }
        page.compact_set.bindTexelBuffer(shader::kTexelBindingKeys, s.stub_texels);
        page.compact_set.bindTexelBuffer(shader::kTexelBindingPhoto, s.stub_texels);
        // (With the consistency test, the tile lists come at resolveConsistency.)
        page.compact_set.bindTexelBuffer(shader::kTexelBindingTiles, page.tiles.valid() ? page.tile_texels : s.stub_texels);
        page.compact_set.bindBuffer(shader::kTexelBindingWork, s.work);
        page.compact_set.bindBuffer(shader::kTexelBindingFaces, s.faces);
        page.compact_set.bindBuffer(shader::kTexelBindingSilhouette, s.silhouette_stub);
        page.set.bindBuffer(shader::kTexelBindingTiles, page.tiles.valid() ? page.tiles : s.silhouette_stub);
        page.set.bindTexelBuffer(shader::kTexelBindingWork, s.work_texels);
        page.set.bindTexelBuffer(shader::kTexelBindingFaces, s.face_map_texels);
        page.set.bindTexelBuffer(shader::kTexelBindingSilhouette, s.stub_texels);
        // Without the consistency test the texels exist from the start; with
        // it they come once its evidence is resolved (resolveConsistency), so
        // the evidence and the texels are never held at once.
        if (!options.consistency.enabled) s.allocateTexels(page);
        s.pages.push_back(std::move(page));
    }
    if (options.consistency.enabled) s.setUpConsistency(std::move(consistency_blocks));
}

// Which photos each tile needs: the union of its owners' candidates, tile rows
// split between two threads (their lists are concatenated in row order, so
// the result is one thread's). (Re)makes the page's tile buffer to hold the
// longest list; the descriptor sets are bound to it by the caller.
void GpuTexelSampler::Impl::buildTileLists(Page& page, const uint32_t* owner, const TexelCandidates& c,
                                           const TileExtras* extras) {
    Impl& s = *this;
    const uint32_t tiles_y = tilesAcross(page.height);
    const uint32_t mid = tiles_y / 2;
    auto lower = std::async(std::launch::async, [&] {
        return tileLists(owner, page.width, page.height, c, s.photo_count, mid, tiles_y, extras);
    });
    page.tiles_of_photo = tileLists(owner, page.width, page.height, c, s.photo_count, 0, mid, extras);
    std::vector<std::vector<uint32_t>> rest = lower.get();
    for (uint32_t p = 0; p < s.photo_count; ++p)
        page.tiles_of_photo[p].insert(page.tiles_of_photo[p].end(), rest[p].begin(), rest[p].end());
    size_t max_tiles = 1;
    for (const auto& list : page.tiles_of_photo) max_tiles = std::max(max_tiles, list.size());
    if (page.tiles.valid() && page.tiles.size() >= max_tiles * sizeof(uint32_t)) return;
    page.tile_texels = vk::BufferView();
    page.tiles = vk::Buffer(s.ctx, max_tiles * sizeof(uint32_t), kStorage | kTexels, vk::MemoryKind::HostVisible,
                            "atlas tile list");
    page.tile_texels = vk::BufferView(s.ctx, page.tiles, VK_FORMAT_R32_UINT, 0, page.tiles.size(), "atlas tile list");
}

void GpuTexelSampler::Impl::allocateTexels(Page& page) {
    Impl& s = *this;
    const VkDeviceSize bytes = VkDeviceSize(page.width) * VkDeviceSize(page.height) * sizeof(uint32_t);
    const vk::MemoryKind kind = s.host_memory ? vk::MemoryKind::HostVisible : vk::MemoryKind::DeviceLocal;
    const VkBufferUsageFlags usage =
        kStorage | kTexels | VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
    page.texels = vk::Buffer(s.ctx, bytes, usage, kind, "atlas texels");
    page.texel_codes = vk::BufferView(s.ctx, page.texels, VK_FORMAT_R32_UINT, 0, bytes, "atlas texels");
    const VkDeviceSize accum_bytes = s.options.blend ? bytes / kTexelBytes * kBlendBytesPerTexel : 16;
    page.accum = vk::Buffer(s.ctx, accum_bytes, usage, kind, "atlas blend sums");
    if (s.host_memory) {
        std::memset(page.texels.mapped(), 0, bytes);
        page.texels.flush();
        std::memset(page.accum.mapped(), 0, accum_bytes);
        page.accum.flush();
    } else {
        vk::fill(s.ctx, page.texels, 0);
        vk::fill(s.ctx, page.accum, 0);
    }
    for (vk::DescriptorSet* set : {&page.set, &page.compact_set}) set->bindBuffer(shader::kTexelBindingAccum, page.accum);
    page.set.bindBuffer(shader::kTexelBindingTexels, page.texels);
    page.compact_set.bindTexelBuffer(shader::kTexelBindingTexels, page.texel_codes);
}

void GpuTexelSampler::Impl::setUpConsistency(std::vector<ConsistencyBlocks> blocks) {
    Impl& s = *this;
    s.consistency_faces = ConsistencyFaces{&s.options.checked_candidates, &s.options.chart_of_face};
    s.consistency = std::make_unique<GpuTexelConsistency>(s.ctx, std::move(blocks), s.consistency_faces,
                                                          s.options.consistency, s.photo_count);
    // Per page and photo, the blocks whose representative face checks the
    // photo (counted, then listed: CSR by photo, blocks ascending).
    s.evidence_block_count.assign(s.photo_count, 0);
    const TexelCandidates& checked = s.options.checked_candidates;
    for (size_t k = 0; k < s.pages.size(); ++k) {
        const std::vector<uint32_t>& reps = s.consistency->blocks(k).reps;
        const auto eachChecked = [&](auto visit) {
            for (size_t b = 0; b < reps.size(); ++b) {
                if (reps[b] == 0u) continue;
                const uint32_t f = (reps[b] >> 4) - 1;
                const uint32_t n = std::min(checked.offsets[f + 1] - checked.offsets[f], shader::kConsistencySlots);
                for (uint32_t i = 0; i < n; ++i) visit(checked.photos[checked.offsets[f] + i], uint32_t(b));
            }
        };
        Page& page = s.pages[k];
        page.evidence_offsets.assign(s.photo_count + 1, 0);
        eachChecked([&](uint32_t p, uint32_t) { ++page.evidence_offsets[p + 1]; });
        for (uint32_t p = 0; p < s.photo_count; ++p) {
            s.evidence_block_count[p] += page.evidence_offsets[p + 1];
            page.evidence_offsets[p + 1] += page.evidence_offsets[p];
        }
        page.blocks_of_photo.resize(page.evidence_offsets.back());
        std::vector<uint32_t> cursor(page.evidence_offsets.begin(), page.evidence_offsets.end() - 1);
        eachChecked([&](uint32_t p, uint32_t b) { page.blocks_of_photo[cursor[p]++] = b; });
    }
    s.evidence_pipeline.emplace(s.ctx, "texel_consistency_sample", texel_consistency_sample_spv,
                                texelBindings(TexelPass::Evidence), sizeof(TexelSamplePush));
    for (size_t k = 0; k < s.pages.size(); ++k) {
        Page& page = s.pages[k];
        page.evidence_set = vk::DescriptorSet(s.ctx, *s.evidence_pipeline);
        vk::DescriptorSet& set = page.evidence_set;
        set.bindTexelBuffer(shader::kTexelBindingOwner, page.owner_texels);
        set.bindTexelBuffer(shader::kTexelBindingRanks, s.rank_texels);
        set.bindUniformBuffer(shader::kTexelBindingParams, s.params);
        set.bindBuffer(shader::kTexelBindingAffine, s.affine);
        set.bindBuffer(shader::kTexelBindingAccum, s.silhouette_stub);
        set.bindBuffer(shader::kTexelBindingTexels, s.silhouette_stub);
        set.bindBuffer(shader::kTexelBindingWork, s.work);
        set.bindBuffer(shader::kTexelBindingWorkCount, s.work_count);
        set.bindTexelBuffer(shader::kTexelBindingTiles, s.stub_texels);  // the block list, per photo
        set.bindTexelBuffer(shader::kTexelBindingFaces, s.face_map_texels);
        set.bindTexelBuffer(shader::kTexelBindingKeys, s.stub_texels);
        set.bindTexelBuffer(shader::kTexelBindingPhoto, s.stub_texels);
        set.bindTexelBuffer(shader::kTexelBindingSilhouette, s.stub_texels);
        set.bindTexelBuffer(shader::kTexelBindingVerdicts, s.stub_texels);
        set.bindTexelBuffer(shader::kTexelBindingReps, s.consistency->repTexels(k));
        set.bindTexelBuffer(shader::kTexelBindingCheckRanks, s.check_rank_texels);
        set.bindBuffer(shader::kTexelBindingSlots, s.consistency->slots(k));
    }
}

GpuTexelSampler::~GpuTexelSampler() = default;

bool GpuTexelSampler::mayNeedPhoto(uint32_t photo) const {
    const Impl& s = *m_impl;
    if (!s.consistency || s.consistency->resolved()) return needsPhoto(photo);
    const auto has = [photo](const TexelCandidates& c) {
        return std::find(c.photos.begin(), c.photos.end(), photo) != c.photos.end();
    };
    return has(s.options.checked_candidates) || has(s.candidates);
}

bool GpuTexelSampler::needsPhoto(uint32_t photo) const {
    const Impl& s = *m_impl;
    if (s.consistency && !s.consistency->resolved())
        return photo < s.evidence_block_count.size() && s.evidence_block_count[photo] > 0;
    return tilesOfPhoto(photo) > 0;
}

uint64_t GpuTexelSampler::tilesOfPhoto(uint32_t photo) const {
    uint64_t n = 0;
    for (const Impl::Page& page : m_impl->pages)
        if (photo < page.tiles_of_photo.size()) n += page.tiles_of_photo[photo].size();
    return n;
}

// Affine mode: per candidate face, the affine map page texel -> photo pixel
// through the three corners' projections (full camera model), solved in
// double; faces with a corner behind the camera are marked invalid.
void GpuTexelSampler::Impl::writeAffineMaps(const Camera& camera, const RasterView& view, const uint32_t* face_ranks) {
    Impl& s = *this;
    auto* maps = reinterpret_cast<TexelAffineGpu*>(s.affine.mapped());
    glm::dmat3 rotation;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) rotation[c][r] = view.rotation_rows[r][c];
    const glm::dvec3 translation(view.translation);
    for (uint32_t f = 0; f < s.face_count; ++f) {
        maps[f] = TexelAffineGpu{};
        const FaceTexels& t = s.face_texels[f];
        if (face_ranks[f] == shader::kNotCandidate || t.page == FaceTexels::kNoPage) continue;
        glm::dvec2 pix[3];
        bool valid = true;
        for (int k = 0; k < 3 && valid; ++k) {
            const std::optional<glm::dvec2> p = camera.project(rotation * s.face_points[f][k] + translation);
            valid = p.has_value() && (rotation * s.face_points[f][k] + translation).z > double(view.near_plane);
            if (valid) pix[k] = *p;
        }
        const glm::dvec2 e1 = t.corners[1] - t.corners[0];
        const glm::dvec2 e2 = t.corners[2] - t.corners[0];
        const double det = e1.x * e2.y - e1.y * e2.x;
        if (!valid || !(std::abs(det) > 0.0)) {
            if (valid) {  // a degenerate page triangle: its centroid texel takes the corners' mean
                const glm::dvec2 c = (pix[0] + pix[1] + pix[2]) / 3.0;
                maps[f].a = glm::vec4(float(c.x), float(c.y), 0.0f, 0.0f);
                maps[f].b = glm::vec4(0.0f, 0.0f, 1.0f, 0.0f);
            }
            continue;
        }
        const glm::dvec2 db = pix[1] - pix[0], dc = pix[2] - pix[0];
        const glm::dvec2 du = (db * e2.y - dc * e1.y) / det;
        const glm::dvec2 dv = (dc * e1.x - db * e2.x) / det;
        const glm::dvec2 a0 = pix[0] - du * t.corners[0].x - dv * t.corners[0].y;
        maps[f].a = glm::vec4(float(a0.x), float(a0.y), float(du.x), float(du.y));
        maps[f].b = glm::vec4(float(dv.x), float(dv.y), 1.0f, 0.0f);
    }
    s.affine.flush();
}

void GpuTexelSampler::beginPhoto(uint32_t photo_index, const Photo& image, const Camera& camera,
                                 const RasterView& view) {
    Impl& s = *m_impl;
    s.photo_open = false;
    camera.validate();
    checkPhotoMatchesCamera(image, camera);
    const VkDeviceSize bytes = packedPhotoBytes(image, s.ctx.limits().maxStorageBufferRange, "texel sampling");
    if (!s.photo.valid() || s.photo.size() < bytes) {
        s.photo_texels = vk::BufferView();
        s.photo = vk::Buffer(s.ctx, bytes, kTexels, vk::MemoryKind::HostVisible, "texel photo");
        s.photo_texels = vk::BufferView(s.ctx, s.photo, VK_FORMAT_R32_UINT, 0, bytes, "texel photo");
        for (Impl::Page& page : s.pages) {
            page.set.bindTexelBuffer(shader::kTexelBindingPhoto, s.photo_texels);
            if (s.consistency) page.evidence_set.bindTexelBuffer(shader::kTexelBindingPhoto, s.photo_texels);
        }
    }
    // No earlier dispatch is pending: every call here ends with submitAndWait.
    packPhotoRgba8(image, std::span<uint32_t>(reinterpret_cast<uint32_t*>(s.photo.mapped()),
                                              static_cast<size_t>(bytes / sizeof(uint32_t))));
    s.photo.flush(0, bytes);

    auto* ranks = reinterpret_cast<uint32_t*>(s.ranks.mapped());
    for (uint32_t f = 0; f < s.face_count; ++f) {
        ranks[f] = shader::kNotCandidate;
        for (uint32_t i = s.candidates.offsets[f]; i < s.candidates.offsets[f + 1]; ++i)
            if (s.candidates.photos[i] == photo_index) {
                ranks[f] = i - s.candidates.offsets[f];
                break;
            }
    }
    s.ranks.flush();
    if (s.consistency) {
        const TexelCandidates& checked = s.options.checked_candidates;
        auto* slots = reinterpret_cast<uint32_t*>(s.check_ranks.mapped());
        for (uint32_t f = 0; f < s.face_count; ++f) {
            slots[f] = shader::kNotCandidate;
            const uint32_t n = std::min(checked.offsets[f + 1] - checked.offsets[f], shader::kConsistencySlots);
            for (uint32_t i = 0; i < n; ++i)
                if (checked.photos[checked.offsets[f] + i] == photo_index) {
                    slots[f] = i;
                    break;
                }
        }
        s.check_ranks.flush();
    }
    if (s.options.affine) s.writeAffineMaps(camera, view, ranks);

    const IdealFrame& f = view.frame;
    TexelPhotoParams params{};
    params.camera = cameraModelGpu(camera, f);
    params.rotation0 = view.rotation_rows[0];
    params.rotation1 = view.rotation_rows[1];
    params.rotation2 = view.rotation_rows[2];
    params.translation = view.translation;
    params.ideal_projection = {static_cast<float>(f.fx), static_cast<float>(f.fy), static_cast<float>(f.cx),
                               static_cast<float>(f.cy)};
    params.photo_width = static_cast<uint32_t>(image.width);
    params.photo_height = static_cast<uint32_t>(image.height);
    params.frame_width = static_cast<uint32_t>(f.width);
    params.frame_height = static_cast<uint32_t>(f.height);
    params.depth_tolerance = static_cast<float>(s.options.depth_tolerance_px / (0.5 * (f.fx + f.fy)));
    params.near_plane = view.near_plane;
    glm::vec3 gain = photo_index < s.options.photo_gains.size() ? s.options.photo_gains[photo_index] : glm::vec3(1.0f);
    const bool evidence = s.consistency && !s.consistency->resolved();
    if (evidence && photo_index < s.options.evidence_gains.size()) gain = s.options.evidence_gains[photo_index];
    // The consistency test measures exposure again once it knows which
    // blocks are foreign-occluded; the samples take that correction.
    if (s.consistency && s.consistency->resolved() && photo_index < s.consistency->exposureCorrections().size())
        gain *= s.consistency->exposureCorrections()[photo_index];
    params.gain = glm::vec4(gain, 1.0f);
    params.flags = (s.options.depth_test ? 0u : shader::kTexelFlagNoDepthTest) |
                   (s.options.affine ? shader::kTexelFlagAffine : 0u) |
                   (s.options.silhouette_px >= 0 ? shader::kTexelFlagSilhouetteGuard : 0u) |
                   (s.options.blend ? shader::kTexelFlagBlend : 0u) |
                   (s.options.bicubic ? shader::kTexelFlagBicubic : 0u);
    params.silhouette_px = std::max(0, s.options.silhouette_px);
    // The consistency evidence's tolerance: this photo's noise, the allowance.
    if (evidence) {
        const double noise = estimatePhotoNoise(
            std::span<const uint32_t>(reinterpret_cast<const uint32_t*>(s.photo.mapped()),
                                      static_cast<size_t>(image.width) * static_cast<size_t>(image.height)),
            image.width, image.height);
        params.consistency = glm::vec4(float(noise), float(s.options.consistency.misregistration_px), 0.0f, 0.0f);
    }
    if (s.consistency && s.consistency->resolved()) params.flags |= shader::kTexelFlagConsistency;
    std::memcpy(s.params.mapped(), &params, sizeof(params));
    s.params.flush();
    s.current_photo = photo_index;
    s.frame_height = f.height;
    s.frame_width = f.width;
    s.photo_open = true;
}

void GpuTexelSampler::Impl::checkBand(const RasterBand& band, const char* call) const {
    if (!photo_open) throw Error(cat("texel sampling: ", call, " called without beginPhoto"));
    if (band.height <= 0 || band.y0 < 0 || band.y0 + band.height > frame_height)
        throw Error(cat("texel sampling: band rows ", band.y0, " .. ", band.y0 + band.height - 1,
                        " outside the ideal frame of ", frame_height, " rows"));
}

void GpuTexelSampler::Impl::buildSilhouetteMap(const RasterBand& band, bool evidence) {
    silhouette->prepare(static_cast<uint32_t>(frame_width), static_cast<uint32_t>(band.height),
                        static_cast<uint32_t>(options.silhouette_px));
    for (Page& p : pages) (evidence ? p.evidence_set : p.set).bindTexelBuffer(shader::kTexelBindingSilhouette, silhouette->mapTexels());
}

void GpuTexelSampler::Impl::bindBandKeys(vk::DescriptorSet& set, const vk::Buffer& keys, const RasterBand& band) {
    const VkDeviceSize key_bytes = VkDeviceSize(band.height) * VkDeviceSize(frame_width) * sizeof(uint64_t);
    set.bindTexelBuffer(shader::kTexelBindingKeys, keys_view.view(ctx, keys, VK_FORMAT_R32G32_UINT, key_bytes, "texel keys"));
}

TexelSamplePush GpuTexelSampler::Impl::bandPush(const Page& page, const RasterBand& band) const {
    TexelSamplePush push{};
    push.page_width = static_cast<uint32_t>(page.width);
    push.page_height = static_cast<uint32_t>(page.height);
    push.tiles_x = tilesAcross(page.width);
    push.band_y0 = static_cast<uint32_t>(band.y0);
    push.band_rows = static_cast<uint32_t>(band.height);
    return push;
}

void GpuTexelSampler::sampleBand(const vk::Buffer& keys, const RasterBand& band, vk::GpuTimer* timer) {
    Impl& s = *m_impl;
    s.checkBand(band, "sampleBand");
    if (s.consistency && !s.consistency->resolved())
        throw Error("texel sampling: sampleBand called before the consistency test was resolved");
    bool map_built = false;
    for (Impl::Page& page : s.pages)
        if (!page.owner.valid()) throw Error("texel sampling: sampleBand called after the owner maps were taken");
    for (Impl::Page& page : s.pages) {
        if (s.current_photo >= page.tiles_of_photo.size()) continue;
        const std::vector<uint32_t>& tiles = page.tiles_of_photo[s.current_photo];
        if (tiles.empty()) continue;
        // The band's silhouette map, once, before the first page that needs this photo.
        const bool build_map = s.silhouette && !map_built;
        if (build_map) s.buildSilhouetteMap(band, false);
        map_built = map_built || build_map;
        std::memcpy(page.tiles.mapped(), tiles.data(), tiles.size() * sizeof(uint32_t));
        page.tiles.flush();
        s.bindBandKeys(page.set, keys, band);
        TexelSamplePush push = s.bandPush(page, band);
        auto grid = [](uint32_t groups) {
            const uint32_t x = std::min<uint32_t>(groups, 65535u);
            return std::pair<uint32_t, uint32_t>(x, (groups + x - 1) / x);
        };
        // Step 1 lists a chunk of tiles' texels that need this photo, then
        // steps 2-4 sample those (texel_sample_shared.h).
        const size_t chunk = s.options.work_chunk_tiles;
        for (size_t first = 0; first < tiles.size(); first += chunk) {
            push.tile_offset = static_cast<uint32_t>(first);
            push.tile_count = static_cast<uint32_t>(std::min(chunk, tiles.size() - first));
            const bool with_map = build_map && first == 0;
            s.ctx.submitAndWait([&](VkCommandBuffer cmd) {
                vk::allBeforeBarrier(cmd);
                if (with_map) {
                    if (timer) timer->begin(cmd, "silhouette map");
                    s.silhouette->record(cmd, keys);
                    if (timer) timer->end(cmd, "silhouette map");
                }
                vkCmdFillBuffer(cmd, s.work_count.handle(), 0, VK_WHOLE_SIZE, 0);
                vk::transferToComputeBarrier(cmd);
                if (timer) timer->begin(cmd, "texel compact");
                const auto [gx, gy] = grid(push.tile_count);
                s.compact_pipeline.bind(cmd, page.compact_set);
                s.compact_pipeline.push(cmd, &push, sizeof(push));
                s.compact_pipeline.dispatch(cmd, gx, gy);
                if (timer) timer->end(cmd, "texel compact");
                vk::deviceToHostBarrier(cmd);
            });
            s.work_count.invalidate(0, sizeof(uint32_t));
            std::memcpy(&push.work_count, s.work_count.mapped(), sizeof(uint32_t));
            if (push.work_count == 0) continue;
            s.ctx.submitAndWait([&](VkCommandBuffer cmd) {
                vk::allBeforeBarrier(cmd);
                if (timer) timer->begin(cmd, "texel sample");
                const auto [gx, gy] = grid(vk::groupCount(push.work_count, shader::kTexelTileSide * shader::kTexelTileSide));
                s.pipeline.bind(cmd, page.set);
                s.pipeline.push(cmd, &push, sizeof(push));
                s.pipeline.dispatch(cmd, gx, gy);
                if (timer) timer->end(cmd, "texel sample");
            });
        }
    }
}

void GpuTexelSampler::gatherConsistency(const vk::Buffer& keys, const RasterBand& band, vk::GpuTimer* timer) {
    Impl& s = *m_impl;
    if (!s.consistency) throw Error("texel sampling: gatherConsistency called with the consistency test off");
    if (s.consistency->resolved()) throw Error("texel sampling: gatherConsistency called after resolveConsistency");
    s.checkBand(band, "gatherConsistency");
    bool map_built = false;
    for (Impl::Page& page : s.pages) {
        // The blocks whose representative face checks this photo.
        if (s.current_photo >= s.photo_count) continue;
        const std::span<const uint32_t> listed(page.blocks_of_photo.data() + page.evidence_offsets[s.current_photo],
                                               page.evidence_offsets[s.current_photo + 1] -
                                                   page.evidence_offsets[s.current_photo]);
        if (listed.empty()) continue;
        const bool build_map = s.silhouette && !map_built;
        if (build_map) s.buildSilhouetteMap(band, true);
        map_built = map_built || build_map;
        const VkDeviceSize list_bytes = listed.size() * sizeof(uint32_t);
        if (!page.evidence_blocks.valid() || page.evidence_blocks.size() < list_bytes) {
            page.evidence_block_texels = vk::BufferView();
            page.evidence_blocks = vk::Buffer(s.ctx, list_bytes, kTexels, vk::MemoryKind::HostVisible,
                                              "consistency block list");
            page.evidence_block_texels = vk::BufferView(s.ctx, page.evidence_blocks, VK_FORMAT_R32_UINT, 0, list_bytes,
                                                        "consistency block list");
            page.evidence_set.bindTexelBuffer(shader::kTexelBindingTiles, page.evidence_block_texels);
        }
        std::memcpy(page.evidence_blocks.mapped(), listed.data(), list_bytes);
        page.evidence_blocks.flush(0, list_bytes);
        s.bindBandKeys(page.evidence_set, keys, band);
        TexelSamplePush push = s.bandPush(page, band);
        push.tile_offset = 0;
        push.tile_count = static_cast<uint32_t>(listed.size());
        const uint32_t groups = vk::groupCount(listed.size(), shader::kConsistencyGroupSize);
        const uint32_t gx = std::min<uint32_t>(groups, 65535u), gy = (groups + gx - 1) / gx;
        s.ctx.submitAndWait([&](VkCommandBuffer cmd) {
            vk::allBeforeBarrier(cmd);
            if (build_map) {
                if (timer) timer->begin(cmd, "silhouette map");
                s.silhouette->record(cmd, keys);
                if (timer) timer->end(cmd, "silhouette map");
            }
            if (timer) timer->begin(cmd, "consistency evidence");
            s.evidence_pipeline->bind(cmd, page.evidence_set);
            s.evidence_pipeline->push(cmd, &push, sizeof(push));
            s.evidence_pipeline->dispatch(cmd, gx, gy);
            if (timer) timer->end(cmd, "consistency evidence");
        });
        if (s.options.consistency.cpu_check) s.checkEvidence(static_cast<size_t>(&page - s.pages.data()), listed, keys, band);
    }
}

// The device's evidence of one photo and band against its CPU reference
// (texturing/evidence_cpu.h): presence must match, colours and tolerances
// within one step (float rounding); a block whose point lies in another
// band is that band's. Throws vktex::Error naming the first block that
// differs by more, or when presence differs for more than 1 in 1000.
void GpuTexelSampler::Impl::checkEvidence(size_t k, const std::span<const uint32_t> listed, const vk::Buffer& keys,
                                          const RasterBand& band) {
    Impl& s = *this;
    const std::vector<uint64_t> band_keys =
        vk::downloadVector<uint64_t>(s.ctx, keys, size_t(band.height) * size_t(s.frame_width));
    s.ctx.submitAndWait([&](VkCommandBuffer cmd) { vk::deviceToHostBarrier(cmd); });
    const vk::Buffer& slots = s.consistency->slots(k);
    slots.invalidate();
    const auto* device = reinterpret_cast<const uint32_t*>(slots.mapped());
    TexelPhotoParams photo_params{};
    std::memcpy(&photo_params, s.params.mapped(), sizeof(photo_params));
    const auto* slot_of_face = reinterpret_cast<const uint32_t*>(s.check_ranks.mapped());
    const std::span<const uint32_t> photo_pixels(reinterpret_cast<const uint32_t*>(s.photo.mapped()),
                                                 size_t(photo_params.photo_width) * photo_params.photo_height);
    const EvidenceBand evidence_band{band_keys, uint32_t(band.y0), uint32_t(band.height)};
    const ConsistencyBlocks& blocks = s.consistency->blocks(k);
    constexpr uint32_t kSide = shader::kConsistencyBlockSide;
    for (uint32_t b : listed) {
        const uint32_t rep = blocks.reps[b];
        const uint32_t face = (rep >> 4) - 1, slot = slot_of_face[face];
        const uint32_t tx = (b % blocks.blocks_x) * kSide + (rep & 3u), ty = (b / blocks.blocks_x) * kSide + ((rep >> 2) & 3u);
        bool other_band = false;
        const uint32_t want = evidenceSampleCpu(s.host_face_maps[face], face, tx, ty, photo_params, evidence_band, photo_pixels,
                                                other_band);
        if (other_band) continue;
        const uint32_t got = device[size_t(b) * shader::kConsistencySlots + slot];
        ++s.evidence_check.samples;
        if (got == want) {
            ++s.evidence_check.exact;
            continue;
        }
        if ((got & shader::kSlotPresent) != (want & shader::kSlotPresent)) {
            ++s.evidence_check.presence_differs;
            continue;
        }
        for (int c = 0; c < 4; ++c) {
            const int g = int((got >> (8 * c)) & (c == 3 ? 0x7Fu : 0xFFu)), w = int((want >> (8 * c)) & (c == 3 ? 0x7Fu : 0xFFu));
            if (std::abs(g - w) > 1)
                throw Error(cat("texel consistency: evidence of block ", b, " (page ", k, ", photo ", s.current_photo,
                                "): the device wrote ", got, ", the CPU reference ", want, " (byte ", c,
                                " differs by more than one step)"));
        }
    }
    if (s.evidence_check.presence_differs * 1000 > s.evidence_check.samples + 1000)
        throw Error(cat("texel consistency: the device's evidence and the CPU reference's differ in presence for ",
                        s.evidence_check.presence_differs, " of ", s.evidence_check.samples, " samples"));
}

void GpuTexelSampler::resolveConsistency(vk::GpuTimer* timer) {
    Impl& s = *m_impl;
    if (!s.consistency) throw Error("texel sampling: resolveConsistency called with the consistency test off");
    s.photo_open = false;  // the next photo's parameters say the verdicts exist
    s.consistency->resolve(timer);
    // A texel in a block that rejects a photo may take any of its face's
    // checked candidates (after its own): those faces' candidates are
    // extended, and a tile holding such a block lists the photos its blocks
    // accepted evidence from (elsewhere the extension adds no work).
    std::vector<std::vector<uint32_t>> owners(s.pages.size());
    std::vector<TileExtras> extras(s.pages.size());
    std::vector<uint8_t> extend(s.face_count, 0);
    const TexelCandidates& checked = s.options.checked_candidates;
    for (size_t k = 0; k < s.pages.size(); ++k) {
        Impl::Page& page = s.pages[k];
        const size_t texels = static_cast<size_t>(page.width) * page.height;
        const uint32_t* owner = nullptr;
        if (s.host_memory) {
            owner = reinterpret_cast<const uint32_t*>(page.owner.mapped());
        } else {
            owners[k] = vk::downloadVector<uint32_t>(s.ctx, page.owner, texels);
            owner = owners[k].data();
        }
        const ConsistencyBlocks& blocks = s.consistency->blocks(k);
        const std::span<const glm::uvec2> verdicts = s.consistency->verdicts(k);
        const std::vector<uint8_t> faces =
            facesWithRejections(owner, page.width, page.height, blocks, verdicts, s.face_count);
        for (size_t f = 0; f < faces.size(); ++f) extend[f] |= faces[f];
        const uint32_t tiles_x = tilesAcross(page.width), per_tile = kTile / shader::kConsistencyBlockSide;
        const size_t tile_count = size_t(tiles_x) * tilesAcross(page.height);
        std::vector<std::vector<uint32_t>> wanted;  // per tile with a rejection, the accepted photos
        std::vector<uint32_t> wanted_of_tile(tile_count, ~0u);
        for (size_t b = 0; b < verdicts.size(); ++b) {
            const uint32_t v = verdicts[b].y, rejected = shader::verdictRejected(v);
            if (rejected == 0u) continue;
            const size_t t = (b / blocks.blocks_x / per_tile) * tiles_x + (b % blocks.blocks_x) / per_tile;
            if (wanted_of_tile[t] == ~0u) {
                wanted_of_tile[t] = uint32_t(wanted.size());
                wanted.emplace_back();
            }
            const uint32_t f = (verdicts[b].x >> 4) - 1, accepted = shader::verdictPresent(v) & ~rejected;
            for (uint32_t slot = 0; slot < shader::kConsistencySlots; ++slot)
                if (((accepted >> slot) & 1u) != 0u) wanted[wanted_of_tile[t]].push_back(checked.photos[checked.offsets[f] + slot]);
        }
        extras[k].offsets.assign(tile_count + 1, 0);
        for (size_t t = 0; t < tile_count; ++t) {
            if (wanted_of_tile[t] != ~0u) {
                std::vector<uint32_t>& w = wanted[wanted_of_tile[t]];
                std::sort(w.begin(), w.end());
                w.erase(std::unique(w.begin(), w.end()), w.end());
                extras[k].photos.insert(extras[k].photos.end(), w.begin(), w.end());
            }
            extras[k].offsets[t + 1] = uint32_t(extras[k].photos.size());
        }
    }
    TexelCandidates merged;
    merged.offsets.reserve(s.candidates.offsets.size());
    merged.offsets.push_back(0);
    for (uint32_t f = 0; f < s.face_count; ++f) {
        const auto own_begin = s.candidates.photos.begin() + s.candidates.offsets[f];
        const auto own_end = s.candidates.photos.begin() + s.candidates.offsets[f + 1];
        merged.photos.insert(merged.photos.end(), own_begin, own_end);
        if (extend[f] != 0)
            for (uint32_t i = checked.offsets[f]; i < checked.offsets[f + 1]; ++i) {
                const uint32_t p = checked.photos[i];
                if (merged.photos.size() - merged.offsets.back() >= kMaxTexelCandidates) break;
                if (std::find(own_begin, own_end, p) == own_end) merged.photos.push_back(p);
            }
        s.extended_faces += merged.photos.size() - merged.offsets.back() > size_t(own_end - own_begin);
        merged.offsets.push_back(static_cast<uint32_t>(merged.photos.size()));
    }
    for (size_t k = 0; k < s.pages.size(); ++k) {
        Impl::Page& page = s.pages[k];
        page.evidence_block_texels = vk::BufferView();
        page.evidence_blocks = vk::Buffer();
        std::vector<uint32_t>().swap(page.evidence_offsets);
        std::vector<uint32_t>().swap(page.blocks_of_photo);
        const uint32_t* owner =
            s.host_memory ? reinterpret_cast<const uint32_t*>(page.owner.mapped()) : owners[k].data();
        s.buildTileLists(page, owner, s.candidates, &extras[k]);
        std::vector<uint32_t>().swap(owners[k]);
        page.set.bindBuffer(shader::kTexelBindingTiles, page.tiles);
        page.compact_set.bindTexelBuffer(shader::kTexelBindingTiles, page.tile_texels);
        s.allocateTexels(page);
        for (vk::DescriptorSet* set : {&page.set, &page.compact_set})
            set->bindTexelBuffer(shader::kTexelBindingVerdicts, s.consistency->verdictTexels(k));
    }
    s.candidates = std::move(merged);
}

const GpuTexelConsistency* GpuTexelSampler::consistency() const { return m_impl->consistency.get(); }
size_t GpuTexelSampler::extendedFaces() const { return m_impl->extended_faces; }
EvidenceCheck GpuTexelSampler::evidenceCheck() const { return m_impl->evidence_check; }

std::vector<uint8_t> GpuTexelSampler::rejectionArea(size_t page) const {
    const Impl& s = *m_impl;
    if (!s.consistency || !s.consistency->resolved()) return {};
    const ConsistencyBlocks& blocks = s.consistency->blocks(page);
    const std::span<const glm::uvec2> verdicts = s.consistency->verdicts(page);
    const int bw = int(blocks.blocks_x), bh = int(blocks.blocks_y);
    std::vector<uint8_t> out(verdicts.size(), 0);
    for (int by = 0; by < bh; ++by)
        for (int bx = 0; bx < bw; ++bx) {
            if (shader::verdictRejected(verdicts[size_t(by) * size_t(bw) + size_t(bx)].y) == 0u) continue;
            for (int y = std::max(by - 1, 0); y <= std::min(by + 1, bh - 1); ++y)
                for (int x = std::max(bx - 1, 0); x <= std::min(bx + 1, bw - 1); ++x) out[size_t(y) * size_t(bw) + size_t(x)] = 1;
        }
    return out;
}
const TexelCandidates& GpuTexelSampler::samplingCandidates() const { return m_impl->candidates; }
const ConsistencyFaces& GpuTexelSampler::consistencyFaces() const { return m_impl->consistency_faces; }

std::vector<uint32_t> GpuTexelSampler::takeOwner(size_t page) {
    Impl& s = *m_impl;
    if (page >= s.pages.size()) throw Error(cat("texel sampler: no atlas page ", page));
    Impl::Page& p = s.pages[page];
    if (!p.owner.valid()) throw Error(cat("texel sampler: the owner map of page ", page, " was already taken"));
    const size_t texels = static_cast<size_t>(p.width) * p.height;
    std::vector<uint32_t> out;
    if (!s.host_memory) {
        out = vk::downloadVector<uint32_t>(s.ctx, p.owner, texels);
    } else {
        // Written by the host once, never by a shader: no barrier needed.
        const auto* src = reinterpret_cast<const uint32_t*>(p.owner.mapped());
        out.assign(src, src + texels);
    }
    p.owner_texels = vk::BufferView();
    p.owner = vk::Buffer();  // no dispatch is pending: every one ended with a fence wait
    return out;
}

std::vector<uint32_t> GpuTexelSampler::downloadPage(size_t page) const {
    const Impl& s = *m_impl;
    if (page >= s.pages.size()) throw Error(cat("texel sampler: no atlas page ", page));
    const Impl::Page& p = s.pages[page];
    if (!p.texels.valid()) throw Error("texel sampler: downloadPage called before the consistency test was resolved");
    const size_t texels = static_cast<size_t>(p.width) * p.height;
    std::vector<uint32_t> out, sums;
    if (!s.host_memory) {
        out = vk::downloadVector<uint32_t>(s.ctx, p.texels, texels);
        if (s.options.blend) sums = vk::downloadVector<uint32_t>(s.ctx, p.accum, texels * 4);
    } else {
        // Every dispatch ended with a fence wait; make the device's writes
        // visible to the host and copy.
        s.ctx.submitAndWait([&](VkCommandBuffer cmd) { vk::deviceToHostBarrier(cmd); });
        p.texels.invalidate();
        const auto* src = reinterpret_cast<const uint32_t*>(p.texels.mapped());
        out.assign(src, src + texels);
        if (s.options.blend) {
            p.accum.invalidate();
            const auto* acc = reinterpret_cast<const uint32_t*>(p.accum.mapped());
            sums.assign(acc, acc + texels * 4);
        }
    }
    // Blend mode: the weighted mean where some strict sample added weight
    // (rounded to nearest, integers only), the alpha code kept.
    if (s.options.blend)
        for (size_t i = 0; i < texels; ++i) {
            const uint32_t w = sums[4 * i + 3];
            if (w == 0) continue;
            uint32_t rgb = 0;
            for (int c = 0; c < 3; ++c) rgb |= ((sums[4 * i + c] + w / 2) / w) << (8 * c);
            out[i] = (out[i] & 0xFF000000u) | rgb;
        }
    return out;
}

}  // namespace vktex
