// Per-(face, photo) statistics from a photo's visibility buffer, on the GPU: the
// evidence view selection weighs. Computed over the pixels a face wins that also
// fall inside the real (distorted) photo:
//   visible_pixels     pixels the face wins
//   projected_area     its whole projection in pixels, visible or not (FaceRaster)
//   visible_fraction   visible_pixels / projected_area (capped at 1)
//   mean_cos           mean cosine between the face normal and the ray to the camera
//   gmi                sum over visible pixels inside a surface (their four
//                      neighbours hold the same face or a surface at the same
//                      depth, shaders/face_stats_shared.h sameSurface: the
//                      contrast at silhouettes is not the face's texture) of the photo's luminance gradient
//                      magnitude — the data term of Waechter, Moehrle, Goesele,
//                      "Let There Be Color!", ECCV 2014. Luminance is Rec. 709 on
//                      the 8-bit values / 255; the gradient is Sobel / 8 with
//                      clamp-to-edge (luminance change per pixel, at most sqrt(1/2)),
//                      sampled bilinearly at the pixel's position in the real photo
//   mean_colour        mean RGB (0..1) of the photo over the visible pixels
//                      (bilinear at the same position; alpha is ignored)
// A pixel counts when its centre, mapped through the camera's distortion, falls
// inside the photo [0, width) x [0, height); the ideal frame may be larger.
// A face smaller than a pixel can win no pixel; it still counts as visible
// (subpixel = true, visible_pixels = 0, one sample at its centroid) when its
// projected centroid passes the depth test against the buffer within a tolerance
// of kSubpixelDepthTolerance pixel footprints.
// Sums are accumulated as 64-bit fixed-point integers, so the result does not
// depend on execution order nor on how the frame is split into bands.
// Known limit: the photo (4 bytes per pixel) must fit one storage-buffer binding
// (maxStorageBufferRange; 128 MiB = 33.5 MP on some devices, lavapipe included);
// beginPhoto throws vktex::Error naming both sizes otherwise.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "scene/camera.h"
#include "scene/photo.h"
#include "vk/buffer.h"
#include "vk/context.h"
#include "vk/timer.h"
#include "visibility/gpu_raster.h"

namespace vktex {

struct FaceViewStats {
    uint32_t face = 0;
    uint32_t photo = 0;
    uint32_t visible_pixels = 0;
    float projected_area = 0;
    float visible_fraction = 0;
    float mean_cos = 0;
    double gmi = 0;
    glm::vec3 mean_colour{0.0f};
    bool subpixel = false;
    bool back_facing = false;
};

// The exact sub-pixel rule. A face is subpixel when, after all bands, it has no
// visible pixel, its projected_area is below kSubpixelMaxArea, it is in front
// (FaceRaster::in_front), and its camera-space
// centroid c (mean of the three corners, float) has c.z > 0, maps inside the
// photo, and projects to an ideal-frame pixel p = floor(fx c.x/c.z + cx,
// fy c.y/c.z + cy) of the frame where the buffer is empty or holds depth z_p with
//   c.z <= z_p * (1 + kSubpixelDepthTolerance / f),  f = (fx + fy) / 2
// (a pixel's footprint at depth z is z / f). Its one sample (colour, gradient,
// |cos| along the ray to c) counts as one pixel: visible_fraction =
// min(1, 1 / projected_area), or 1 when projected_area is 0.
// Only faces whose projected_area is below kSubpixelMaxArea pixels qualify:
// a larger face that wins no pixel is hidden. Without the bound, back faces
// just behind a thin wall (window reveals on the facade scene, tens of pixels
// large) passed the centroid test within the tolerance and counted as seen.
inline constexpr double kSubpixelDepthTolerance = 2.0;

// The order every consumer of a statistics table expects (VisibilityRun::stats):
// sorted by (face, photo) without duplicates, every photo index below
// photo_count. Throws vktex::Error "<who>: stats entry i (face f, photo p):
// ..." naming the first offending entry.
void checkStatsOrder(const std::vector<FaceViewStats>& stats, size_t photo_count, const char* who);
inline constexpr float kSubpixelMaxArea = 2.0f;

struct FaceStatsSums;  // visibility/face_stats_cpu.h

class GpuFaceStats {
public:
    // `with_gmi` false: no gradient image and no gradient integral
    // (FaceViewStats::gmi is 0), for jobs whose view selection does not use it.
    GpuFaceStats(vk::Context& context, uint32_t face_count, bool with_gmi = true);
    ~GpuFaceStats();
    GpuFaceStats(const GpuFaceStats&) = delete;
    GpuFaceStats& operator=(const GpuFaceStats&) = delete;

    // Uploads the photo (8-bit RGBA; 16-bit photos are reduced to 8 bits for
    // statistics), computes its gradient image and clears the accumulators.
    // `gradient`, when not empty, is the photo's gradient image already
    // computed on the host (photoGradientCpu; one float per pixel), uploaded
    // instead of running the gradient shader. Without GMI (see the
    // constructor) there is no gradient: `gradient` must be empty.
    void beginPhoto(const Photo& photo, const Camera& camera, vk::GpuTimer* timer = nullptr,
                    std::span<const float> gradient = {});
    // Whether handing beginPhoto a host gradient is the faster way: on a CPU
    // device (lavapipe) the gradient shader costs several times the same
    // Sobel compiled for the host, which the photo stream's worker can run
    // while the device works; elsewhere the shader is nearly free.
    static bool prefersHostGradient(const vk::Context& context);
    // Accumulates one rasterized band (the rasterizer's current keys()). Blocks
    // until done. The rasterizer must keep this view's buffers (it must not
    // rasterize another view) until finishPhoto, which reads its camera
    // vertices for the sub-pixel samples.
    void accumulateBand(const GpuRasterizer& raster, const RasterView& view, const RasterBand& band,
                        vk::GpuTimer* timer = nullptr);
    // The same from the rasterizer's buffers given one by one (tests upload a
    // CPU-rasterized band). Same lifetime rule: valid until finishPhoto.
    struct BandBuffers {
        const vk::Buffer* keys = nullptr;             // band.height x frame.width uint64 keys
        const vk::Buffer* camera_vertices = nullptr;  // shader::GpuCameraVertex per vertex
        const vk::Buffer* indices = nullptr;          // 3 uint32 per face
        const vk::Buffer* face_raster = nullptr;      // shader::GpuFaceRaster per face
    };
    void accumulateBand(const BandBuffers& buffers, const RasterView& view, const RasterBand& band,
                        vk::GpuTimer* timer = nullptr);
    // Takes the sub-pixel samples, downloads and compacts: one entry per face
    // seen (visible_pixels > 0 or subpixel), in face order. `faces` = the
    // rasterizer's FaceRaster of this view (projected_area, back_facing).
    std::vector<FaceViewStats> finishPhoto(uint32_t photo_index, const std::vector<FaceRaster>& faces);
    // finishPhoto's first half: the sub-pixel samples and the download of the
    // raw sums into `into` (resized to the face count; its buffers are reused),
    // so a caller can run compactFaceStats elsewhere while the device goes on.
    void finishPhotoSums(FaceStatsSums& into);

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace vktex
