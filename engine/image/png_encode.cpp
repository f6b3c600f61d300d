#include "image/png_encode.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstring>
#include <exception>
#include <initializer_list>
#include <limits>
#include <span>
#include <thread>

#include "core/error.h"

namespace vktex {
namespace {

constexpr size_t kBandBytes = size_t{1} << 20;  // filtered bytes per deflated band, about
constexpr uint8_t kFilterUp = 2;
constexpr std::array<uint8_t, 8> kSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

void putU32(std::vector<uint8_t>& out, uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<uint8_t>(v >> shift));
}

// One chunk: length, type, the data given in parts (appended in order), CRC
// over type and data.
void putChunk(std::vector<uint8_t>& out, const char type[4], std::initializer_list<std::span<const uint8_t>> parts) {
    size_t size = 0;
    for (const auto& part : parts) size += part.size();
    putU32(out, static_cast<uint32_t>(size));
    const size_t type_at = out.size();
    out.insert(out.end(), type, type + 4);
    for (const auto& part : parts) out.insert(out.end(), part.begin(), part.end());
    const uLong crc = crc32(0L, out.data() + type_at, static_cast<uInt>(size + 4));
    putU32(out, static_cast<uint32_t>(crc));
}

struct Band {
    std::vector<uint8_t> deflated;
    uLong adler = 1;
    size_t filtered_bytes = 0;
};

// Filters rows [y0, y1) with "Up" (row y minus row y - 1, the row above the
// first being zero) and deflates them as one raw piece of the stream.
void encodeBand(const uint8_t* pixels, size_t row_bytes, int bits, int y0, int y1, bool last, int level, Band& band) {
    z_stream z{};
    if (deflateInit2(&z, level, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK)
        throw Error("PNG encoder: deflateInit2 failed");
    std::vector<uint8_t> row(row_bytes), above(row_bytes, 0), filtered(row_bytes + 1);
    band.deflated.resize(deflateBound(&z, static_cast<uLong>((row_bytes + 1) * size_t(y1 - y0))) + 64);
    z.next_out = band.deflated.data();
    z.avail_out = static_cast<uInt>(band.deflated.size());
    band.adler = adler32(0L, nullptr, 0);
    auto load = [&](int y, std::vector<uint8_t>& dst) {
        const uint8_t* src = pixels + row_bytes * size_t(y);
        if (bits == 8) {
            std::memcpy(dst.data(), src, row_bytes);
        } else {  // big-endian samples
            for (size_t i = 0; i + 1 < row_bytes; i += 2) {
                dst[i] = src[i + 1];
                dst[i + 1] = src[i];
            }
        }
    };
    if (y0 > 0) load(y0 - 1, above);
    for (int y = y0; y < y1; ++y) {
        load(y, row);
        filtered[0] = kFilterUp;
        for (size_t i = 0; i < row_bytes; ++i) filtered[i + 1] = static_cast<uint8_t>(row[i] - above[i]);
        band.adler = adler32(band.adler, filtered.data(), static_cast<uInt>(filtered.size()));
        band.filtered_bytes += filtered.size();
        z.next_in = filtered.data();
        z.avail_in = static_cast<uInt>(filtered.size());
        const bool final_row = y + 1 == y1;
        const int flush = final_row ? (last ? Z_FINISH : Z_SYNC_FLUSH) : Z_NO_FLUSH;
        const int rc = deflate(&z, flush);
        if (rc == Z_STREAM_ERROR || z.avail_in != 0 || (final_row && last && rc != Z_STREAM_END)) {
            deflateEnd(&z);
            throw Error("PNG encoder: deflate failed (output bound too small)");
        }
        row.swap(above);
    }
    band.deflated.resize(band.deflated.size() - z.avail_out);
    deflateEnd(&z);
}

}  // namespace

std::vector<uint8_t> encodePng(const void* pixels, int width, int height, int channels, int bits,
                               const PngEncodeOptions& options) {
    if (width <= 0 || height <= 0 || channels < 1 || channels > 4 || (bits != 8 && bits != 16) || !pixels)
        throw Error(cat("PNG encoder: expected positive size, 1..4 channels, 8 or 16 bits and pixel data, got ", width,
                        "x", height, ", ", channels, " channels, ", bits, " bits", pixels ? "" : ", no data"));
    if (options.level < 1 || options.level > 9)
        throw Error(cat("PNG encoder: compression level must be 1..9, got ", options.level));
    const size_t row_bytes = size_t(width) * size_t(channels) * size_t(bits / 8);
    if (row_bytes + 1 > std::numeric_limits<uInt>::max() / 2)
        throw Error(cat("PNG encoder: a row of ", width, " pixels is too wide"));
    const auto* src = static_cast<const uint8_t*>(pixels);

    // Bands of whole rows, about kBandBytes each: a function of the image only.
    const int rows_per_band = static_cast<int>(std::max<size_t>(1, kBandBytes / (row_bytes + 1)));
    const int band_count = (height + rows_per_band - 1) / rows_per_band;
    std::vector<Band> bands(static_cast<size_t>(band_count));
    const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
    const unsigned threads = std::min<unsigned>(options.threads > 0 ? unsigned(options.threads) : hardware,
                                                unsigned(band_count));
    std::atomic<int> next{0};
    std::vector<std::exception_ptr> failures(threads);
    auto work = [&](unsigned t) {
        try {
            for (int b = next.fetch_add(1); b < band_count; b = next.fetch_add(1)) {
                const int y0 = b * rows_per_band, y1 = std::min(height, y0 + rows_per_band);
                encodeBand(src, row_bytes, bits, y0, y1, b + 1 == band_count, options.level, bands[size_t(b)]);
            }
        } catch (...) {
            failures[t] = std::current_exception();
            next = band_count;
        }
    };
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work, t);
    work(0);
    for (std::thread& th : pool) th.join();
    for (const std::exception_ptr& e : failures)
        if (e) std::rethrow_exception(e);

    // Adler-32 of the whole filtered stream from the bands' own sums.
    uLong adler = adler32(0L, nullptr, 0);
    size_t deflated = 0;
    for (const Band& band : bands) {
        adler = adler32_combine(adler, band.adler, static_cast<z_off_t>(band.filtered_bytes));
        deflated += band.deflated.size();
    }

    std::vector<uint8_t> out(kSignature.begin(), kSignature.end());
    out.reserve(deflated + 1024);
    std::array<uint8_t, 13> ihdr{};
    const auto be32 = [](uint8_t* p, uint32_t v) {
        p[0] = uint8_t(v >> 24), p[1] = uint8_t(v >> 16), p[2] = uint8_t(v >> 8), p[3] = uint8_t(v);
    };
    be32(ihdr.data(), static_cast<uint32_t>(width));
    be32(ihdr.data() + 4, static_cast<uint32_t>(height));
    static constexpr uint8_t kColourType[] = {0, 4, 2, 6};  // grey, grey + alpha, RGB, RGBA
    ihdr[8] = static_cast<uint8_t>(bits);
    ihdr[9] = kColourType[channels - 1];
    // ihdr[10..12]: deflate, adaptive filtering (per-row filter bytes), no interlace.
    putChunk(out, "IHDR", {ihdr});
    // The zlib header (32 KiB window, no dictionary; FLEVEL is informative
    // only) opens the first IDAT, the Adler-32 trailer closes the last one.
    const std::array<uint8_t, 2> zlib_header = {0x78, static_cast<uint8_t>(options.level <= 5 ? 0x5E : 0x9C)};
    std::array<uint8_t, 4> trailer{};
    be32(trailer.data(), static_cast<uint32_t>(adler));
    // One IDAT per band.
    for (size_t b = 0; b < bands.size(); ++b) {
        const std::span<const uint8_t> none;
        putChunk(out, "IDAT", {b == 0 ? std::span<const uint8_t>(zlib_header) : none, bands[b].deflated,
                               b + 1 == bands.size() ? std::span<const uint8_t>(trailer) : none});
        std::vector<uint8_t>().swap(bands[b].deflated);
    }
    putChunk(out, "IEND", {});
    return out;
}

}  // namespace vktex
