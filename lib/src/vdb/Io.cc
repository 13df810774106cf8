#include "vdbnoise/vdb/Io.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/detail/BlockStreamBuf.h"
#include "vdbnoise/detail/Hash.h"
#include "vdbnoise/version.h"

#include "noise/NameTable.h"
#include "vdb/ParallelBuffers.h"
#include "vdb/TempFile.h"

#include <openvdb/io/Archive.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <vector>

namespace vdbnoise {

namespace {

std::string directoryOf(const std::string& path)
{
    const size_t slash = path.find_last_of('/');
    if (slash == std::string::npos) return ".";
    if (slash == 0) return "/";
    return path.substr(0, slash);
}

}  // namespace

namespace detail {

std::string makeTemporaryBeside(const std::string& path)
{
    const std::string dir = directoryOf(path);
    const size_t slash = path.find_last_of('/');
    const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
    std::string tmpl = dir + "/." + base + ".tmp.XXXXXX";
    const int fd = mkstemp(tmpl.data());
    if (fd < 0) {
        OPENVDB_THROW(openvdb::IoError,
                      "cannot write to directory '" << dir << "': " << std::strerror(errno));
    }
    // mkstemp creates the file 0600; a finished output gets the usual 0666 & ~umask.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ::fchmod(fd, 0666 & ~mask);
    ::close(fd);
    return tmpl;
}

void writeAtomically(const std::string& path,
                     const std::function<void(const std::string& tmp)>& write)
{
    const std::string tmp = makeTemporaryBeside(path);
    try {
        write(tmp);
        if (std::rename(tmp.c_str(), path.c_str()) != 0) {
            OPENVDB_THROW(openvdb::IoError,
                          "cannot rename into '" << path << "': " << std::strerror(errno));
        }
    } catch (const openvdb::Exception&) {
        std::remove(tmp.c_str());
        throw;
    } catch (const std::exception& e) {
        std::remove(tmp.c_str());
        OPENVDB_THROW(openvdb::IoError, "cannot write '" << path << "': " << e.what());
    }
}

}  // namespace detail

namespace {

using detail::makeTemporaryBeside;

/// An archive writing to a stream the caller owns, so that the caller sees a failed write
/// (io::File::write does not look at its stream's state after writing).
class StreamArchive : public openvdb::io::Archive {
public:
    void writeTo(std::ostream& os, const openvdb::GridCPtrVec& grids,
                 const openvdb::MetaMap& fileMetadata) const
    {
        Archive::write(os, grids, /*seekable=*/true, fileMetadata);
    }
};

/// The header of a VDB file before its UUID: magic number (8 bytes), file format version (4),
/// library version (4 + 4) and the has-grid-offsets flag (1); then the UUID that io::Archive
/// draws at random, as 36 ASCII characters (8-4-4-4-12 hexadecimal digits).
constexpr off_t kUuidOffset = 21;
constexpr size_t kUuidLength = 36;

bool isUuidText(const char* text)
{
    for (size_t i = 0; i < kUuidLength; ++i) {
        const bool dash = i == 8 || i == 13 || i == 18 || i == 23;
        if (dash ? text[i] != '-' : !std::isxdigit(static_cast<unsigned char>(text[i])))
            return false;
    }
    return true;
}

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
    void update(const unsigned char* data, size_t size)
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
        for (size_t i = mPending; i < 8; ++i) mBytes[i] = 0;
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
    size_t mPending = 0;
};

/// Writes the grids into tmp; throws IoError naming the cause (a full disk, a file size limit)
/// when any byte could not be written.
void writeArchive(const std::string& tmp, const std::string& path,
                  const openvdb::GridCPtrVec& grids, uint32_t codec,
                  const openvdb::MetaMap& fileMetadata)
{
    std::ofstream out(tmp, std::ios::out | std::ios::binary | std::ios::trunc);
    if (!out) {
        OPENVDB_THROW(openvdb::IoError, "cannot write '" << path << "': " << std::strerror(errno));
    }
    // Stop at the first failed write instead of compressing the rest for nothing.
    out.exceptions(std::ios::badbit);
    int error = 0;
    errno = 0;
    // One system call per 4 MiB block instead of one per leaf (detail/BlockStreamBuf.h). A block
    // that cannot be written fails the write, seek or flush that flushes it, and all after it.
    // After each block the disk is asked to start writing what the file has so far (advice: no
    // wait, errors are fsync's to report), so that the fsync at the end waits for the last blocks
    // only, not for the whole file.
    const int advice = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
    errno = 0;  // a failed open is only advice lost
    const std::unique_ptr<const int, void (*)(const int*)> closeAdvice(&advice, [](const int* fd) {
        if (*fd >= 0) ::close(*fd);
    });
    detail::BlockStreamBuf blocks(out.rdbuf(), size_t(4) << 20, [advice] {
        const int saved = errno;
        if (advice >= 0) ::sync_file_range(advice, 0, 0, SYNC_FILE_RANGE_WRITE);
        errno = saved;
    });
    // The cause of a failed block: its own errno (it may have been written on another thread,
    // the leaf buffers are serialised in parallel), else this thread's.
    const auto cause = [&blocks] {
        return blocks.error() != 0 ? blocks.error() : errno != 0 ? errno : EIO;
    };
    try {
        std::ostream os(&blocks);
        os.exceptions(std::ios::badbit | std::ios::failbit);
        StreamArchive archive;
        archive.setCompression(codec);
        archive.writeTo(os, grids, fileMetadata);
        os.flush();
        out.flush();
    } catch (const std::ios_base::failure&) {
        error = cause();
    }
    // A failure inside tellp sets no stream state; the buffer remembers it.
    if (error == 0 && blocks.failed()) error = cause();
    if (error == 0) {
        out.exceptions(std::ios::goodbit);
        errno = 0;
        out.close();
        if (out.fail()) error = errno != 0 ? errno : EIO;
    }
    if (error != 0) {
        OPENVDB_THROW(openvdb::IoError, "cannot write '" << path << "': " << std::strerror(error));
    }
}

/// Reads up to size bytes at offset (fewer only at the end of the file); -1 on error.
ssize_t readAt(int fd, unsigned char* data, size_t size, off_t offset)
{
    size_t done = 0;
    while (done < size) {
        const ssize_t n = ::pread(fd, data + done, size - done, offset + off_t(done));
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) return -1;
        if (n == 0) break;
        done += size_t(n);
    }
    return ssize_t(done);
}

/// The 128-bit hash of one piece of a file: four independent xxHash64-style lanes over its
/// 32-byte stripes (a multiply and a rotation per word, so the lanes overlap in the CPU), then a
/// ContentHash of the lanes, the bytes after the last stripe and the piece's length.
void pieceDigest(const unsigned char* data, size_t size, unsigned char out[16])
{
    constexpr uint64_t kP1 = 0x9E3779B185EBCA87ull, kP2 = 0xC2B2AE3D27D4EB4Full;
    uint64_t lane[4] = {kP1 + kP2, kP2, 0, 0 - kP1};
    size_t i = 0;
    for (; i + 32 <= size; i += 32) {
        for (int l = 0; l < 4; ++l) {
            const uint64_t v = lane[l] + loadLittleEndian(data + i + 8 * size_t(l)) * kP2;
            lane[l] = ((v << 31) | (v >> 33)) * kP1;
        }
    }
    // The lanes, the piece's length and the bytes after the last stripe (fewer than 32).
    unsigned char tail[32 + 8 + 32];
    for (int l = 0; l < 4; ++l)
        for (int b = 0; b < 8; ++b) tail[8 * l + b] = uint8_t(lane[l] >> (8 * b));
    for (int b = 0; b < 8; ++b) tail[32 + b] = uint8_t(uint64_t(size) >> (8 * b));
    std::memcpy(tail + 40, data + i, size - i);
    ContentHash hash;
    hash.update(tail, 40 + (size - i));
    hash.digest(out);
}

/// The UUID of the file open at fd: the hash of its header before the UUID and of the hashes of
/// the 1 MiB pieces of everything after it (pieceDigest), the pieces hashed in parallel (a fixed
/// split: the same UUID for any thread count). Sets error to errno when a read fails.
std::string contentUuid(int fd, const unsigned char* header, int& error)
{
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        error = errno;
        return {};
    }
    constexpr size_t kPiece = size_t(1) << 20;
    const off_t start = off_t(kUuidOffset + kUuidLength);
    const size_t rest = st.st_size > start ? size_t(st.st_size - start) : 0;
    const size_t pieces = (rest + kPiece - 1) / kPiece;
    std::vector<unsigned char> digests(16 * pieces);
    std::atomic<int> failed{0};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, pieces), [&](const auto& range) {
        std::vector<unsigned char> buffer(kPiece);
        for (size_t i = range.begin(); i != range.end(); ++i) {
            const size_t size = std::min(kPiece, rest - i * kPiece);
            const ssize_t n = readAt(fd, buffer.data(), size, start + off_t(i * kPiece));
            if (n != ssize_t(size)) {
                failed = n < 0 ? errno : EIO;
                return;
            }
            pieceDigest(buffer.data(), size, digests.data() + 16 * i);
        }
    });
    if (failed != 0) error = failed;
    ContentHash hash;
    hash.update(header, size_t(kUuidOffset));
    hash.update(digests.data(), digests.size());
    return hash.uuid();
}

/// Replaces the random UUID of the file at tmp with one hashed from every other byte of the
/// file, so that the same grids give the same file, byte for byte; then flushes it to disk.
void finishFile(const std::string& tmp, const std::string& path)
{
    const int fd = ::open(tmp.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) {
        OPENVDB_THROW(openvdb::IoError, "cannot write '" << path << "': " << std::strerror(errno));
    }
    int error = 0;
    bool knownLayout = false;
    unsigned char header[kUuidOffset + kUuidLength];
    const ssize_t got = readAt(fd, header, sizeof(header), 0);
    if (got < 0) {
        error = errno;
    } else if (size_t(got) == sizeof(header) &&
               isUuidText(reinterpret_cast<const char*>(header) + kUuidOffset)) {
        knownLayout = true;
        // Hand the bytes to the disk now, while they are hashed (fsync below then waits less).
        ::sync_file_range(fd, 0, 0, SYNC_FILE_RANGE_WRITE);
        const std::string uuid = contentUuid(fd, header, error);
        if (error == 0 &&
            ::pwrite(fd, uuid.data(), kUuidLength, kUuidOffset) != ssize_t(kUuidLength)) {
            error = errno != 0 ? errno : EIO;
        }
    }
    if (error == 0 && ::fsync(fd) != 0) error = errno;
    if (::close(fd) != 0 && error == 0) error = errno;
    if (error != 0) {
        OPENVDB_THROW(openvdb::IoError, "cannot write '" << path << "': " << std::strerror(error));
    }
    if (!knownLayout) {
        OPENVDB_THROW(openvdb::IoError,
                      "cannot write '" << path << "': OpenVDB wrote a header of unknown layout");
    }
}

}  // namespace

namespace {
constexpr detail::NamedValue<Compression> kCompressions[] = {
    {Compression::None, "none"}, {Compression::Blosc, "blosc"}, {Compression::Zip, "zip"}};
}  // namespace

Compression parseCompression(const std::string& name)
{
    return detail::valueNamed(kCompressions, name, "compression", /*ignoreCase=*/false);
}

const char* compressionName(Compression compression)
{
    return detail::nameOf(kCompressions, compression);
}

void checkWritable(const std::string& path)
{
    if (path.empty()) OPENVDB_THROW(openvdb::IoError, "no output file given");
    if (path.back() == '/')
        OPENVDB_THROW(openvdb::IoError, "output '" << path << "' is a directory");
    struct stat st;
    if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
        OPENVDB_THROW(openvdb::IoError, "output '" << path << "' is a directory");
    }
    const std::string tmp = makeTemporaryBeside(path);
    std::remove(tmp.c_str());
    if (::access(path.c_str(), F_OK) == 0 && ::access(path.c_str(), W_OK) != 0) {
        OPENVDB_THROW(openvdb::IoError, "cannot overwrite '" << path << "': permission denied");
    }
}

void stampMetadata(openvdb::GridBase& grid, int64_t seed, const SamplerStats& stats,
                   const std::string& parameters)
{
    grid.insertMeta(meta::kGenerator,
                    openvdb::StringMetadata(std::string("vdbnoise ") + kVersionString));
    grid.insertMeta(meta::kSeed, openvdb::Int64Metadata(seed));
    if (!parameters.empty())
        grid.insertMeta(meta::kParameters, openvdb::StringMetadata(parameters));
    grid.insertMeta(meta::kOctaves, openvdb::DoubleMetadata(stats.octaves));
    grid.insertMeta(meta::kStats, openvdb::StringMetadata(stats.toJson()));
}

void writeVdb(const std::string& path, const openvdb::GridCPtrVec& grids,
              const WriteOptions& options, const openvdb::MetaMap& fileMetadata)
{
    uint32_t codec = openvdb::io::COMPRESS_ACTIVE_MASK;
    if (options.compression == Compression::Blosc) codec |= openvdb::io::COMPRESS_BLOSC;
    if (options.compression == Compression::Zip) codec |= openvdb::io::COMPRESS_ZIP;
    // Compressed, the grids written share the caller's trees and transforms and compress their
    // leaf buffers in parallel (vdb/ParallelBuffers.h; uncompressed, the copy into the file is
    // the work, and it is serial either way). The half-float flag is grid metadata: the grids
    // written carry a copy of it with the flag set, leaving the caller's grids untouched (a copied
    // transform could differ in the last bit; a shared one cannot).
    const bool parallel = options.compression != Compression::None;
    openvdb::GridCPtrVec written;
    written.reserve(grids.size());
    for (const auto& grid : grids) {
        if (!options.halfFloat || !grid) {
            written.push_back(parallel ? detail::withParallelBuffers(grid) : grid);
            continue;
        }
        openvdb::MetaMap metadata(*grid);
        metadata.removeMeta(openvdb::GridBase::META_SAVE_HALF_FLOAT);
        metadata.insertMeta(openvdb::GridBase::META_SAVE_HALF_FLOAT, openvdb::BoolMetadata(true));
        written.push_back(parallel ? detail::withParallelBuffers(grid, &metadata)
                                   : grid->copyGridReplacingMetadata(metadata));
    }
    detail::writeAtomically(path, [&](const std::string& tmp) {
        writeArchive(tmp, path, written, codec, fileMetadata);
        // A deterministic UUID, and the data on disk before the rename makes the file visible.
        finishFile(tmp, path);
    });
}

bool isNvdbPath(const std::string& path)
{
    const std::string ext = ".nvdb";
    return path.size() >= ext.size() &&
           path.compare(path.size() - ext.size(), ext.size(), ext) == 0;
}

}  // namespace vdbnoise
