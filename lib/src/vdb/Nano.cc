// The one file that includes NanoVDB (Debian's libnanovdb-dev 10.0.1, NanoVDB ABI 32.4). With
// OpenVDB 11, OpenToNanoVDB.h becomes CreateNanoGrid.h (nanovdb::createNanoGrid) and the tools
// move to nanovdb/tools/: only this file changes.

#include "vdbnoise/vdb/Nano.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/vdb/Io.h"

#include "noise/NameTable.h"
#include "vdb/DirectFile.h"
#include "vdb/TempFile.h"

#define NANOVDB_USE_TBB
#include <nanovdb/util/GridChecksum.h>
#include <nanovdb/util/IO.h>
#include <nanovdb/util/NanoToOpenVDB.h>
#include <nanovdb/util/OpenToNanoVDB.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace vdbnoise {

namespace {

using Handle = nanovdb::GridHandle<nanovdb::HostBuffer>;

// ---------------------------------------------------------------------------------- writing

Handle toNano(const openvdb::FloatGrid& grid, const NanoOptions& options)
{
    using nanovdb::ChecksumMode;
    using nanovdb::HostBuffer;
    using nanovdb::StatsMode;
    const ChecksumMode full = ChecksumMode::Full;
    switch (options.type) {
        case NanoType::Float: break;
        case NanoType::Fp16:
            return nanovdb::openToNanoVDB<HostBuffer, openvdb::FloatTree, nanovdb::Fp16>(
                grid, StatsMode::Default, full);
        case NanoType::Fp8:
            return nanovdb::openToNanoVDB<HostBuffer, openvdb::FloatTree, nanovdb::Fp8>(
                grid, StatsMode::Default, full);
        case NanoType::Fp4:
            return nanovdb::openToNanoVDB<HostBuffer, openvdb::FloatTree, nanovdb::Fp4>(
                grid, StatsMode::Default, full);
        case NanoType::FpN:
            // NanoVDB's FpN encoder indexes its last leaf unconditionally: no leaves, no FpN.
            if (grid.tree().leafCount() == 0) break;
            nanovdb::OpenToNanoVDB<float, nanovdb::FpN, nanovdb::AbsDiff> converter;
            converter.oracle() = nanovdb::AbsDiff(options.tolerance);
            return converter(grid, StatsMode::Default, full, 0);
    }
    return nanovdb::openToNanoVDB<HostBuffer, openvdb::FloatTree, float>(grid, StatsMode::Default,
                                                                         full);
}

Handle toNano(const openvdb::GridBase& base, const NanoOptions& options)
{
    if (const auto* grid = dynamic_cast<const openvdb::FloatGrid*>(&base)) {
        return toNano(*grid, options);
    }
    if (const auto* grid = dynamic_cast<const openvdb::Vec3SGrid*>(&base)) {
        return nanovdb::openToNanoVDB<nanovdb::HostBuffer, openvdb::Vec3STree, nanovdb::Vec3f>(
            *grid, nanovdb::StatsMode::Default, nanovdb::ChecksumMode::Full);
    }
    throw ValueError("grid '" + base.getName() + "' has value type " + base.valueType() +
                     "; NanoVDB output takes float and vec3s grids");
}

/// Writes the handles into tmp as one uncompressed segment and flushes it to disk; throws
/// IoError naming the cause.
void writeHandles(const std::string& tmp, const std::string& path,
                  const std::vector<Handle>& handles)
{
    detail::UniqueFd fd(::open(tmp.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC));
    if (fd.get() < 0) {
        OPENVDB_THROW(openvdb::IoError, "cannot write '" << path << "': " << std::strerror(errno));
    }
    // Past the page cache, as .vdb files are (vdb/DirectFile.h).
    int error = detail::writeFileThrough(fd.get(), tmp.c_str(), [&](std::ostream& out) {
        try {
            nanovdb::io::writeGrids<nanovdb::HostBuffer, std::vector>(out, handles,
                                                                      nanovdb::io::Codec::NONE);
        } catch (const std::ios_base::failure&) {
            throw;
        } catch (const std::runtime_error&) {
            // NanoVDB's own check of the stream after a write: a failed write, reported as one.
            throw std::ios_base::failure("NanoVDB could not write the stream");
        }
    });
    if (error == 0 && ::fsync(fd.get()) != 0) error = errno;
    const int closed = fd.close();
    if (error == 0) error = closed;
    if (error != 0) {
        OPENVDB_THROW(openvdb::IoError, "cannot write '" << path << "': " << std::strerror(error));
    }
}

// ---------------------------------------------------------------------------------- reading

constexpr uint64_t kHeaderBytes = sizeof(nanovdb::io::Header);
constexpr uint64_t kMetaBytes = sizeof(nanovdb::io::MetaData);
/// Longest grid name we accept in a file header (NanoVDB keeps 255 characters in the grid).
constexpr uint32_t kMaxNameBytes = 4096;

/// A file read piece by piece with every read checked against the file's size.
class Reader {
public:
    Reader(const std::string& path, std::ifstream& in, uint64_t size)
        : mPath(path), mIn(in), mSize(size)
    {}

    uint64_t left() const { return mSize - mPos; }
    uint64_t position() const { return mPos; }

    void read(void* data, uint64_t bytes, const char* what)
    {
        if (bytes > left()) fail(std::string("the file ends inside ") + what + " (truncated)");
        mIn.read(static_cast<char*>(data), std::streamsize(bytes));
        if (!mIn) fail(std::string("cannot read ") + what);
        mPos += bytes;
    }

    [[noreturn]] void fail(const std::string& why) const
    {
        OPENVDB_THROW(openvdb::IoError, "'" << mPath << "' is not a valid NanoVDB file: " << why);
    }

private:
    const std::string& mPath;
    std::ifstream& mIn;
    uint64_t mSize;
    uint64_t mPos = 0;
};

/// Bounds of one grid buffer: whether [offset, offset + bytes) lies in [lo, size) with offset
/// 32-byte aligned, as NanoVDB's nodes are.
struct Bounds {
    int64_t size;
    bool holds(int64_t offset, uint64_t bytes, int64_t lo) const
    {
        return offset >= lo && offset % NANOVDB_DATA_ALIGNMENT == 0 && bytes <= uint64_t(size) &&
               offset <= size - int64_t(bytes);
    }
};

template <typename NodeT>
uint64_t nodeBytes(const uint8_t* base, int64_t offset, const Bounds& b, int64_t lo)
{
    // Fixed-size nodes, and FpN leaves whose size is in their header (checked to lie inside).
    if (!b.holds(offset, sizeof(NodeT), lo)) return 0;
    return reinterpret_cast<const NodeT*>(base + offset)->data()->memUsage();
}

/// Checks that every node of the grid in the buffer lies inside it and that the node counts
/// and first-node offsets that NanoVDB's checksum and node manager use are consistent, before
/// any NanoVDB code follows a pointer. Returns an error message, empty when consistent.
template <typename BuildT>
std::string checkStructure(const uint8_t* base, uint64_t size)
{
    using GridT = nanovdb::NanoGrid<BuildT>;
    using TreeT = typename GridT::TreeType;
    using RootT = typename TreeT::RootType;
    using UpperT = typename RootT::ChildNodeType;
    using LowerT = typename UpperT::ChildNodeType;
    using LeafT = typename LowerT::ChildNodeType;
    const Bounds b{int64_t(size)};
    const int64_t treeAt = int64_t(sizeof(nanovdb::GridData));
    if (!b.holds(treeAt, sizeof(nanovdb::TreeData<3>), treeAt)) return "the tree is cut off";
    const auto* tree = reinterpret_cast<const nanovdb::TreeData<3>*>(base + treeAt);
    const int64_t treeEnd = treeAt + int64_t(sizeof(nanovdb::TreeData<3>));
    if (tree->mNodeOffset[3] > uint64_t(b.size)) return "the root offset is out of range";
    const int64_t rootAt = treeAt + int64_t(tree->mNodeOffset[3]);
    if (!b.holds(rootAt, sizeof(RootT), treeEnd)) return "the root offset is out of range";
    const auto* root = reinterpret_cast<const RootT*>(base + rootAt);
    const uint64_t rootBytes =
        sizeof(RootT) + uint64_t(root->tileCount()) * sizeof(typename RootT::Tile);
    if (!b.holds(rootAt, rootBytes, rootAt)) return "the root's tile table is cut off";
    const int64_t nodesLo = rootAt + int64_t(rootBytes);

    uint64_t counts[3] = {0, 0, 0};
    const auto* rootData = root->data();
    for (uint32_t i = 0; i < root->tileCount(); ++i) {
        const auto* tile = rootData->tile(i);
        if (!tile->isChild()) continue;
        if (tile->child > b.size || tile->child < -b.size)
            return "a root child offset is out of range";
        const int64_t upperAt = rootAt + tile->child;
        if (nodeBytes<UpperT>(base, upperAt, b, nodesLo) == 0) return "an upper node lies outside";
        ++counts[2];
        const auto* upper = reinterpret_cast<const UpperT*>(base + upperAt);
        for (auto it = upper->childMask().beginOn(); it; ++it) {
            const int64_t rel = upper->data()->mTable[*it].child;
            if (rel > b.size || rel < -b.size) return "an upper child offset is out of range";
            const int64_t lowerAt = upperAt + rel;
            if (nodeBytes<LowerT>(base, lowerAt, b, nodesLo) == 0)
                return "a lower node lies outside";
            ++counts[1];
            const auto* lower = reinterpret_cast<const LowerT*>(base + lowerAt);
            for (auto jt = lower->childMask().beginOn(); jt; ++jt) {
                const int64_t relLeaf = lower->data()->mTable[*jt].child;
                if (relLeaf > b.size || relLeaf < -b.size)
                    return "a lower child offset is out of range";
                const int64_t leafAt = lowerAt + relLeaf;
                const uint64_t leafBytes = nodeBytes<LeafT>(base, leafAt, b, nodesLo);
                if (leafBytes == 0 || !b.holds(leafAt, leafBytes, nodesLo))
                    return "a leaf lies outside";
                ++counts[0];
            }
        }
    }
    for (int level = 0; level < 3; ++level) {
        if (counts[level] != tree->mNodeCount[level])
            return "the node counts do not match the tree";
    }
    // The node manager walks fixed-size nodes linearly from the first node of each level.
    const uint64_t fixedBytes[3] = {LeafT::FIXED_SIZE ? sizeof(LeafT) : 0, sizeof(LowerT),
                                    sizeof(UpperT)};
    for (int level = 0; level < 3; ++level) {
        if (counts[level] == 0) continue;
        if (tree->mNodeOffset[level] > uint64_t(b.size))
            return "a first-node offset is out of range";
        const int64_t firstAt = treeAt + int64_t(tree->mNodeOffset[level]);
        const uint64_t span = fixedBytes[level] ? counts[level] * fixedBytes[level] : 1;
        if (!b.holds(firstAt, span, nodesLo)) return "a node array lies outside";
    }
    return "";
}

/// The grid's value encoding, or nullptr for types this reader does not take.
const char* valueTypeName(nanovdb::GridType type)
{
    switch (type) {
        case nanovdb::GridType::Float: return "float";
        case nanovdb::GridType::Fp16: return "fp16";
        case nanovdb::GridType::Fp8: return "fp8";
        case nanovdb::GridType::Fp4: return "fp4";
        case nanovdb::GridType::FpN: return "fpn";
        case nanovdb::GridType::Vec3f: return "vec3f";
        default: return nullptr;
    }
}

/// Calls f(grid) with the typed grid of a handle whose type valueTypeName accepts (not through
/// GridHandle::grid, which walks the buffer by the grid's own index and count fields).
template <typename F>
auto visitGrid(const Handle& handle, F&& f)
{
    const uint8_t* data = handle.data();
    switch (reinterpret_cast<const nanovdb::GridData*>(data)->mGridType) {
        case nanovdb::GridType::Fp16:
            return f(*reinterpret_cast<const nanovdb::NanoGrid<nanovdb::Fp16>*>(data));
        case nanovdb::GridType::Fp8:
            return f(*reinterpret_cast<const nanovdb::NanoGrid<nanovdb::Fp8>*>(data));
        case nanovdb::GridType::Fp4:
            return f(*reinterpret_cast<const nanovdb::NanoGrid<nanovdb::Fp4>*>(data));
        case nanovdb::GridType::FpN:
            return f(*reinterpret_cast<const nanovdb::NanoGrid<nanovdb::FpN>*>(data));
        case nanovdb::GridType::Vec3f:
            return f(*reinterpret_cast<const nanovdb::NanoGrid<nanovdb::Vec3f>*>(data));
        default: return f(*reinterpret_cast<const nanovdb::NanoGrid<float>*>(data));
    }
}

/// The checks of one grid buffer against its file header; an error message, empty when valid.
template <typename BuildT>
std::string checkGrid(const nanovdb::NanoGrid<BuildT>& grid, uint64_t size,
                      const nanovdb::io::GridMetaData& meta, const nanovdb::Version& version)
{
    const auto* base = reinterpret_cast<const uint8_t*>(&grid);
    const std::string structure = checkStructure<BuildT>(base, size);
    if (!structure.empty()) return structure;
    // The checksum the writer stored, in its mode: full (vdbnoise's files; the header and every
    // node), partial (nanovdb_convert's default; the header and root), or none. The structure is
    // checked above whatever the mode, so a file without a full checksum cannot crash a reader;
    // only damage to its values could pass unseen.
    const nanovdb::ChecksumMode mode = nanovdb::GridChecksum(grid.checksum()).mode();
    if (!nanovdb::validateChecksum(grid, mode)) {
        return "the checksum of grid '" + meta.gridName + "' does not match its data";
    }
    if (!(reinterpret_cast<const nanovdb::GridData*>(base)->mVersion == version)) {
        return "the file and grid versions differ";
    }
    // Every byte of the file header as the writer makes it from this grid.
    nanovdb::io::GridMetaData expected(size, nanovdb::io::Codec::NONE, grid);
    expected.fileSize = size;
    expected.version = version;
    if (std::memcmp(static_cast<const nanovdb::io::MetaData*>(&expected),
                    static_cast<const nanovdb::io::MetaData*>(&meta), kMetaBytes) != 0 ||
        expected.gridName != meta.gridName) {
        return "the file header of grid '" + meta.gridName + "' does not match the grid";
    }
    return "";
}

/// The size of path, a regular non-empty file; IoError naming the problem otherwise.
uint64_t regularFileSize(const std::string& path)
{
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) {
        if (errno == ENOENT) OPENVDB_THROW(openvdb::IoError, "'" << path << "' does not exist");
        OPENVDB_THROW(openvdb::IoError, "cannot access '" << path << "': " << std::strerror(errno));
    }
    if (S_ISDIR(st.st_mode)) OPENVDB_THROW(openvdb::IoError, "'" << path << "' is a directory");
    if (!S_ISREG(st.st_mode))
        OPENVDB_THROW(openvdb::IoError, "'" << path << "' is not a regular file");
    if (st.st_size == 0) OPENVDB_THROW(openvdb::IoError, "'" << path << "' is empty");
    return uint64_t(st.st_size);
}

/// Reads and validates every grid of a .nvdb file.
/// Refuses a segment header that is not NanoVDB's (the first: not a NanoVDB file), of another
/// major version, or compressed.
void checkSegmentHeader(const nanovdb::io::Header& header, Reader& reader, bool first,
                        const std::string& path)
{
    if (header.magic != NANOVDB_MAGIC_NUMBER) {
        if (first) {
            OPENVDB_THROW(openvdb::IoError,
                          "'" << path << "' is not a NanoVDB file (no NanoVDB magic number)");
        }
        reader.fail("a segment header is corrupt");
    }
    if (header.version.getMajor() != NANOVDB_MAJOR_VERSION_NUMBER) {
        reader.fail("NanoVDB version " + std::to_string(header.version.getMajor()) + "." +
                    std::to_string(header.version.getMinor()) + " (this build reads " +
                    std::to_string(NANOVDB_MAJOR_VERSION_NUMBER) + ".x)");
    }
    if (header.codec != nanovdb::io::Codec::NONE) {
        if (header.codec == nanovdb::io::Codec::ZIP || header.codec == nanovdb::io::Codec::BLOSC) {
            reader.fail(std::string("compressed with ") +
                        (header.codec == nanovdb::io::Codec::ZIP ? "ZIP" : "BLOSC") +
                        ", which this build does not read");
        }
        reader.fail("a segment header is corrupt (unknown codec)");
    }
}

std::vector<Handle> readValidated(const std::string& path)
{
    const uint64_t size = regularFileSize(path);
    std::ifstream in(path, std::ios::in | std::ios::binary);
    if (!in)
        OPENVDB_THROW(openvdb::IoError, "cannot open '" << path << "': " << std::strerror(errno));
    Reader reader(path, in, size);
    std::vector<Handle> handles;
    while (reader.left() > 0) {
        nanovdb::io::Header header;
        reader.read(&header, kHeaderBytes, "a segment header");
        checkSegmentHeader(header, reader, handles.empty(), path);
        if (header.gridCount == 0) reader.fail("a segment has no grids");
        std::vector<nanovdb::io::GridMetaData> metas(header.gridCount);
        for (auto& meta : metas) {
            reader.read(static_cast<nanovdb::io::MetaData*>(&meta), kMetaBytes, "a grid header");
            if (meta.nameSize == 0 || meta.nameSize > kMaxNameBytes)
                reader.fail("a grid name is corrupt");
            std::string name(meta.nameSize, '\0');
            reader.read(name.data(), meta.nameSize, "a grid name");
            if (name.back() != '\0' || name.find('\0') != name.size() - 1) {
                reader.fail("a grid name is corrupt");
            }
            name.pop_back();
            meta.gridName = name;
        }
        for (const auto& meta : metas) {
            const uint64_t minimum = sizeof(nanovdb::GridData) + sizeof(nanovdb::TreeData<3>);
            if (meta.gridSize != meta.fileSize || meta.gridSize < minimum ||
                meta.gridSize % NANOVDB_DATA_ALIGNMENT != 0) {
                reader.fail("the size of grid '" + meta.gridName + "' is corrupt");
            }
            if (meta.gridSize > reader.left()) {
                reader.fail("the file ends inside grid '" + meta.gridName + "' (truncated)");
            }
            Handle handle(nanovdb::HostBuffer::create(meta.gridSize));
            reader.read(handle.data(), meta.gridSize, "a grid");
            const auto* data = reinterpret_cast<const nanovdb::GridData*>(handle.data());
            const char* type = valueTypeName(data->mGridType);
            if (data->mMagic != NANOVDB_MAGIC_NUMBER || data->mGridSize != meta.gridSize ||
                data->mGridIndex != 0 || data->mGridCount != 1) {
                reader.fail("grid '" + meta.gridName + "' is corrupt");
            }
            if (!type || data->mGridType != meta.gridType) {
                reader.fail("grid '" + meta.gridName +
                            "' has a value type this reader does not take");
            }
            if (data->mBlindMetadataCount != 0 ||
                (data->mFlags & uint32_t(nanovdb::GridFlags::HasLongGridName))) {
                reader.fail("grid '" + meta.gridName +
                            "' has blind data, which this reader does not take");
            }
            if (std::memchr(data->mGridName, '\0', nanovdb::GridData::MaxNameSize) == nullptr) {
                reader.fail("the name of grid '" + meta.gridName + "' is corrupt");
            }
            const std::string error = visitGrid(handle, [&](const auto& grid) {
                return checkGrid(grid, meta.gridSize, meta, header.version);
            });
            if (!error.empty()) reader.fail(error);
            handles.push_back(std::move(handle));
        }
    }
    return handles;
}

std::string className(nanovdb::GridClass c)
{
    return c < nanovdb::GridClass::End ? nanovdb::toStr(c) : "?";
}

}  // namespace

namespace {
constexpr detail::NamedValue<NanoType> kNanoTypes[] = {{NanoType::Float, "float"},
                                                       {NanoType::Fp16, "fp16"},
                                                       {NanoType::Fp8, "fp8"},
                                                       {NanoType::Fp4, "fp4"},
                                                       {NanoType::FpN, "fpn"}};
}  // namespace

NanoType parseNanoType(const std::string& name)
{
    return detail::valueNamed(kNanoTypes, name, "NanoVDB type", /*ignoreCase=*/false);
}

const char* nanoTypeName(NanoType type)
{
    return detail::nameOf(kNanoTypes, type);
}

void writeNvdb(const std::string& path, const openvdb::GridCPtrVec& grids,
               const NanoOptions& options)
{
    if (options.type == NanoType::FpN &&
        !(std::isfinite(options.tolerance) && options.tolerance > 0)) {
        throw ValueError("FpN tolerance must be finite and > 0, got " +
                         std::to_string(options.tolerance));
    }
    if (grids.empty()) throw ValueError("no grids to write to '" + path + "'");
    std::vector<Handle> handles;
    for (const auto& grid : grids) {
        if (!grid) throw ValueError("a null grid cannot be written to '" + path + "'");
        handles.push_back(toNano(*grid, options));
    }
    detail::writeAtomically(path,
                            [&](const std::string& tmp) { writeHandles(tmp, path, handles); });
}

bool isNvdbFile(const std::string& path)
{
    std::ifstream in(path, std::ios::in | std::ios::binary);
    uint64_t magic = 0;
    if (!in.read(reinterpret_cast<char*>(&magic), sizeof(magic))) return false;
    return magic == NANOVDB_MAGIC_NUMBER;
}

bool readsAsNvdb(const std::string& path)
{
    if (isNvdbFile(path)) return true;
    std::ifstream in(path, std::ios::in | std::ios::binary);
    int32_t magic = 0;
    const bool vdb = bool(in.read(reinterpret_cast<char*>(&magic), sizeof(magic))) &&
                     magic == int32_t(openvdb::OPENVDB_MAGIC);
    return !vdb && isNvdbPath(path);
}

std::vector<NanoGridInfo> readNvdbInfo(const std::string& path)
{
    std::vector<NanoGridInfo> out;
    for (const Handle& handle : readValidated(path)) {
        visitGrid(handle, [&](const auto& grid) {
            NanoGridInfo info;
            info.name = grid.gridName();
            info.valueType = valueTypeName(grid.gridType());
            info.gridClass = className(grid.gridClass());
            const auto v = grid.voxelSize();
            info.voxelSize = openvdb::Vec3d(v[0], v[1], v[2]);
            info.activeVoxelCount = grid.activeVoxelCount();
            info.leafCount = grid.tree().nodeCount(0);
            const auto& ib = grid.indexBBox();
            info.indexBBox =
                openvdb::CoordBBox(openvdb::Coord(ib.min()[0], ib.min()[1], ib.min()[2]),
                                   openvdb::Coord(ib.max()[0], ib.max()[1], ib.max()[2]));
            const auto& wb = grid.worldBBox();
            info.worldBBox = openvdb::BBoxd(openvdb::Vec3d(wb.min()[0], wb.min()[1], wb.min()[2]),
                                            openvdb::Vec3d(wb.max()[0], wb.max()[1], wb.max()[2]));
            info.bytes = grid.gridSize();
            info.checksum = grid.checksum();
            out.push_back(info);
            return 0;
        });
    }
    return out;
}

openvdb::GridPtrVecPtr readNvdb(const std::string& path)
{
    auto grids = std::make_shared<openvdb::GridPtrVec>();
    for (const Handle& handle : readValidated(path)) {
        try {
            openvdb::GridBase::Ptr grid = visitGrid(
                handle,
                [](const auto& g) -> openvdb::GridBase::Ptr { return nanovdb::nanoToOpenVDB(g); });
            grid->insertMeta("nanovdb_type",
                             openvdb::StringMetadata(valueTypeName(handle.gridType())));
            grids->push_back(grid);
        } catch (const std::exception& e) {
            OPENVDB_THROW(openvdb::IoError,
                          "cannot convert a grid of '" << path << "': " << e.what());
        }
    }
    return grids;
}

}  // namespace vdbnoise
