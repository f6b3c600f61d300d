// Photos one after another, decoded one ahead on a worker thread: while the
// GPU works on photo n, photo n + 1 is being decoded, so decoding (one core of
// CPU work per JPEG) overlaps the device work instead of adding to it. At most
// two photos are held decoded at a time, whatever the scene's size. Masks
// (scene/mask.h) are applied as part of the decode.
//
// Decoding does not depend on timing: next() always returns photo i of the
// list given, complete, or rethrows the exception its decode threw.
#pragma once

#include <cstddef>
#include <filesystem>
#include <future>
#include <vector>

#include "scene/photo.h"

namespace vktex {

struct PhotoToDecode {
    std::filesystem::path path;
    std::filesystem::path mask;  // empty: no mask
};

struct DecodedPhoto {
    Photo photo;
    double decode_ms = 0;       // wall time of the decode + mask on the worker
    size_t masked_pixels = 0;
};

class PhotoStream {
public:
    // `prefetch` false decodes on the calling thread inside next() (for
    // measuring decode alone, and where threads are unwanted).
    explicit PhotoStream(std::vector<PhotoToDecode> photos, bool prefetch = true);
    ~PhotoStream();
    PhotoStream(const PhotoStream&) = delete;
    PhotoStream& operator=(const PhotoStream&) = delete;

    size_t size() const { return m_photos.size(); }
    // The next photo of the list (blocks until decoded); starts decoding the
    // one after. Must be called at most size() times.
    DecodedPhoto next();
    // Hands a photo the caller is done with back: the next decode reuses its
    // buffer (no fresh allocation, no page faults). Optional.
    void recycle(Photo&& photo);
    // Wall time the caller spent blocked in next() waiting for a decode.
    double waitMs() const { return m_wait_ms; }

private:
    std::future<DecodedPhoto> start(size_t index);
    std::vector<PhotoToDecode> m_photos;
    bool m_prefetch;
    size_t m_next = 0;
    std::future<DecodedPhoto> m_pending;
    Photo m_spare;  // a recycled buffer for the next decode started
    double m_wait_ms = 0;
};

// Decodes one photo and applies its mask (what the worker runs), into
// `reuse`'s buffers where given.
DecodedPhoto decodePhoto(const PhotoToDecode& photo, Photo reuse = {});

}  // namespace vktex
