#pragma once

/// @file vdb/ContentUuid.h
/// @brief The UUID a written VDB file carries: a hash of its other bytes, so that the same
///        grids give the same file, byte for byte (internal; no OpenVDB).
///
/// The hash covers the header before the UUID and the 1 MiB pieces of everything after it, each
/// piece hashed on its own (pieceDigest). PieceDigests hashes the pieces as the file is
/// written, so that finishing the file reads back only the pieces rewritten later (OpenVDB
/// patches each grid's offsets after writing it), not the whole file.

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vdbnoise::detail {

/// The header of a VDB file before its UUID: magic number (8 bytes), file format version (4),
/// library version (4 + 4) and the has-grid-offsets flag (1); then the UUID that io::Archive
/// draws at random, as 36 ASCII characters (8-4-4-4-12 hexadecimal digits).
constexpr off_t kUuidOffset = 21;
constexpr std::size_t kUuidLength = 36;

/// Whether text holds a UUID's 36 characters (8-4-4-4-12 hexadecimal digits).
bool isUuidText(const char* text);

/// The digests of a file's pieces, from the writes that made it, in order (any write: data at
/// its offset). A write after the end of what was hashed, or over it, is allowed: the pieces it
/// touches are read back at the end.
class PieceDigests {
public:
    PieceDigests();
    ~PieceDigests();
    PieceDigests(const PieceDigests&) = delete;
    PieceDigests& operator=(const PieceDigests&) = delete;

    void written(const char* data, std::size_t size, off_t offset);

    /// Ends the stream for a file of size bytes; afterwards, whether piece i's digest is known
    /// (else it must be read back), and the digest.
    void finish(off_t size);
    bool known(std::size_t piece) const;
    const unsigned char* digest(std::size_t piece) const { return mDigests.data() + 16 * piece; }

    struct Hasher;  // one piece's hash, fed in order

private:
    void markRewritten(off_t from, off_t to);
    /// The current piece's digest becomes piece's (unless a later write rewrote it).
    void completePiece(std::size_t piece);
    void grow(std::size_t pieces);

    std::vector<unsigned char> mDigests;  // 16 bytes per piece
    enum State : char { kPending, kKnown, kRewritten };
    std::vector<State> mState;  // per piece
    off_t mFrontier;            // the end of the bytes hashed in order
    bool mInOrder = true;
    std::unique_ptr<Hasher> mCurrent;  // the piece being hashed
};

/// The UUID of the file of size bytes open at fd (at path): the hash of header (its first
/// kUuidOffset bytes) and of the digests of the pieces after the UUID, those not known (known
/// may be null) read back and hashed in parallel (a fixed split: the same UUID for any thread
/// count). Sets error to errno when a read fails.
std::string contentUuid(int fd, const std::string& path, const unsigned char* header, off_t size,
                        const PieceDigests* known, int& error);

}  // namespace vdbnoise::detail
