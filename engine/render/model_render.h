// Rendering a textured model from a photo's camera, and comparing the render
// with the photo: virtual rephotography (Waechter et al., "Virtual
// Rephotography", 2017). With a photo left out of texturing
// (`vktex texture --exclude-photo`), the error against it measures texture
// quality on real data without ground truth.
//
// Rendering uses the engine's own visibility rasterizer (GPU, or the CPU
// reference) in the camera's ideal frame; then, for every pixel of the real
// (distorted) photo, its centre is undistorted into the ideal frame, the
// visible face looked up there (nearest ideal pixel), the pixel's ray
// intersected with that face's plane for barycentrics, the UV interpolated and
// the face's page sampled bilinearly (clamp to edge, texel centres at
// half-integers). So distortion is applied exactly, like a real lens. Where
// the ray misses the nearest pixel's face (it passes up to half an ideal pixel
// from that pixel's centre), the nearest face of the 3x3 ideal pixels around
// that the ray does hit is used instead, so edges between faces show no seam;
// if it hits none, the nearest pixel's face with barycentrics clamped to the
// triangle. The pixel loop runs on std::thread workers; every pixel is
// computed on its own, so the image does not depend on the thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "scene/camera.h"
#include "scene/photo.h"
#include "scene/pose.h"
#include "scene/textured_model.h"

namespace vktex {

namespace vk {
class Context;
}

struct RenderedView {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;      // 3 per pixel, row-major, top row first
    std::vector<uint8_t> covered;  // 1 where the model covers the pixel, else 0 (rgb = background)
    size_t coveredPixels() const;
};

struct RenderOptions {
    glm::u8vec3 background{0, 0, 0};
};

// `context` null: the CPU reference rasterizer. Throws vktex::Error on an
// invalid model (validateTexturedModel's rules), a model without triangles, or
// an invalid camera ("camera ID: " + Camera::validate's message).
RenderedView renderModel(vk::Context* context, const TexturedModel& model, const Camera& camera, const Pose& pose,
                         const RenderOptions& options = {});

struct ViewComparison {
    size_t pixels = 0;     // compared: covered by the render (and not masked)
    double rmse = 0;       // RGB, 8-bit units, over all channels of compared pixels
    double psnr_db = 0;    // 20 log10(255 / rmse); +inf when rmse is 0
    double mean_abs = 0;   // mean absolute difference, 8-bit units
    double coverage = 0;   // compared / (unmasked photo pixels)
};

// Compares over the pixels the render covers and `mask` allows (empty mask:
// all; else one byte per photo pixel, 0 = ignore). 16-bit photos are compared
// at 8 bits. With no pixel to compare, rmse = mean_abs = 0 and psnr_db is NaN.
// Throws vktex::Error if sizes differ (naming both).
ViewComparison compareWithPhoto(const RenderedView& render, const Photo& photo, const std::vector<uint8_t>& mask = {});

}  // namespace vktex
