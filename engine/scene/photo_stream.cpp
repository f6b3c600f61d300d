#include "scene/photo_stream.h"

#include <chrono>
#include <utility>

#include "core/error.h"
#include "image/jpeg_decode.h"
#include "scene/mask.h"

namespace vktex {
namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
}  // namespace

DecodedPhoto decodePhoto(const PhotoToDecode& photo, DecodedPhoto reuse, const PhotoPrepare& prepare) {
    const auto t0 = Clock::now();
    DecodedPhoto out = std::move(reuse);
    out.masked_pixels = 0;
    if (photo.reduce != 1 && photo.reduce != 2)
        throw Error(cat(photo.path.string(), ": photos decode whole or at half size, not 1/", photo.reduce));
    if (photo.reduce == 2 && photo.mask.empty() &&
        decodeJpegRgbaReduced(photo.path, 2, out.photo.rgba8, out.photo.width, out.photo.height) == JpegDecode::Done) {
        out.photo.bits = 8;
        out.photo.rgba16.clear();
    } else {
        loadPhotoInto(photo.path, out.photo);
        if (!photo.mask.empty()) out.masked_pixels = applyMask(out.photo, photo.mask);
        if (photo.reduce == 2) reducePhoto(out.photo);
    }
    out.decode_ms = msSince(t0);
    const auto t1 = Clock::now();
    if (prepare) prepare(out);
    out.prepare_ms = prepare ? msSince(t1) : 0.0;
    return out;
}

PhotoStream::PhotoStream(std::vector<PhotoToDecode> photos, bool prefetch, PhotoPrepare prepare)
    : m_photos(std::move(photos)), m_prefetch(prefetch), m_prepare(std::move(prepare)) {
    if (m_prefetch && !m_photos.empty()) m_pending = start(0);
}

PhotoStream::~PhotoStream() {
    // A decode still running must finish before its inputs go away; its
    // result (or error) is dropped.
    if (m_pending.valid()) m_pending.wait();
}

std::future<DecodedPhoto> PhotoStream::start(size_t index) {
    return std::async(std::launch::async,
                      [this, index, reuse = std::move(m_spare)]() mutable {
                          return decodePhoto(m_photos[index], std::move(reuse), m_prepare);
                      });
}

void PhotoStream::recycle(DecodedPhoto&& photo) {
    m_spare = std::move(photo);
    if (m_prefetch && !m_pending.valid() && m_next < m_photos.size()) m_pending = start(m_next);
}

DecodedPhoto PhotoStream::next() {
    if (m_next >= m_photos.size()) throw Error("PhotoStream::next called past the last photo");
    const size_t index = m_next++;
    if (!m_prefetch) return decodePhoto(m_photos[index], std::move(m_spare), m_prepare);
    const auto t0 = Clock::now();
    // Not started when the caller kept the previous photo: start it now.
    std::future<DecodedPhoto> current = m_pending.valid() ? std::move(m_pending) : start(index);
    DecodedPhoto photo = current.get();
    m_wait_ms += msSince(t0);
    return photo;
}

}  // namespace vktex
