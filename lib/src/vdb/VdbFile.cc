#include "vdbnoise/vdb/VdbFile.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/vdb/Io.h"

#include <openvdb/io/Stream.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

// GCC defines __SANITIZE_ADDRESS__ under -fsanitize=address; clang only answers __has_feature.
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VDBNOISE_HAS_ASAN 1
#endif
#endif
#ifndef VDBNOISE_HAS_ASAN
#define VDBNOISE_HAS_ASAN 0
#endif
#if defined(__SANITIZE_ADDRESS__) || VDBNOISE_HAS_ASAN
#include <sanitizer/common_interface_defs.h>
#endif

namespace vdbnoise {

namespace {

/// Longest piece of a foreign (OpenVDB, Blosc, system) message we pass on.
constexpr size_t kMaxForeignMessage = 200;

/// Exit codes of the validating child.
constexpr int kChildOk = 0;
constexpr int kChildCorrupt = 1;
constexpr int kChildNoSuchGrid = 2;

/// One line of printable text of at most maxChars characters: control and non-ASCII bytes become
/// '?', whitespace runs collapse to one space, and a longer message ends in "...".
std::string clipMessage(const std::string& message, size_t maxChars = kMaxForeignMessage)
{
    std::string out;
    out.reserve(std::min(message.size(), maxChars + 3));
    bool space = false;
    for (const char ch : message) {
        const unsigned char c = static_cast<unsigned char>(ch);
        if (c == ' ' || c == '\n' || c == '\r' || c == '\t') {
            space = !out.empty();
            continue;
        }
        if (space) out += ' ';
        space = false;
        out += (c < 0x20 || c >= 0x7f) ? '?' : ch;
        if (out.size() >= maxChars) {
            out += "...";
            break;
        }
    }
    return out;
}

/// Checks what can be checked without OpenVDB: the file exists, is a regular non-empty file,
/// can be opened and starts with the VDB magic number. Returns its size in bytes.
off_t checkFileBasics(const std::string& path)
{
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) {
        if (errno == ENOENT) OPENVDB_THROW(openvdb::IoError, "'" << path << "' does not exist");
        OPENVDB_THROW(openvdb::IoError, "cannot access '" << path << "': " << std::strerror(errno));
    }
    if (S_ISDIR(st.st_mode)) {
        OPENVDB_THROW(openvdb::IoError, "'" << path << "' is a directory, not a VDB file");
    }
    if (!S_ISREG(st.st_mode)) {
        OPENVDB_THROW(openvdb::IoError, "'" << path << "' is not a regular file");
    }
    if (st.st_size == 0) OPENVDB_THROW(openvdb::IoError, "'" << path << "' is empty");

    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        OPENVDB_THROW(openvdb::IoError, "cannot open '" << path << "': " << std::strerror(errno));
    }
    unsigned char head[8] = {0};
    const ssize_t got = ::read(fd, head, sizeof(head));
    ::close(fd);
    if (got < 0) {
        OPENVDB_THROW(openvdb::IoError, "cannot read '" << path << "': " << std::strerror(errno));
    }
    // The header starts with the magic number written as a little-endian int64.
    int64_t magic = 0;
    for (int i = 7; i >= 0; --i) magic = (magic << 8) | head[i];
    if (got < 8 || magic != int64_t(openvdb::OPENVDB_MAGIC)) {
        OPENVDB_THROW(openvdb::IoError,
                      "'" << path << "' is not a VDB file (no OpenVDB magic number at its start)");
    }
    return st.st_size;
}

/// Reads every value of a grid of a known type, so that any lazily decoded buffer is decoded.
struct TouchValues {
    template <typename GridT>
    void operator()(const GridT& grid) const
    {
        for (auto it = grid.cbeginValueAll(); it; ++it) {
            volatile auto value = *it;
            (void)value;
        }
    }
};

using TouchedGridTypes =
    openvdb::NumericGridTypes::Append<openvdb::Vec3GridTypes>::Append<openvdb::BoolGrid,
                                                                      openvdb::MaskGrid>;

/// "grids: a, b" for the grids read, or a note that there are none.
std::string gridNameList(const openvdb::GridPtrVec& grids)
{
    std::string names;
    for (const auto& grid : grids) names += (names.empty() ? "" : ", ") + grid->getName();
    return names.empty() ? std::string("the file has no grids") : "grids: " + names;
}

/// The grid called gridName, or null.
openvdb::GridBase::Ptr findGrid(const openvdb::GridPtrVec& grids, const std::string& gridName)
{
    for (const auto& grid : grids)
        if (grid && grid->getName() == gridName) return grid;
    return nullptr;
}

/// Reads every grid of path sequentially through io::Stream, without delayed loading, and
/// checks that the stream never ran dry (io::File quietly returns no grids for a file cut inside
/// its header, and ignores a short read of uncompressed data). The child and the parent read
/// the same way, so what the child validated is exactly what the parent does.
openvdb::GridPtrVecPtr readGridsUnchecked(const std::string& path)
{
    std::ifstream in(path, std::ios::in | std::ios::binary);
    if (!in) {
        OPENVDB_THROW(openvdb::IoError, "cannot open '" << path << "': " << std::strerror(errno));
    }
    // A read past the end throws at once: OpenVDB does not check its stream after each read, so
    // a file cut short would otherwise hand it uninitialised sizes to allocate (gigabytes, slowly).
    in.exceptions(std::ios::failbit | std::ios::badbit);
    openvdb::GridPtrVecPtr grids;
    try {
        openvdb::io::Stream stream(in, /*delayLoad=*/false);
        grids = stream.getGrids();
    } catch (const std::ios_base::failure&) {
        OPENVDB_THROW(openvdb::IoError, "the data ends early or a size field is wrong");
    }
    if (in.fail() || !grids) {
        OPENVDB_THROW(openvdb::IoError, "the data ends early or a size field is wrong");
    }
    for (const auto& grid : *grids) {
        if (!grid) OPENVDB_THROW(openvdb::IoError, "a grid could not be read");
    }
    return grids;
}

/// Virtual memory the process maps now, in bytes (0 if unknown).
[[maybe_unused]] size_t currentVirtualMemory()
{
    std::FILE* f = std::fopen("/proc/self/statm", "r");
    if (!f) return 0;
    unsigned long pages = 0;
    const int n = std::fscanf(f, "%lu", &pages);
    std::fclose(f);
    return n == 1 ? size_t(pages) * size_t(::sysconf(_SC_PAGESIZE)) : 0;
}

/// Quiets the validating child: OpenVDB's and Blosc's printing off the caller's terminal, no core
/// file on a crash, sanitizer reports into their own files.
void quietChild()
{
    // Keep OpenVDB's and Blosc's own printing off the caller's terminal.
    const int devNull = ::open("/dev/null", O_WRONLY);
    if (devNull >= 0) {
        ::dup2(devNull, STDOUT_FILENO);
        ::dup2(devNull, STDERR_FILENO);
    }
    // A crash here is expected on corrupt input: no core file.
#if defined(__SANITIZE_ADDRESS__) || VDBNOISE_HAS_ASAN
    // Under the sanitizers, reports of this child (OpenVDB failing on a corrupt file, e.g. a
    // corrupt size asking for petabytes) go to "<log_path>.vdb-reader.<pid>" when reports go to
    // files, so that .ci/sanitize.sh can tell them from reports about our own code.
    if (const char* reportPath = __sanitizer_get_report_path()) {
        std::string base = reportPath;
        const size_t dot = base.find_last_of('.');
        if (dot != std::string::npos && dot + 1 < base.size() &&
            base.find_first_not_of("0123456789", dot + 1) == std::string::npos) {
            base.erase(dot);  // the parent's ".<pid>"
        }
        if (!base.empty() && base != "stderr" && base != "stdout") {
            __sanitizer_set_report_path((base + ".vdb-reader").c_str());
        }
    }
#endif
    struct rlimit noCore = {0, 0};
    ::setrlimit(RLIMIT_CORE, &noCore);
}

/// Limits the validating child's address space to what a valid file of fileSize could need.
void limitChildMemory(off_t fileSize)
{
    // A corrupt size field must fail as bad_alloc, not exhaust the machine: allow what a valid
    // file of this size could need (in-memory grids are at most a few ten times the file size).
#if defined(__SANITIZE_ADDRESS__) || VDBNOISE_HAS_ASAN
    // AddressSanitizer reserves address space as it goes; a limit would read as corruption.
    const size_t vm = 0;
#else
    const size_t vm = currentVirtualMemory();
#endif
    if (vm > 0) {
        const double budget = double(vm) + 4.0 * (1ull << 30) + 256.0 * double(fileSize);
        if (budget < double(std::numeric_limits<rlim_t>::max() / 2)) {
            struct rlimit limit;
            if (::getrlimit(RLIMIT_AS, &limit) == 0) {
                const rlim_t wanted = rlim_t(budget);
                if (limit.rlim_cur == RLIM_INFINITY || limit.rlim_cur > wanted) {
                    limit.rlim_cur = wanted;
                    ::setrlimit(RLIMIT_AS, &limit);
                }
            }
        }
    }
}

/// Reads the file (and checks for gridName) in the validating child; returns its exit code
/// (kChildOk, kChildNoSuchGrid, kChildCorrupt) and sets message.
int readInChild(const std::string& path, const std::string& gridName, std::string& message)
{
    int code = kChildOk;
    try {
        const openvdb::GridPtrVecPtr grids = readGridsUnchecked(path);
        // Never destroy the grids in the child: freeing them can wait forever on TBB state
        // inherited from the parent (seen as a rare hang); _exit releases everything (and skips
        // LeakSanitizer, which runs at exit).
        new openvdb::GridPtrVecPtr(grids);
        if (!gridName.empty() && !findGrid(*grids, gridName)) {
            code = kChildNoSuchGrid;
            message = gridNameList(*grids);
        }
        for (const auto& grid : *grids) grid->apply<TouchedGridTypes>(TouchValues());
    } catch (const std::length_error&) {
        code = kChildCorrupt;
        message = "a size field is implausible (a length is out of range)";
    } catch (const std::bad_alloc&) {
        code = kChildCorrupt;
        message = "a size field is implausible (out of memory while reading)";
    } catch (const openvdb::Exception& e) {
        // what() is "TypeName: message"; keep only the message when there is one.
        code = kChildCorrupt;
        message = e.what();
        const size_t colon = message.find(": ");
        if (colon != std::string::npos && colon + 2 < message.size()) message.erase(0, colon + 2);
    } catch (const std::exception& e) {
        code = kChildCorrupt;
        message = e.what();
    } catch (...) {
        code = kChildCorrupt;
        message = "unknown exception while reading";
    }
    return code;
}

/// Body of the validating child: reads the file and reports through fd; never returns.
[[noreturn]] void runChild(const std::string& path, const std::string& gridName, off_t fileSize,
                           int reportFd)
{
    quietChild();
    limitChildMemory(fileSize);
    std::string message;
    const int code = readInChild(path, gridName, message);
    message = clipMessage(message);
    size_t written = 0;
    while (written < message.size()) {
        const ssize_t n = ::write(reportFd, message.data() + written, message.size() - written);
        if (n <= 0) break;
        written += size_t(n);
    }
    ::_exit(code);
}

/// Runs the validating child and turns its fate into IoError; returns normally if it succeeded.
void validateInChild(const std::string& path, const std::string& gridName, off_t fileSize)
{
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) {
        OPENVDB_THROW(openvdb::IoError,
                      "cannot check '" << path << "': pipe failed: " << std::strerror(errno));
    }
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) {
        const int err = errno;
        ::close(fds[0]);
        ::close(fds[1]);
        OPENVDB_THROW(openvdb::IoError,
                      "cannot check '" << path << "': fork failed: " << std::strerror(err));
    }
    if (pid == 0) {
        ::close(fds[0]);
        runChild(path, gridName, fileSize, fds[1]);
    }
    ::close(fds[1]);
    std::string report;
    char buffer[512];
    for (;;) {
        const ssize_t n = ::read(fds[0], buffer, sizeof(buffer));
        if (n > 0) {
            report.append(buffer, size_t(n));
        } else if (n == 0 || errno != EINTR) {
            break;
        }
    }
    ::close(fds[0]);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR) {
            OPENVDB_THROW(openvdb::IoError, "cannot check '" << path << "': waitpid failed: "
                                                             << std::strerror(errno));
        }
    }
    if (WIFSIGNALED(status)) {
        const int sig = WTERMSIG(status);
        // Ctrl-C reaches the child too (same process group): that is no verdict on the file.
        if (sig == SIGINT || sig == SIGTERM || sig == SIGHUP) throw Cancelled();
        OPENVDB_THROW(openvdb::IoError, "'" << path
                                            << "' is corrupt or truncated: reading it crashed ("
                                            << clipMessage(strsignal(sig)) << ")");
    }
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : kChildCorrupt;
    if (code == kChildOk) return;
    if (code == kChildNoSuchGrid) {
        OPENVDB_THROW(openvdb::IoError, "no grid '" << gridName << "' in '" << path << "' ("
                                                    << clipMessage(report) << ")");
    }
    OPENVDB_THROW(openvdb::IoError,
                  "'" << path << "' is corrupt or truncated: "
                      << (report.empty() ? std::string("reading it failed") : clipMessage(report)));
}

/// Reads after a successful validation; anything unexpected still becomes a one-line IoError.
openvdb::GridPtrVecPtr readValidated(const std::string& path)
{
    try {
        return readGridsUnchecked(path);
    } catch (const std::exception& e) {
        OPENVDB_THROW(openvdb::IoError, "cannot read '" << path << "': " << clipMessage(e.what()));
    }
}

// ---- statistics -----------------------------------------------------------------------------

template <typename T>
double scalarOf(const T& value)
{
    if constexpr (openvdb::VecTraits<T>::IsVec) {
        double sum = 0.0;
        for (int i = 0; i < openvdb::VecTraits<T>::Size; ++i)
            sum += double(value[i]) * double(value[i]);
        return std::sqrt(sum);
    } else {
        return double(value);
    }
}

/// Fills the value statistics of a grid of a known type.
struct CollectStats {
    GridInfo* info;

    template <typename GridT>
    void operator()(const GridT& grid) const
    {
        using ValueT = typename GridT::ValueType;
        info->isVector = openvdb::VecTraits<ValueT>::IsVec;
        double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum = 0.0;
        openvdb::Index64 count = 0;
        for (auto it = grid.cbeginValueOn(); it; ++it) {
            const double v = scalarOf(*it);
            const openvdb::Index64 n = it.getVoxelCount();
            lo = std::min(lo, v);
            hi = std::max(hi, v);
            sum += v * double(n);
            count += n;
        }
        if (count > 0) {
            info->minValue = lo;
            info->maxValue = hi;
            info->meanValue = sum / double(count);
        }
    }
};

using StatsGridTypes =
    openvdb::NumericGridTypes::Append<openvdb::Vec3GridTypes>::Append<openvdb::BoolGrid>;

template <typename MetaT>
const MetaT* metaAs(const openvdb::GridBase& grid, const char* name)
{
    const openvdb::Metadata::ConstPtr m = grid[name];
    return dynamic_cast<const MetaT*>(m.get());
}

}  // namespace

void validateVdb(const std::string& path, const std::string& gridName)
{
    const off_t size = checkFileBasics(path);
    openvdb::initialize();
    validateInChild(path, gridName, size);
}

openvdb::GridPtrVecPtr readVdb(const std::string& path)
{
    validateVdb(path);
    return readValidated(path);
}

openvdb::GridBase::Ptr readVdbGrid(const std::string& path, const std::string& gridName)
{
    if (gridName.empty())
        OPENVDB_THROW(openvdb::IoError, "no grid name given for '" << path << "'");
    validateVdb(path, gridName);
    const openvdb::GridBase::Ptr grid = findGrid(*readValidated(path), gridName);
    if (!grid) OPENVDB_THROW(openvdb::IoError, "no grid '" << gridName << "' in '" << path << "'");
    return grid;
}

GridInfo inspectGrid(const openvdb::GridBase& grid)
{
    GridInfo info;
    info.name = grid.getName();
    info.valueType = grid.valueType();
    info.gridClass = openvdb::GridBase::gridClassToString(grid.getGridClass());
    info.voxelSize = grid.voxelSize();
    info.activeVoxelCount = grid.activeVoxelCount();
    info.leafCount = grid.baseTree().leafCount();
    info.activeTileCount = grid.baseTree().activeTileCount();
    info.indexBBox = grid.evalActiveVoxelBoundingBox();
    if (!info.indexBBox.empty()) {
        // Voxel ijk covers index space [ijk - 0.5, ijk + 0.5].
        const openvdb::BBoxd extents(info.indexBBox.min().asVec3d() - 0.5,
                                     info.indexBBox.max().asVec3d() + 0.5);
        info.worldBBox = grid.transform().indexToWorld(extents);
    }
    grid.apply<StatsGridTypes>(CollectStats{&info});
    info.memoryBytes = grid.memUsage();

    if (const auto* m = metaAs<openvdb::StringMetadata>(grid, meta::kGenerator))
        info.generator = m->value();
    if (const auto* m = metaAs<openvdb::Int64Metadata>(grid, meta::kSeed)) info.seed = m->value();
    if (const auto* m = metaAs<openvdb::Int32Metadata>(grid, meta::kSeed)) info.seed = m->value();
    if (const auto* m = metaAs<openvdb::StringMetadata>(grid, meta::kParameters)) {
        info.parametersJson = m->value();
    }
    if (const auto* m = metaAs<openvdb::DoubleMetadata>(grid, meta::kOctaves))
        info.octaves = m->value();
    if (const auto* m = metaAs<openvdb::FloatMetadata>(grid, meta::kOctaves))
        info.octaves = m->value();
    if (const auto* m = metaAs<openvdb::Int32Metadata>(grid, meta::kOctaves))
        info.octaves = m->value();
    if (const auto* m = metaAs<openvdb::StringMetadata>(grid, meta::kStats))
        info.statsJson = m->value();
    const std::string prefix = "vdbnoise_";
    for (auto it = grid.beginMeta(); it != grid.endMeta(); ++it) {
        const std::string& name = it->first;
        if (name.compare(0, prefix.size(), prefix) != 0) continue;
        if (name == meta::kGenerator || name == meta::kSeed || name == meta::kParameters ||
            name == meta::kOctaves || name == meta::kStats)
            continue;
        const openvdb::Metadata& m = *it->second;
        std::variant<int64_t, double, std::string> value = m.str();
        if (const auto* d = dynamic_cast<const openvdb::DoubleMetadata*>(&m))
            value = d->value();
        else if (const auto* f = dynamic_cast<const openvdb::FloatMetadata*>(&m))
            value = double(f->value());
        else if (const auto* i = dynamic_cast<const openvdb::Int64Metadata*>(&m))
            value = int64_t(i->value());
        else if (const auto* j = dynamic_cast<const openvdb::Int32Metadata*>(&m))
            value = int64_t(j->value());
        info.otherMeta.emplace_back(name.substr(prefix.size()), value);
    }
    return info;
}

std::vector<GridInfo> inspectVdb(const std::string& path)
{
    const openvdb::GridPtrVecPtr grids = readVdb(path);
    std::vector<GridInfo> infos;
    for (const auto& grid : *grids) infos.push_back(inspectGrid(*grid));
    return infos;
}

}  // namespace vdbnoise
