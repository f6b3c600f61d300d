// The CPU reference of GpuFaceStats (face_stats.h): the same statistics from a
// host VisibilityBuffer, one pixel after another, with the same per-sample
// arithmetic (shaders/face_stats_shared.h, shaders/camera_model.h) and the same
// fixed-point sums, so on a device with IEEE float (lavapipe) it agrees with the
// GPU bit for bit; elsewhere visible_pixels still agree exactly except for
// pixels whose distorted centre lies within rounding of the photo border.
// Used by tests, and usable as the CPU backend's statistics.
//
// The pieces the GPU host code shares with it (photo packing, camera packing,
// the final fixed-point -> float conversion) are declared here too, so the two
// can only differ in the per-pixel shader arithmetic.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "scene/camera.h"
#include "scene/photo.h"
#include "visibility/face_stats.h"
#include "visibility/ideal_frame.h"
#include "visibility/raster_input.h"
#include "visibility/visibility_buffer.h"

namespace vktex {

namespace shader {
struct CameraModelGpu;
}

// The photo as packed RGBA8 texels (R in the low byte), row-major. 16-bit
// photos are rounded to 8 bits: (v * 255 + 32767) / 65535. Throws vktex::Error
// if the sample vector does not hold 4 * width * height samples.
std::vector<uint32_t> packPhotoRgba8(const Photo& photo);
// The same into caller memory (e.g. a mapped staging buffer) of exactly
// width * height texels; also throws vktex::Error if `out` has another size.
void packPhotoRgba8(const Photo& photo, std::span<uint32_t> out);

// Bytes of the photo packed as RGBA8 (4 per pixel), checked against one
// storage-buffer binding: throws vktex::Error naming `stage`, the photo size
// and the device's maxStorageBufferRange when it does not fit. Checked before
// any pixel is touched, so an unbindable photo is refused without packing it.
uint64_t packedPhotoBytes(const Photo& photo, uint64_t max_storage_buffer_range, const char* stage);

// Per photo pixel, the Sobel / 8 gradient magnitude of Rec. 709 luminance
// (face_stats.h), clamp-to-edge; what photo_gradient.comp computes.
std::vector<float> photoGradientCpu(const Photo& photo);
// The same into `out` (resized; its capacity reused). What the pipeline runs
// on a CPU device, on the decode worker (GpuFaceStats::beginPhoto).
void photoGradientCpu(const Photo& photo, std::vector<float>& out);

// Throws vktex::Error unless the photo's size is the camera's (naming both).
void checkPhotoMatchesCamera(const Photo& photo, const Camera& camera);

// The camera as the shaders see it: the ideal frame's inverse focal lengths and
// principal point, the real camera's intrinsics and its distortion
// coefficients, in float. The camera must be valid (Camera::validate).
shader::CameraModelGpu cameraModelGpu(const Camera& camera, const IdealFrame& frame);
// Relative depth tolerance of the sub-pixel test: kSubpixelDepthTolerance / f,
// f = (fx + fy) / 2 of the ideal frame.
float subpixelRelativeTolerance(const IdealFrame& frame);

// Raw per-face sums, as the shaders leave them (fixed point, see
// shader::kFixedScale).
struct FaceStatsSums {
    std::vector<uint64_t> gmi, cos, r, g, b;
    std::vector<uint32_t> visible;   // pixels inside the photo
    std::vector<uint32_t> subpixel;  // 1: the centroid test passed (sums hold the centroid sample if visible == 0)
    explicit FaceStatsSums(size_t face_count = 0);
};

// The compaction both backends end with: one entry per face with visible > 0
// or a subpixel flag, in face order. Throws vktex::Error if `faces` does not
// have one entry per face.
std::vector<FaceViewStats> compactFaceStats(const FaceStatsSums& sums, const std::vector<FaceRaster>& faces,
                                            uint32_t photo_index);

// The reference itself. `buffer` is the whole ideal frame (view.frame's size),
// `faces` the FaceRaster of every face; camera-space vertices come from
// `mesh` and `view` with the rasterizer's toCameraSpace. Throws vktex::Error on
// mismatched sizes (buffer vs frame, faces vs mesh, photo vs camera).
// `band_rows` > 0: the GPU's band height (bands start at multiples of it), so
// the GMI's surface test (shader::sameSurface) sees the same neighbours as the
// GPU does band by band; 0: one band.
std::vector<FaceViewStats> faceStatsCpu(const RasterMesh& mesh, const RasterView& view,
                                        const VisibilityBuffer& buffer, const std::vector<FaceRaster>& faces,
                                        const Photo& photo, const Camera& camera, uint32_t photo_index,
                                        int band_rows = 0);

}  // namespace vktex
