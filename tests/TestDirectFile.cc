// Writing files past the page cache (lib/src/vdb/DirectFile.h) and the content UUID's pieces
// hashed while writing (lib/src/vdb/ContentUuid.h): every pattern of writes and seeks gives the
// bytes a plain model of a file gives, with direct writes and without, for small and large
// blocks; the writes reach the observer in file order; the digests made while writing give the
// UUID that reading the whole file back gives, pieces rewritten by later seeks included; a
// failed write is sticky and says why.

#include "TestUtil.h"

#include "vdb/ContentUuid.h"
#include "vdb/DirectFile.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <random>
#include <string>
#include <vector>

using namespace vdbnoise;
using vdbnoise::test::fileBytes;

namespace {

/// A file in a fresh directory under /tmp, removed with it.
struct TempFile {
    std::string dir, path;
    TempFile()
    {
        char tmpl[] = "/tmp/vdbnoise_direct_XXXXXX";
        dir = mkdtemp(tmpl);
        path = dir + "/file.bin";
    }
    ~TempFile()
    {
        std::remove(path.c_str());
        ::rmdir(dir.c_str());
    }
};

/// A file as a string: writes at a position, extending with zeros.
struct FileModel {
    std::string bytes;
    void write(const char* data, size_t size, size_t offset)
    {
        if (bytes.size() < offset + size) bytes.resize(offset + size, '\0');
        bytes.replace(offset, size, data, size);
    }
};

/// Writes a seeded pattern to os and to model: runs of writes of 1 byte to 300 KiB, seeks back
/// into what was written (as OpenVDB patches each grid's offsets) and to the end, a seek past the
/// end, a seek past the end (when holes is set), and tellp checked at every step. About `bytes`
/// bytes in all.
void writePattern(std::ostream& os, FileModel& model, uint32_t seed, size_t bytes, bool holes)
{
    std::mt19937 rng(seed);
    size_t pos = 0;
    std::string data;
    while (model.bytes.size() < bytes) {
        const int op = int(rng() % 16);
        if (op < 12) {
            const size_t size = op < 4    ? 1 + rng() % 64
                                : op < 10 ? 1 + rng() % 20000
                                          : rng() % 300000;
            data.resize(size);
            for (char& c : data) c = char(rng());
            os.write(data.data(), std::streamsize(size));
            model.write(data.data(), size, pos);
            pos += size;
        } else if (op < 14 && !model.bytes.empty()) {
            pos = rng() % model.bytes.size();  // a patch: a few bytes back in the file
            os.seekp(std::streamoff(pos));
            const size_t size = 1 + rng() % 24;
            data.assign(size, char(rng()));
            os.write(data.data(), std::streamsize(size));
            model.write(data.data(), size, pos);
            pos += size;
            os.seekp(0, std::ios::end);
            pos = model.bytes.size();
        } else if (op == 14 && holes) {
            // Past the end: the file grows (a hole of zeros) only when a write follows.
            pos = model.bytes.size() + 100;
            os.seekp(std::streamoff(pos));
        } else {
            os.flush();
        }
        ASSERT_EQ(size_t(os.tellp()), pos);
    }
    os.flush();
}

/// Whether the file system holding path takes O_DIRECT.
bool takesDirect(const std::string& path)
{
    const int fd = ::open(path.c_str(), O_WRONLY | O_DIRECT | O_CLOEXEC);
    if (fd < 0) return false;
    ::close(fd);
    return true;
}

}  // namespace

TEST(DirectFileBuf, WritesWhatAPlainFileWouldForAnyPatternOfWritesAndSeeks)
{
    for (const bool direct : {true, false}) {
        for (const size_t block : {size_t(4096), size_t(3 * 4096), size_t(1) << 20}) {
            for (const uint32_t seed : {1u, 2u, 3u}) {
                TempFile file;
                const int fd =
                    ::open(file.path.c_str(), O_CREAT | O_TRUNC | O_WRONLY | O_CLOEXEC, 0644);
                ASSERT_GE(fd, 0);
                FileModel model, observed;
                bool wrote = false;
                {
                    detail::DirectFileBuf buffer(fd, direct ? file.path.c_str() : nullptr, block);
                    buffer.observe([&](const char* data, size_t size, off_t offset) {
                        observed.write(data, size, size_t(offset));
                    });
                    std::ostream os(&buffer);
                    writePattern(os, model, seed, size_t(5) << 20, /*holes=*/true);
                    EXPECT_FALSE(buffer.failed());
                    wrote = buffer.directWrites();
                }
                ASSERT_EQ(::close(fd), 0);
                const std::string bytes = fileBytes(file.path);
                const std::string what = std::string(direct ? "direct" : "buffered") + " block " +
                                         std::to_string(block) + " seed " + std::to_string(seed);
                ASSERT_EQ(bytes.size(), model.bytes.size()) << what;
                EXPECT_TRUE(bytes == model.bytes) << what;
                // The observer saw every write, so replaying them gives the file too (holes are
                // never written: they stay zero in both).
                observed.bytes.resize(model.bytes.size(), '\0');
                EXPECT_TRUE(observed.bytes == model.bytes) << what;
                EXPECT_EQ(wrote, direct && takesDirect(file.path)) << what;
            }
        }
    }
}

TEST(DirectFileBuf, AFailedWriteIsStickyAndKeepsItsErrno)
{
    TempFile file;
    std::ofstream(file.path) << "x";
    const int fd = ::open(file.path.c_str(), O_RDONLY | O_CLOEXEC);  // writes fail: EBADF
    ASSERT_GE(fd, 0);
    {
        detail::DirectFileBuf buffer(fd, nullptr, 4096);
        std::ostream os(&buffer);
        const std::string data(10000, 'a');
        os.write(data.data(), std::streamsize(data.size()));  // two pages go out, and fail
        EXPECT_TRUE(buffer.failed());
        EXPECT_EQ(buffer.error(), EBADF);
        EXPECT_TRUE(os.bad());
        os.clear();
        EXPECT_EQ(long(os.tellp()), -1L);  // sticky: seeks fail too
        os.write("b", 1);
        os.flush();
        EXPECT_TRUE(os.bad());
    }
    ::close(fd);
}

TEST(DirectFileBuf, ASeekPastTheEndAloneDoesNotGrowTheFile)
{
    TempFile file;
    const int fd = ::open(file.path.c_str(), O_CREAT | O_TRUNC | O_WRONLY | O_CLOEXEC, 0644);
    ASSERT_GE(fd, 0);
    {
        detail::DirectFileBuf buffer(fd, file.path.c_str(), 4096);
        std::ostream os(&buffer);
        os.write("abc", 3);
        os.seekp(1000);  // nothing written there
        os.seekp(0);
        os.seekp(0, std::ios::end);
        EXPECT_EQ(long(os.tellp()), 3L);  // as std::ofstream says
        os.write("d", 1);
        os.flush();
        EXPECT_FALSE(buffer.failed());
    }
    ::close(fd);
    EXPECT_EQ(fileBytes(file.path), "abcd");
}

TEST(DirectFileBuf, WritesAfterAFailureFailToo)
{
    TempFile file;
    std::ofstream(file.path) << "x";
    const int fd = ::open(file.path.c_str(), O_RDONLY | O_CLOEXEC);
    ASSERT_GE(fd, 0);
    {
        detail::DirectFileBuf buffer(fd, nullptr, 4096);
        std::ostream os(&buffer);
        os.write("abc", 3);
        os.flush();  // the write fails here
        EXPECT_TRUE(buffer.failed());
        os.clear();
        os.write("b", 1);  // room in the buffer, but the failure is sticky
        EXPECT_TRUE(os.bad());
        EXPECT_EQ(buffer.sputn("cd", 2), 0);
        EXPECT_EQ(buffer.sputc('e'), std::char_traits<char>::eof());
    }
    ::close(fd);
}

TEST(DirectFileBuf, AFailedDirectWriteFailsTheWriteOrSeekAfterIt)
{
    TempFile file;
    const int fd = ::open(file.path.c_str(), O_CREAT | O_TRUNC | O_WRONLY | O_CLOEXEC, 0644);
    ASSERT_GE(fd, 0);
    if (!takesDirect(file.path)) {
        ::close(fd);
        GTEST_SKIP() << "/tmp takes no O_DIRECT";
    }
    // A file size limit of three pages: the direct write of the block (four pages) fails on the
    // writer thread, and the buffered write after it stays under the limit.
    rlimit saved{};
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
    const auto oldHandler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limit = saved;
    limit.rlim_cur = 3 * 4096;
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limit), 0);
    bool failed = false;
    int error = 0;
    long position = 0;
    {
        detail::DirectFileBuf buffer(fd, file.path.c_str(), 4 * 4096);
        std::ostream os(&buffer);
        const std::string data(4 * 4096, 'a');  // one block: the seek sends it
        os.write(data.data(), std::streamsize(data.size()));
        position = long(os.tellp());  // tellp waits for nothing: it still answers
        os.seekp(100);                // waits for the block in flight, which failed
        os.write("b", 1);
        os.flush();
        failed = buffer.failed();
        error = buffer.error();
    }
    ::setrlimit(RLIMIT_FSIZE, &saved);
    std::signal(SIGXFSZ, oldHandler);
    ::close(fd);
    EXPECT_EQ(position, long(4 * 4096));
    EXPECT_TRUE(failed);
    EXPECT_EQ(error, EFBIG);
}

TEST(ContentUuid, DigestsMadeWhileWritingGiveTheUuidOfReadingTheWholeFileBack)
{
    for (const uint32_t seed : {7u, 8u, 9u, 10u, 11u, 12u}) {
        // With holes, the pieces after the first are all read back; without, most are not.
        const bool holes = seed > 10;
        TempFile file;
        const int fd = ::open(file.path.c_str(), O_CREAT | O_TRUNC | O_WRONLY | O_CLOEXEC, 0644);
        ASSERT_GE(fd, 0);
        FileModel model;
        detail::PieceDigests digests;
        {
            detail::DirectFileBuf buffer(fd, file.path.c_str(), size_t(1) << 20);
            buffer.observe([&](const char* data, size_t size, off_t offset) {
                digests.written(data, size, offset);
            });
            std::ostream os(&buffer);
            writePattern(os, model, seed, size_t(9) << 20, holes);
        }
        ASSERT_EQ(::close(fd), 0);
        digests.finish(off_t(model.bytes.size()));
        // Some pieces were hashed while writing and some were rewritten later (read back).
        const size_t pieces = (model.bytes.size() - 57 + (size_t(1) << 20) - 1) >> 20;
        size_t known = 0;
        for (size_t i = 0; i < pieces; ++i) known += digests.known(i);
        if (!holes) {
            EXPECT_GT(known, 0u) << seed;
            EXPECT_LT(known, pieces) << seed;
        }
        const int rd = ::open(file.path.c_str(), O_RDONLY | O_CLOEXEC);
        ASSERT_GE(rd, 0);
        const auto* header = reinterpret_cast<const unsigned char*>(model.bytes.data());
        const off_t size = off_t(model.bytes.size());
        int error = 0;
        const std::string streamed =
            detail::contentUuid(rd, file.path, header, size, &digests, error);
        const std::string readBack =
            detail::contentUuid(rd, file.path, header, size, nullptr, error);
        ::close(rd);
        EXPECT_EQ(error, 0);
        EXPECT_EQ(streamed.size(), detail::kUuidLength);
        EXPECT_EQ(streamed, readBack) << "seed " << seed << ": " << known << " of " << pieces
                                      << " pieces hashed while writing";
        std::printf("seed %u: %zu bytes, %zu of %zu pieces hashed while writing, uuid %s\n", seed,
                    model.bytes.size(), known, pieces, streamed.c_str());
    }
}
