#include "vdb/DirectFile.h"

#include <fcntl.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <thread>
#include <utility>

namespace vdbnoise::detail {

namespace {

constexpr std::size_t kAlign = kDirectAlign;

/// Opens path for direct writes (-1 where the file system cannot).
int openDirect(const char* path)
{
    if (!path) return -1;
    const int saved = errno;
    const int fd = ::open(path, O_WRONLY | O_DIRECT | O_CLOEXEC);
    errno = saved;  // a refusal only means buffered writes
    return fd;
}

/// Writes size bytes at offset through fd: 0, or the errno of the failure.
int writeAll(int fd, const char* data, std::size_t size, off_t offset)
{
    while (size > 0) {
        errno = 0;
        const ssize_t n = ::pwrite(fd, data, size, offset);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return errno != 0 ? errno : EIO;
        data += n, size -= std::size_t(n), offset += n;
    }
    return 0;
}

/// writeAll of a block, then the disk asked to start on what the file has so far (no wait;
/// errors are fsync's to report), so that the fsync at the end waits less.
int writeBlockBuffered(int fd, const char* data, std::size_t size, off_t offset)
{
    const int e = writeAll(fd, data, size, offset);
    if (e == 0) ::sync_file_range(fd, 0, 0, SYNC_FILE_RANGE_WRITE);
    return e;
}

}  // namespace

UniqueFd::~UniqueFd()
{
    if (mFd >= 0) ::close(mFd);
}

int UniqueFd::close()
{
    const int fd = mFd;
    mFd = -1;
    if (fd < 0 || ::close(fd) == 0) return 0;
    return errno != 0 ? errno : EIO;
}

void AlignedFree::operator()(char* p) const
{
    std::free(p);
}

AlignedBytes allocateAligned(std::size_t bytes)
{
    void* p = nullptr;
    const std::size_t size = (std::max<std::size_t>(bytes, 1) + kAlign - 1) / kAlign * kAlign;
    if (::posix_memalign(&p, kAlign, size) != 0) throw std::bad_alloc();
    return AlignedBytes(static_cast<char*>(p));
}

/// The direct writes' thread: one block in flight at a time.
struct DirectFileBuf::Writer {
    Writer(int directFd, int fd) : directFd(directFd), fd(fd), thread([this] { run(); }) {}

    ~Writer()
    {
        {
            const std::lock_guard<std::mutex> lock(mutex);
            stop = true;
        }
        work.notify_one();
        thread.join();
        if (directFd >= 0) ::close(directFd);
    }

    /// Waits until no write is in flight; the errno of the first that failed (0: none).
    int wait()
    {
        std::unique_lock<std::mutex> lock(mutex);
        idle.wait(lock, [this] { return !busy; });
        return error;
    }

    /// Starts writing size bytes of data at offset (no write in flight: wait() first).
    void start(const char* d, std::size_t n, off_t o)
    {
        {
            const std::lock_guard<std::mutex> lock(mutex);
            data = d, size = n, offset = o, busy = true;
        }
        work.notify_one();
    }

    void run()
    {
        std::unique_lock<std::mutex> lock(mutex);
        for (;;) {
            work.wait(lock, [this] { return busy || stop; });
            if (!busy) return;
            lock.unlock();
            const int e = write(data, size, offset);
            lock.lock();
            if (e != 0 && error == 0) error = e;
            busy = false;
            idle.notify_all();
        }
    }

    /// Direct where the file system takes it, else buffered: 0 or the errno of the failure.
    int write(const char* d, std::size_t n, off_t o)
    {
        while (n > 0 && directFd >= 0) {
            errno = 0;
            const ssize_t k = ::pwrite(directFd, d, n, o);
            if (k < 0 && errno == EINTR) continue;
            if (k < 0 && errno == EINVAL) {
                // The file system takes no direct writes (or not these): buffered from here on.
                ::close(directFd);
                directFd = -1;
                break;
            }
            if (k <= 0) return errno != 0 ? errno : EIO;
            direct = true;
            d += k, n -= std::size_t(k), o += k;
            // A short write leaves the rest unaligned only at the end of what the disk took.
            if (n > 0 && std::size_t(k) % kAlign != 0) break;
        }
        return n == 0 ? 0 : writeBlockBuffered(fd, d, n, o);
    }

    int directFd;  // written by the thread only
    const int fd;
    std::atomic<bool> direct{false};
    std::mutex mutex;
    std::condition_variable work, idle;
    bool busy = false, stop = false;
    int error = 0;
    const char* data = nullptr;
    std::size_t size = 0;
    off_t offset = 0;
    std::thread thread;  // last: it starts once the members above exist
};

DirectFileBuf::DirectFileBuf(int fd, const char* directPath, std::size_t block)
    : mFd(fd),
      mBlock(std::max(kAlign, block / kAlign * kAlign)),
      mBuffer(allocateAligned(mBlock)),
      mSpare(allocateAligned(mBlock))
{
    const int directFd = openDirect(directPath);
    if (directFd >= 0) {
        try {
            mWriter = std::make_unique<Writer>(directFd, fd);
        } catch (...) {
            ::close(directFd);
            throw;
        }
    }
    restartAt(0);
}

DirectFileBuf::~DirectFileBuf() = default;

bool DirectFileBuf::directWrites() const
{
    return mWriter && mWriter->direct;
}

void DirectFileBuf::restartAt(off_t pos)
{
    mStart = pos / off_t(kAlign) * off_t(kAlign);
    mSkip = std::size_t(pos - mStart);
    setp(mBuffer.get(), mBuffer.get() + mBlock);
    pbump(int(mSkip));
}

bool DirectFileBuf::fail(int error)
{
    mFailed = true;
    mError = error != 0 ? error : EIO;
    setp(nullptr, nullptr);  // every later write reaches overflow or xsputn, and fails
    return false;
}

bool DirectFileBuf::drain()
{
    if (mFailed) return false;
    const int e = mWriter ? mWriter->wait() : 0;
    return e == 0 || fail(e);
}

bool DirectFileBuf::writeBuffered(const char* data, std::size_t size, off_t offset)
{
    if (!drain()) return false;
    if (mObserver) mObserver(data, size, offset);
    const int e = writeAll(mFd, data, size, offset);
    return e == 0 || fail(e);
}

bool DirectFileBuf::handOff(std::size_t from, std::size_t to)
{
    if (!drain()) return false;
    const char* const data = mBuffer.get() + from;
    if (mObserver) mObserver(data, to - from, mStart + off_t(from));
    if (mWriter) {
        mWriter->start(data, to - from, mStart + off_t(from));
    } else {
        const int e = writeBlockBuffered(mFd, data, to - from, mStart + off_t(from));
        if (e != 0) return fail(e);
    }
    std::swap(mBuffer, mSpare);
    return true;
}

bool DirectFileBuf::flush(bool all)
{
    if (mFailed) return false;
    std::size_t used = std::size_t(pptr() - pbase());
    const std::size_t whole = used / kAlign * kAlign;  // the end of the whole pages
    if (whole > 0) {
        std::size_t from = mSkip;  // the first byte not yet written
        // A first page that starts mid-page (after a seek) goes through the page cache.
        if (mSkip > 0) {
            if (!writeBuffered(mBuffer.get() + mSkip, kAlign - mSkip, mStart + off_t(mSkip)))
                return false;
            from = kAlign;
        }
        // The last partial page, in this buffer (which goes out as the spare if handed off).
        const char* const tail = mBuffer.get() + whole;
        if (whole > from && !handOff(from, whole)) return false;
        // The last partial page moves to the front; the buffer starts on a page again.
        std::memmove(mBuffer.get(), tail, used - whole);
        mStart += off_t(whole);
        mSkip = 0;
        used -= whole;
        setp(mBuffer.get(), mBuffer.get() + mBlock);
        pbump(int(used));
    }
    // A seek past the end writes nothing: only bytes written move the end.
    if (used > mSkip) mEnd = std::max(mEnd, mStart + off_t(used));
    if (!all) return true;
    if (used > mSkip &&
        !writeBuffered(mBuffer.get() + mSkip, used - mSkip, mStart + off_t(mSkip))) {
        return false;
    }
    restartAt(mStart + off_t(used));
    return drain();
}

DirectFileBuf::int_type DirectFileBuf::overflow(int_type c)
{
    if (!flush(false)) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
        *pptr() = traits_type::to_char_type(c);
        pbump(1);
    }
    return traits_type::not_eof(c);
}

std::streamsize DirectFileBuf::xsputn(const char* s, std::streamsize n)
{
    std::streamsize done = 0;
    while (done < n) {
        if (pptr() == epptr() && !flush(false)) return done;
        const std::streamsize k = std::min<std::streamsize>(epptr() - pptr(), n - done);
        std::memcpy(pptr(), s + done, std::size_t(k));
        pbump(int(k));
        done += k;
    }
    return done;
}

int DirectFileBuf::sync()
{
    return flush(true) ? 0 : -1;
}

DirectFileBuf::pos_type DirectFileBuf::seekoff(off_type off, std::ios_base::seekdir dir,
                                               std::ios_base::openmode which)
{
    if (mFailed || !(which & std::ios_base::out)) return pos_type(off_type(-1));
    const std::size_t pending = std::size_t(pptr() - pbase());
    const off_t here = mStart + off_t(pending);
    if (dir == std::ios_base::cur && off == 0) return pos_type(off_type(here));
    const off_t end = pending > mSkip ? std::max(mEnd, here) : mEnd;
    const off_t base = dir == std::ios_base::beg ? 0 : dir == std::ios_base::cur ? here : end;
    const off_t target = base + off_t(off);
    if (target < 0 || !flush(true)) return pos_type(off_type(-1));
    restartAt(target);
    return pos_type(off_type(target));
}

DirectFileBuf::pos_type DirectFileBuf::seekpos(pos_type pos, std::ios_base::openmode which)
{
    return seekoff(off_type(pos), std::ios_base::beg, which);
}

int writeFileThrough(int fd, const char* path, const std::function<void(std::ostream&)>& write,
                     DirectFileBuf::Observer observer)
{
    DirectFileBuf file(fd, path);
    file.observe(std::move(observer));
    errno = 0;
    try {
        std::ostream os(&file);
        os.exceptions(std::ios::badbit | std::ios::failbit);
        write(os);
        os.flush();
    } catch (const std::ios_base::failure&) {
        return file.error() != 0 ? file.error() : errno != 0 ? errno : EIO;
    }
    // A failure inside tellp sets no stream state; the buffer remembers it.
    return file.failed() ? file.error() : 0;
}

ssize_t readFile(int fd, int directFd, char* data, std::size_t size, off_t offset)
{
    std::size_t done = 0;
    bool direct = directFd >= 0 && offset % off_t(kAlign) == 0;
    while (done < size) {
        // Direct reads take whole pages; the caller's buffer holds them (allocateAligned).
        const std::size_t want =
            direct ? (size - done + kAlign - 1) / kAlign * kAlign : size - done;
        const ssize_t n = ::pread(direct ? directFd : fd, data + done, want, offset + off_t(done));
        if (n < 0 && errno == EINTR) continue;
        if (n < 0 && direct && errno == EINVAL) {
            direct = false;
            continue;
        }
        if (n < 0) return -1;
        if (n == 0) break;
        done += std::size_t(n);
        if (direct && std::size_t(n) % kAlign != 0) direct = false;  // the end of the file
    }
    return ssize_t(std::min(done, size));
}

}  // namespace vdbnoise::detail
