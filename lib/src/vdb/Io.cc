#include "vdbnoise/vdb/Io.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/version.h"

#include "noise/NameTable.h"
#include "vdb/ContentUuid.h"
#include "vdb/DirectFile.h"
#include "vdb/ParallelBuffers.h"
#include "vdb/TempFile.h"

#include <openvdb/io/Archive.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>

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

/// Writes the grids into tmp; throws IoError naming the cause (a full disk, a file size limit)
/// when any byte could not be written.
void writeArchive(const std::string& tmp, const std::string& path,
                  const openvdb::GridCPtrVec& grids, uint32_t codec,
                  const openvdb::MetaMap& fileMetadata, detail::PieceDigests& digests)
{
    detail::UniqueFd fd(::open(tmp.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC));
    if (fd.get() < 0) {
        OPENVDB_THROW(openvdb::IoError, "cannot write '" << path << "': " << std::strerror(errno));
    }
    // One system call per 4 MiB block instead of one per leaf, its whole pages written past the
    // page cache (vdb/DirectFile.h); the content UUID's pieces are hashed as they go out
    // (vdb/ContentUuid.h). A block that cannot be written fails the write, seek or flush that
    // writes it, and all after it.
    int error = detail::writeFileThrough(
        fd.get(), tmp.c_str(),
        [&](std::ostream& os) {
            StreamArchive archive;
            archive.setCompression(codec);
            archive.writeTo(os, grids, fileMetadata);
        },
        [&digests](const char* data, size_t size, off_t offset) {
            digests.written(data, size, offset);
        });
    const int closed = fd.close();
    if (error == 0) error = closed;
    if (error != 0) {
        OPENVDB_THROW(openvdb::IoError, "cannot write '" << path << "': " << std::strerror(error));
    }
}

/// Replaces the random UUID of the file at tmp with one hashed from every other byte of the
/// file, so that the same grids give the same file, byte for byte; then flushes it to disk.
void finishFile(const std::string& tmp, const std::string& path, detail::PieceDigests& digests)
{
    detail::UniqueFd fd(::open(tmp.c_str(), O_RDWR | O_CLOEXEC));
    if (fd.get() < 0) {
        OPENVDB_THROW(openvdb::IoError, "cannot write '" << path << "': " << std::strerror(errno));
    }
    int error = 0;
    bool knownLayout = false;
    unsigned char header[detail::kUuidOffset + detail::kUuidLength];
    const ssize_t got =
        detail::readFile(fd.get(), -1, reinterpret_cast<char*>(header), sizeof(header), 0);
    if (got < 0) {
        error = errno;
    } else if (size_t(got) == sizeof(header) &&
               detail::isUuidText(reinterpret_cast<const char*>(header) + detail::kUuidOffset)) {
        knownLayout = true;
        // Hand the pages written through the page cache (the patches, the ends) to the disk now,
        // while the UUID is made (fsync below then waits less).
        ::sync_file_range(fd.get(), 0, 0, SYNC_FILE_RANGE_WRITE);
        struct stat st {};
        if (::fstat(fd.get(), &st) != 0) {
            error = errno;
        } else {
            digests.finish(st.st_size);
            const std::string uuid =
                detail::contentUuid(fd.get(), tmp, header, st.st_size, &digests, error);
            if (error == 0 && ::pwrite(fd.get(), uuid.data(), detail::kUuidLength,
                                       detail::kUuidOffset) != ssize_t(detail::kUuidLength)) {
                error = errno != 0 ? errno : EIO;
            }
        }
    }
    if (error == 0 && ::fsync(fd.get()) != 0) error = errno;
    const int closed = fd.close();
    if (error == 0) error = closed;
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
        detail::PieceDigests digests;
        writeArchive(tmp, path, written, codec, fileMetadata, digests);
        // A deterministic UUID, and the data on disk before the rename makes the file visible.
        finishFile(tmp, path, digests);
    });
}

bool isNvdbPath(const std::string& path)
{
    const std::string ext = ".nvdb";
    if (path.size() < ext.size()) return false;
    for (size_t i = 0; i < ext.size(); ++i) {
        const char c = path[path.size() - ext.size() + i];
        if (char(std::tolower((unsigned char)c)) != ext[i]) return false;
    }
    return true;
}

}  // namespace vdbnoise
