#pragma once

/// @file detail/BlockStreamBuf.h
/// @brief A stream buffer that gathers writes into large blocks for another stream buffer (not
///        API). OpenVDB writes a grid leaf by leaf (about 2 KiB each) and libstdc++'s filebuf
///        passes any write over 1 KiB straight to writev, so a 256³ grid costs ~33 000 system
///        calls; through this buffer it costs one per block.

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <functional>
#include <ios>
#include <streambuf>
#include <utility>
#include <vector>

namespace vdbnoise::detail {

/// Buffers output in blocks of `block` bytes and hands each full block to sink; seeks and sync
/// flush first, so tellp/seekp (OpenVDB patches grid offsets) see the sink's positions. A failed
/// hand-over is sticky: every later write, seek and sync fails too, and failed() says so (a
/// failure inside tellp sets no stream state, so the writer must ask). afterBlock, if set, runs
/// after each block the sink took (a file writer starts the disk's writeback there).
class BlockStreamBuf final : public std::streambuf {
public:
    explicit BlockStreamBuf(std::streambuf* sink, std::size_t block = std::size_t(4) << 20,
                            std::function<void()> afterBlock = {})
        : mSink(sink), mBuffer(block), mAfterBlock(std::move(afterBlock))
    {
        setp(mBuffer.data(), mBuffer.data() + mBuffer.size());
    }

    /// Whether any block could not be handed to the sink (then nothing after it was either).
    bool failed() const { return mFailed; }

    /// errno as the failed hand-over left it, on the thread that made it (0: none, or unknown):
    /// the writer may report the failure on another thread, whose errno says nothing of it.
    int error() const { return mError; }

protected:
    int_type overflow(int_type c) override
    {
        if (!flushBlock()) return traits_type::eof();
        if (!traits_type::eq_int_type(c, traits_type::eof())) {
            *pptr() = traits_type::to_char_type(c);
            pbump(1);
        }
        return traits_type::not_eof(c);
    }

    std::streamsize xsputn(const char* s, std::streamsize n) override
    {
        std::streamsize done = 0;
        while (done < n) {
            if (pptr() == epptr() && !flushBlock()) return done;
            const std::streamsize k = std::min<std::streamsize>(epptr() - pptr(), n - done);
            traits_type::copy(pptr(), s + done, std::size_t(k));
            pbump(int(k));
            done += k;
        }
        return done;
    }

    int sync() override { return flushBlock() && mSink->pubsync() == 0 ? 0 : -1; }

    pos_type seekoff(off_type off, std::ios_base::seekdir dir,
                     std::ios_base::openmode which) override
    {
        if (!flushBlock()) return pos_type(off_type(-1));
        return mSink->pubseekoff(off, dir, which);
    }

    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override
    {
        if (!flushBlock()) return pos_type(off_type(-1));
        return mSink->pubseekpos(pos, which);
    }

private:
    bool flushBlock()
    {
        if (mFailed) return false;
        const std::streamsize n = pptr() - pbase();
        errno = 0;
        if (n > 0 && mSink->sputn(pbase(), n) != n) {
            mFailed = true;
            mError = errno;
            return false;
        }
        setp(mBuffer.data(), mBuffer.data() + mBuffer.size());
        if (n > 0 && mAfterBlock) mAfterBlock();
        return true;
    }

    std::streambuf* mSink;
    std::vector<char> mBuffer;
    std::function<void()> mAfterBlock;
    bool mFailed = false;
    int mError = 0;
};

}  // namespace vdbnoise::detail
