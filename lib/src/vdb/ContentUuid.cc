#include "vdb/ContentUuid.h"

#include "vdbnoise/detail/Hash.h"

#include "vdb/DirectFile.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <fcntl.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace vdbnoise::detail {

namespace {

constexpr off_t kFirst = kUuidOffset + off_t(kUuidLength);  // the first byte hashed in pieces
constexpr std::size_t kPiece = std::size_t(1) << 20;

/// The little-endian 64-bit word at p.
uint64_t loadLittleEndian(const unsigned char* p)
{
    uint64_t w = 0;
    for (int i = 7; i >= 0; --i) w = (w << 8) | p[i];
    return w;
}

/// A 128-bit hash of a byte stream: two SplitMix64 chains over its little-endian 64-bit words.
class ContentHash {
public:
    void update(const unsigned char* data, std::size_t size)
    {
        mLength += size;
        while (size > 0 && mPending > 0) {
            mBytes[mPending++] = *data++, --size;
            if (mPending == 8) word(loadLittleEndian(mBytes)), mPending = 0;
        }
        for (; size >= 8; data += 8, size -= 8) word(loadLittleEndian(data));
        while (size > 0) mBytes[mPending++] = *data++, --size;
    }

    /// The 128-bit hash, big-endian (the stream's length included); ends the stream.
    void digest(unsigned char b[16])
    {
        for (std::size_t i = mPending; i < 8; ++i) mBytes[i] = 0;
        word(loadLittleEndian(mBytes));
        word(mLength);
        for (int i = 0; i < 8; ++i)
            b[i] = uint8_t(mA >> (56 - 8 * i)), b[8 + i] = uint8_t(mB >> (56 - 8 * i));
    }

    /// The hash as a UUID of version 8 (RFC 9562: custom) with the RFC 4122 variant.
    std::string uuid()
    {
        unsigned char b[16];
        digest(b);
        b[6] = uint8_t((b[6] & 0x0F) | 0x80);
        b[8] = uint8_t((b[8] & 0x3F) | 0x80);
        char text[kUuidLength + 1];
        std::snprintf(text, sizeof(text),
                      "%02x%02x%02x%02x-%02x%02x-%02x%02x-%02x%02x-%02x%02x%02x%02x%02x%02x", b[0],
                      b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8], b[9], b[10], b[11], b[12],
                      b[13], b[14], b[15]);
        return text;
    }

private:
    void word(uint64_t w)
    {
        mA = detail::mix64(mA ^ w);
        mB = detail::mix64(mB + (w ^ 0xA4093822299F31D0ull));
    }

    uint64_t mA = 0x243F6A8885A308D3ull, mB = 0x13198A2E03707344ull, mLength = 0;
    unsigned char mBytes[8] = {};
    std::size_t mPending = 0;
};

}  // namespace

/// The 128-bit hash of one piece of a file, fed its bytes in order in any number of calls: four
/// independent xxHash64-style lanes over its 32-byte stripes (a multiply and a rotation per
/// word, so the lanes overlap in the CPU), then a ContentHash of the lanes, the piece's length
/// and the bytes after the last stripe.
struct PieceDigests::Hasher {
    static constexpr uint64_t kP1 = 0x9E3779B185EBCA87ull, kP2 = 0xC2B2AE3D27D4EB4Full;
    uint64_t lane[4] = {kP1 + kP2, kP2, 0, 0 - kP1};
    unsigned char stripe[32] = {};
    std::size_t pending = 0;  // bytes in stripe
    uint64_t length = 0;

    void round(const unsigned char* p)
    {
        for (int l = 0; l < 4; ++l) {
            const uint64_t v = lane[l] + loadLittleEndian(p + 8 * std::size_t(l)) * kP2;
            lane[l] = ((v << 31) | (v >> 33)) * kP1;
        }
    }

    void update(const unsigned char* data, std::size_t size)
    {
        length += size;
        if (pending > 0) {
            const std::size_t take = std::min(32 - pending, size);
            std::memcpy(stripe + pending, data, take);
            pending += take, data += take, size -= take;
            if (pending < 32) return;
            round(stripe);
            pending = 0;
        }
        for (; size >= 32; data += 32, size -= 32) round(data);
        std::memcpy(stripe, data, size);
        pending = size;
    }

    void digest(unsigned char out[16]) const
    {
        unsigned char tail[32 + 8 + 32];
        for (int l = 0; l < 4; ++l)
            for (int b = 0; b < 8; ++b) tail[8 * l + b] = uint8_t(lane[l] >> (8 * b));
        for (int b = 0; b < 8; ++b) tail[32 + b] = uint8_t(length >> (8 * b));
        std::memcpy(tail + 40, stripe, pending);
        ContentHash hash;
        hash.update(tail, 40 + pending);
        hash.digest(out);
    }
};

bool isUuidText(const char* text)
{
    for (std::size_t i = 0; i < kUuidLength; ++i) {
        const bool dash = i == 8 || i == 13 || i == 18 || i == 23;
        if (dash ? text[i] != '-' : !std::isxdigit(static_cast<unsigned char>(text[i])))
            return false;
    }
    return true;
}

PieceDigests::PieceDigests() : mFrontier(kFirst), mCurrent(std::make_unique<Hasher>()) {}

PieceDigests::~PieceDigests() = default;

void PieceDigests::grow(std::size_t pieces)
{
    if (mState.size() >= pieces) return;
    mState.resize(pieces, kPending);
    mDigests.resize(16 * pieces);
}

void PieceDigests::markRewritten(off_t from, off_t to)
{
    const std::size_t first = std::size_t(from - kFirst) / kPiece;
    const std::size_t last = std::size_t(to - 1 - kFirst) / kPiece;
    grow(last + 1);
    for (std::size_t p = first; p <= last; ++p) mState[p] = kRewritten;
}

void PieceDigests::completePiece(std::size_t piece)
{
    grow(piece + 1);
    if (mState[piece] != kRewritten) {
        mCurrent->digest(mDigests.data() + 16 * piece);
        mState[piece] = kKnown;
    }
}

void PieceDigests::written(const char* data, std::size_t size, off_t offset)
{
    const off_t end = offset + off_t(size);
    if (end <= kFirst) return;  // the header and the UUID: finishing the file reads them
    if (offset < kFirst)
        data += kFirst - offset, size -= std::size_t(kFirst - offset), offset = kFirst;
    if (offset < mFrontier) markRewritten(offset, std::min(end, mFrontier));
    if (end <= mFrontier) return;
    if (offset > mFrontier) mInOrder = false;  // a gap: the rest is read back
    if (!mInOrder) return;
    const auto* bytes = reinterpret_cast<const unsigned char*>(data) + (mFrontier - offset);
    std::size_t left = std::size_t(end - mFrontier);
    while (left > 0) {
        const std::size_t piece = std::size_t(mFrontier - kFirst) / kPiece;
        const off_t pieceEnd = kFirst + off_t((piece + 1) * kPiece);
        const std::size_t take = std::min(left, std::size_t(pieceEnd - mFrontier));
        mCurrent->update(bytes, take);
        bytes += take, left -= take, mFrontier += off_t(take);
        if (mFrontier == pieceEnd) {
            completePiece(piece);
            *mCurrent = Hasher();
        }
    }
}

void PieceDigests::finish(off_t size)
{
    if (!mInOrder || mFrontier != size || size <= kFirst) return;
    if (mCurrent->length > 0) completePiece(std::size_t(mFrontier - kFirst) / kPiece);
}

bool PieceDigests::known(std::size_t piece) const
{
    return piece < mState.size() && mState[piece] == kKnown;
}

std::string contentUuid(int fd, const std::string& path, const unsigned char* header, off_t size,
                        const PieceDigests* known, int& error)
{
    const std::size_t rest = size > kFirst ? std::size_t(size - kFirst) : 0;
    const std::size_t pieces = (rest + kPiece - 1) / kPiece;
    std::vector<unsigned char> digests(16 * pieces);
    std::vector<std::size_t> unknown;
    for (std::size_t i = 0; i < pieces; ++i) {
        if (known && known->known(i))
            std::memcpy(digests.data() + 16 * i, known->digest(i), 16);
        else
            unknown.push_back(i);
    }
    std::atomic<int> failed{0};
    // The file was written past the page cache (DirectFileBuf): it is read back the same way,
    // whole pages from the one holding each piece's first byte (buffered where the file system
    // refuses).
    const UniqueFd directFd(
        unknown.empty() ? -1 : ::open(path.c_str(), O_RDONLY | O_DIRECT | O_CLOEXEC));
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, unknown.size()), [&](const auto& range) {
        const AlignedBytes buffer = allocateAligned(kPiece + kDirectAlign);
        for (std::size_t u = range.begin(); u != range.end(); ++u) {
            const std::size_t i = unknown[u];
            const std::size_t size = std::min(kPiece, rest - i * kPiece);
            const off_t first = kFirst + off_t(i * kPiece);
            const off_t page = first / off_t(kDirectAlign) * off_t(kDirectAlign);
            const std::size_t skip = std::size_t(first - page);
            const ssize_t n = readFile(fd, directFd.get(), buffer.get(), skip + size, page);
            if (n != ssize_t(skip + size)) {
                failed = n < 0 ? errno : EIO;
                return;
            }
            PieceDigests::Hasher hasher;
            hasher.update(reinterpret_cast<const unsigned char*>(buffer.get()) + skip, size);
            hasher.digest(digests.data() + 16 * i);
        }
    });
    if (failed != 0) error = failed;
    ContentHash hash;
    hash.update(header, std::size_t(kUuidOffset));
    hash.update(digests.data(), digests.size());
    return hash.uuid();
}

}  // namespace vdbnoise::detail
