#pragma once

/// @file vdb/DirectFile.h
/// @brief Writing and reading large files past the page cache (internal; no OpenVDB).
///
/// A volume written through the page cache costs a copy of every byte into pages the kernel
/// allocates for it, and on a virtual machine whose free memory the host reclaims those pages
/// are fresh memory: measured on this project's CI machine, 68 MiB written to a new file took
/// 160 ms buffered and 15 ms with O_DIRECT (bench "cli"). DirectFileBuf writes every whole page
/// of a file with O_DIRECT, straight from its own page-aligned buffer, and only the partial pages
/// at the ends of a run of writes (a seek, the end of the file) through the page cache; the
/// kernel keeps the two coherent. Where the file system refuses O_DIRECT, it writes everything
/// buffered.

#include <sys/types.h>

#include <cstddef>
#include <functional>
#include <memory>
#include <ostream>
#include <streambuf>

namespace vdbnoise::detail {

/// Alignment of direct transfers: file offsets, sizes and memory addresses (the page size, a
/// multiple of any device's logical block size).
constexpr std::size_t kDirectAlign = 4096;

/// A file descriptor, closed when it goes out of scope unless close() closed it first.
class UniqueFd {
public:
    explicit UniqueFd(int fd) : mFd(fd) {}
    ~UniqueFd();
    UniqueFd(const UniqueFd&) = delete;
    UniqueFd& operator=(const UniqueFd&) = delete;
    int get() const { return mFd; }
    /// Closes it now: 0, or the errno of a close that failed.
    int close();

private:
    int mFd;
};

/// Page-aligned memory of a given size (freed with the pointer).
struct AlignedFree {
    void operator()(char* p) const;
};
using AlignedBytes = std::unique_ptr<char[], AlignedFree>;
AlignedBytes allocateAligned(std::size_t bytes);

/// An output stream buffer writing the empty file open at fd (which it does not own) from
/// offset 0, in blocks of `block` bytes (a multiple of kDirectAlign). Seeks, tellp and sync
/// behave as on a file. Every whole page goes out with O_DIRECT, through the same file opened
/// again at directPath, when directPath is not null and the file system accepts it
/// (directWrites() says whether any did); the rest with pwrite. Direct writes run on a thread of
/// their own, one block at a time, while the next block fills (the disk's time overlaps the
/// caller's); every other write, seek and sync waits for the block in flight first, so the
/// file's bytes land in the order written. A failed write is sticky: every later write, seek
/// and sync fails too, failed() says so and error() gives its errno (a failure inside tellp
/// sets no stream state, so the writer must ask). The destructor drops what is buffered: a
/// writer flushes first (ostream::flush).
class DirectFileBuf final : public std::streambuf {
public:
    DirectFileBuf(int fd, const char* directPath, std::size_t block = std::size_t(4) << 20);
    ~DirectFileBuf() override;
    DirectFileBuf(const DirectFileBuf&) = delete;
    DirectFileBuf& operator=(const DirectFileBuf&) = delete;

    /// Called with the bytes of every write, in file order, with their file offset, when they
    /// are handed to the file (before a direct write completes; a failure is reported by the
    /// write, seek or sync that follows).
    using Observer = std::function<void(const char* data, std::size_t size, off_t offset)>;
    void observe(Observer observer) { mObserver = std::move(observer); }

    bool failed() const { return mFailed; }
    int error() const { return mError; }
    bool directWrites() const;

protected:
    int_type overflow(int_type c) override;
    std::streamsize xsputn(const char* s, std::streamsize n) override;
    int sync() override;
    pos_type seekoff(off_type off, std::ios_base::seekdir dir,
                     std::ios_base::openmode which) override;
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override;

private:
    struct Writer;  // the thread of the direct writes

    /// Writes the buffer's whole pages (directly, in the background) and moves the last partial
    /// one to the front of the next buffer; everything when all is set (the partial pages
    /// buffered), then waits for the write in flight.
    bool flush(bool all);
    bool writeBuffered(const char* data, std::size_t size, off_t offset);
    /// Hands [from, to) of the buffer to the writer thread and swaps in the spare buffer.
    bool handOff(std::size_t from, std::size_t to);
    /// Waits for the direct write in flight; false (and failed) if it or an earlier one failed.
    bool drain();
    bool fail(int error);
    /// Starts an empty buffer at file offset pos.
    void restartAt(off_t pos);

    int mFd;
    std::size_t mBlock;
    AlignedBytes mBuffer, mSpare;
    std::unique_ptr<Writer> mWriter;  // null without direct writes
    off_t mStart = 0;                 // the file offset of mBuffer[0] (a multiple of kDirectAlign)
    std::size_t mSkip = 0;            // bytes before the first valid one (a seek to mid-page)
    off_t mEnd = 0;                   // the file's size so far
    Observer mObserver;
    bool mFailed = false;
    int mError = 0;
};

/// Fills the empty file open at fd (at path) through a DirectFileBuf: write(os) writes a stream
/// that throws std::ios_base::failure at any failed write, seek or flush, and is flushed after
/// it; observer, if set, sees the bytes. Returns 0, or the errno of the first failure (the
/// buffer's own where it failed on the writer thread, else errno, else EIO); exceptions other
/// than std::ios_base::failure pass through.
int writeFileThrough(int fd, const char* path, const std::function<void(std::ostream&)>& write,
                     DirectFileBuf::Observer observer = {});

/// Reads up to size bytes at offset of the file open at fd (fewer only at its end) into data.
/// With directFd ≥ 0 and offset a multiple of kDirectAlign, the file is read past the page cache
/// through directFd in whole pages: data must then be page-aligned and hold size rounded up to a
/// multiple of kDirectAlign (allocateAligned); where the file system refuses (EINVAL) it is read
/// through fd. Returns the bytes read (at most size), or -1 with errno set.
ssize_t readFile(int fd, int directFd, char* data, std::size_t size, off_t offset);

}  // namespace vdbnoise::detail
