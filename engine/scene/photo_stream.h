// Photos one after another, decoded ahead on a worker thread: while the GPU
// works on photo n, photo n + 1 is being decoded, so decoding (one core of CPU
// work per JPEG) overlaps the device work instead of adding to it. The decode
// of photo n + 1 starts when the caller hands photo n back (recycle), into
// photo n's buffers: a caller that recycles as soon as it has copied the
// pixels to the device holds one decoded photo at a time, whatever the
// scene's size, and still overlaps every decode with device work. Masks
// (scene/mask.h) are applied as part of the decode.
//
// Decoding does not depend on timing: next() always returns photo i of the
// list given, complete, or rethrows the exception its decode threw.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <future>
#include <vector>

#include "scene/photo.h"

namespace vktex {

struct PhotoToDecode {
    std::filesystem::path path;
    std::filesystem::path mask;  // empty: no mask
    // Decoded at 1 / reduce of its size (1 or 2; reducePhoto): a JPEG without
    // a mask by libjpeg's scaled decode, anything else decoded whole, masked
    // and reduced.
    int reduce = 1;
};

struct DecodedPhoto {
    Photo photo;
    double decode_ms = 0;       // wall time of the decode + mask on the worker
    double prepare_ms = 0;      // wall time of the prepare step after it
    size_t masked_pixels = 0;
    // Filled by the stream's prepare step where the consumer asks for it
    // (visibility on a CPU device: the photo's gradient image).
    std::vector<float> gradient;
};

// Work on a freshly decoded photo that the worker does too (so it overlaps
// the device like the decode). Must not depend on timing.
using PhotoPrepare = std::function<void(DecodedPhoto&)>;

class PhotoStream {
public:
    // `prefetch` false decodes on the calling thread inside next() (for
    // measuring decode alone, and where threads are unwanted).
    explicit PhotoStream(std::vector<PhotoToDecode> photos, bool prefetch = true, PhotoPrepare prepare = {});
    ~PhotoStream();
    PhotoStream(const PhotoStream&) = delete;
    PhotoStream& operator=(const PhotoStream&) = delete;

    size_t size() const { return m_photos.size(); }
    // The next photo of the list (blocks until decoded; decodes it now if it
    // was not started, see recycle). Must be called at most size() times.
    DecodedPhoto next();
    // Hands a photo the caller is done with back and starts decoding the next
    // one into its buffers (no fresh allocation, no page faults). Without it
    // the next decode starts only in next(), into fresh buffers.
    void recycle(DecodedPhoto&& photo);
    // Wall time the caller spent blocked in next() waiting for a decode.
    double waitMs() const { return m_wait_ms; }

private:
    std::future<DecodedPhoto> start(size_t index);
    std::vector<PhotoToDecode> m_photos;
    bool m_prefetch;
    size_t m_next = 0;
    std::future<DecodedPhoto> m_pending;
    PhotoPrepare m_prepare;
    DecodedPhoto m_spare;  // recycled buffers for the next decode started
    double m_wait_ms = 0;
};

// Decodes one photo, applies its mask and runs `prepare` (what the worker
// runs), into `reuse`'s buffers where given.
DecodedPhoto decodePhoto(const PhotoToDecode& photo, DecodedPhoto reuse = {}, const PhotoPrepare& prepare = {});

}  // namespace vktex
