#include "vdbnoise/vdb/Slice.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Nano.h"
#include "vdbnoise/vdb/VdbFile.h"
#include "vdbnoise/version.h"

#include "vdb/TempFile.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfVecAttribute.h>
#include <png.h>

#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace vdbnoise {

namespace {

/// One image plane of a grid: 1 channel (scalar) or 3 (vector), each width * height floats in
/// EXR scanline order (top row first).
struct GridPlane {
    std::string name;
    bool isVector = false;
    std::vector<std::vector<float>> channels;
};

/// The voxel of pixel (px, py) of the plane at index k along axis (see the mapping in Slice.h).
inline openvdb::Coord voxelOfPixel(SliceAxis axis, int k, int px, int py)
{
    const int u = px, v = -py;
    switch (axis) {
        case SliceAxis::X: return openvdb::Coord(k, u, v);
        case SliceAxis::Y: return openvdb::Coord(u, k, v);
        case SliceAxis::Z: break;
    }
    return openvdb::Coord(u, v, k);
}

/// The index-space axes (u, v) of the image of a slice perpendicular to axis.
inline void planeAxes(SliceAxis axis, int& u, int& v)
{
    u = axis == SliceAxis::X ? 1 : 0;
    v = axis == SliceAxis::Z ? 1 : 2;
}

inline int axisIndex(SliceAxis axis)
{
    return axis == SliceAxis::X ? 0 : axis == SliceAxis::Y ? 1 : 2;
}

/// Samples one grid of a supported type over the window.
struct SamplePlane {
    SliceAxis axis;
    int k;
    int x0, y0, width, height;
    GridPlane* plane;

    template <typename GridT>
    void operator()(const GridT& grid) const
    {
        using ValueT = typename GridT::ValueType;
        constexpr bool isVec = openvdb::VecTraits<ValueT>::IsVec;
        plane->isVector = isVec;
        plane->channels.assign(isVec ? 3 : 1, std::vector<float>(size_t(width) * height));
        auto acc = grid.getConstAccessor();
        for (int y = 0; y < height; ++y) {
            for (int x = 0; x < width; ++x) {
                const ValueT value = acc.getValue(voxelOfPixel(axis, k, x0 + x, y0 + y));
                const size_t i = size_t(y) * width + x;
                if constexpr (isVec) {
                    for (int c = 0; c < 3; ++c) plane->channels[c][i] = float(value[c]);
                } else {
                    plane->channels[0][i] = float(value);
                }
            }
        }
    }
};

using SliceableGridTypes =
    openvdb::NumericGridTypes::Append<openvdb::BoolGrid>::Append<openvdb::Vec3GridTypes>;

bool isSliceable(const openvdb::GridBase& grid)
{
    return grid.apply<SliceableGridTypes>([](const auto&) {});
}

/// Temporary files beside their targets, removed unless committed.
class TempFiles {
public:
    ~TempFiles()
    {
        for (const auto& entry : mEntries) std::remove(entry.first.c_str());
    }

    /// Creates an empty temporary file beside target and returns its name.
    std::string create(const std::string& target)
    {
        std::string name = detail::makeTemporaryBeside(target);
        mEntries.emplace_back(name, target);
        return name;
    }

    /// Renames every temporary file over its target.
    void commit()
    {
        for (const auto& entry : mEntries) {
            if (std::rename(entry.first.c_str(), entry.second.c_str()) != 0) {
                OPENVDB_THROW(openvdb::IoError, "cannot rename into '" << entry.second << "': "
                                                                       << std::strerror(errno));
            }
        }
        mEntries.clear();
    }

private:
    std::vector<std::pair<std::string, std::string>> mEntries;
};

/// Throws IoError unless path can be written as a new or replaced regular file.
void checkOutput(const std::string& path)
{
    if (path.empty()) OPENVDB_THROW(openvdb::IoError, "no output file given");
    struct stat st;
    if (path.back() == '/' || (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))) {
        OPENVDB_THROW(openvdb::IoError, "output '" << path << "' is a directory");
    }
    checkWritable(path);
}

/// Copies the grid's metadata into EXR attributes named "GRID.KEY".
void addGridAttributes(Imf::Header& header, const openvdb::GridBase& grid)
{
    const std::string prefix = grid.getName() + ".";
    for (auto it = grid.beginMeta(); it != grid.endMeta(); ++it) {
        const std::string name = prefix + it->first;
        const openvdb::Metadata& m = *it->second;
        if (const auto* s = dynamic_cast<const openvdb::StringMetadata*>(&m)) {
            header.insert(name, Imf::StringAttribute(s->value()));
        } else if (const auto* i = dynamic_cast<const openvdb::Int32Metadata*>(&m)) {
            header.insert(name, Imf::IntAttribute(i->value()));
        } else if (const auto* l = dynamic_cast<const openvdb::Int64Metadata*>(&m)) {
            // int64 values outside int range keep every digit as a string.
            if (l->value() >= std::numeric_limits<int>::min() &&
                l->value() <= std::numeric_limits<int>::max()) {
                header.insert(name, Imf::IntAttribute(int(l->value())));
            } else {
                header.insert(name, Imf::StringAttribute(std::to_string(l->value())));
            }
        } else if (const auto* b = dynamic_cast<const openvdb::BoolMetadata*>(&m)) {
            header.insert(name, Imf::IntAttribute(b->value() ? 1 : 0));
        } else if (const auto* f = dynamic_cast<const openvdb::FloatMetadata*>(&m)) {
            header.insert(name, Imf::DoubleAttribute(f->value()));
        } else if (const auto* d = dynamic_cast<const openvdb::DoubleMetadata*>(&m)) {
            header.insert(name, Imf::DoubleAttribute(d->value()));
        } else if (const auto* vi = dynamic_cast<const openvdb::Vec3IMetadata*>(&m)) {
            const openvdb::Vec3i v = vi->value();
            header.insert(name, Imf::V3iAttribute(Imath::V3i(v[0], v[1], v[2])));
        } else if (const auto* vs = dynamic_cast<const openvdb::Vec3SMetadata*>(&m)) {
            const openvdb::Vec3s v = vs->value();
            header.insert(name, Imf::V3fAttribute(Imath::V3f(v[0], v[1], v[2])));
        } else if (const auto* vd = dynamic_cast<const openvdb::Vec3DMetadata*>(&m)) {
            const openvdb::Vec3d v = vd->value();
            header.insert(name, Imf::V3dAttribute(Imath::V3d(v[0], v[1], v[2])));
        } else {
            header.insert(name, Imf::StringAttribute(m.str()));
        }
    }
    const openvdb::Vec3d h = grid.voxelSize();
    header.insert(prefix + "voxel_size", Imf::V3dAttribute(Imath::V3d(h[0], h[1], h[2])));
    header.insert(prefix + "value_type", Imf::StringAttribute(grid.valueType()));
}

/// Smallest and largest finite value over the channels of a plane.
void planeRange(const GridPlane& plane, double& low, double& high)
{
    low = std::numeric_limits<double>::infinity();
    high = -low;
    for (const auto& channel : plane.channels) {
        for (const float v : channel) {
            if (!std::isfinite(v)) continue;
            low = std::min(low, double(v));
            high = std::max(high, double(v));
        }
    }
    if (low > high) low = high = 0.0;
}

/// Writes an 8-bit grayscale or RGB PNG of a plane, levels mapped linearly from [low, high].
void writePng(const std::string& path, const GridPlane& plane, int width, int height, double low,
              double high)
{
    const int components = plane.isVector ? 3 : 1;
    std::vector<unsigned char> pixels(size_t(width) * height * components);
    const double scale = high > low ? 255.0 / (high - low) : 0.0;
    for (size_t i = 0; i < size_t(width) * height; ++i) {
        for (int c = 0; c < components; ++c) {
            const double v = plane.channels[c][i];
            const double level = std::isfinite(v) ? std::round((v - low) * scale) : 0.0;
            pixels[i * components + c] = static_cast<unsigned char>(std::clamp(level, 0.0, 255.0));
        }
    }
    png_image image;
    std::memset(&image, 0, sizeof(image));
    image.version = PNG_IMAGE_VERSION;
    image.width = png_uint_32(width);
    image.height = png_uint_32(height);
    image.format = plane.isVector ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY;
    if (!png_image_write_to_file(&image, path.c_str(), 0, pixels.data(), width * components,
                                 nullptr)) {
        const std::string message = image.message;
        png_image_free(&image);
        OPENVDB_THROW(openvdb::IoError, "cannot write PNG: " << message);
    }
}

std::string number(double v)
{
    char text[32];
    std::snprintf(text, sizeof(text), "%.6g", v);
    return text;
}

}  // namespace

SliceAxis parseSliceAxis(const std::string& name)
{
    if (name == "x") return SliceAxis::X;
    if (name == "y") return SliceAxis::Y;
    if (name == "z") return SliceAxis::Z;
    throw ValueError("unknown axis '" + name + "' (valid: x, y, z)");
}

const char* sliceAxisName(SliceAxis axis)
{
    switch (axis) {
        case SliceAxis::X: return "x";
        case SliceAxis::Y: return "y";
        case SliceAxis::Z: return "z";
    }
    return "z";
}

std::string slicePngPath(const std::string& exrPath, const std::string& grid)
{
    std::string stem = exrPath;
    const size_t slash = stem.find_last_of('/');
    const size_t dot = stem.find_last_of('.');
    if (dot != std::string::npos && (slash == std::string::npos || dot > slash) &&
        (stem.compare(dot, std::string::npos, ".exr") == 0 ||
         stem.compare(dot, std::string::npos, ".EXR") == 0)) {
        stem.erase(dot);
    }
    return stem + (grid.empty() ? "" : "." + grid) + ".png";
}

namespace {

/// Throws for contradictory options, an unwritable output or an output that is the input.
void checkSliceRequest(const std::string& vdbPath, const std::string& exrPath,
                       const SliceOptions& options)
{
    if (options.index && options.world) {
        throw ValueError("give either a voxel index or a world coordinate for the slice, not both");
    }
    if (options.world && !std::isfinite(*options.world)) {
        throw ValueError("the slice's world coordinate " + number(*options.world) +
                         " is not finite");
    }
    checkOutput(exrPath);
    struct stat in, out;
    if (::stat(vdbPath.c_str(), &in) == 0 && ::stat(exrPath.c_str(), &out) == 0 &&
        in.st_dev == out.st_dev && in.st_ino == out.st_ino) {
        OPENVDB_THROW(openvdb::IoError, "output '" << exrPath << "' is the input file");
    }
}

/// The grids to slice (options.grid, or every sliceable grid for "all"), sharing one transform.
openvdb::GridPtrVec sliceGrids(const std::string& vdbPath, const SliceOptions& options)
{
    openvdb::GridPtrVec grids;
    // A .nvdb file (Nano.h) is validated and converted whole; its grids are picked like a .vdb's.
    const bool nano = readsAsNvdb(vdbPath);
    if (nano && options.grid != "all") {
        // Its grids are float and Vec3, all sliceable.
        const openvdb::GridPtrVecPtr all = readNvdb(vdbPath);
        std::string names;
        for (const auto& grid : *all) {
            if (grid->getName() == options.grid && grids.empty()) grids.push_back(grid);
            names += (names.empty() ? "" : ", ") + grid->getName();
        }
        if (grids.empty()) {
            OPENVDB_THROW(openvdb::IoError, "'" << vdbPath << "' has no grid '" << options.grid
                                                << "' (grids: " << names << ")");
        }
    } else if (options.grid == "all") {
        const openvdb::GridPtrVecPtr all = nano ? readNvdb(vdbPath) : readVdb(vdbPath);
        for (const auto& grid : *all) {
            if (isSliceable(*grid)) grids.push_back(grid);
        }
        if (grids.empty()) {
            throw ValueError("'" + vdbPath + "' has no scalar or Vec3 grid to slice");
        }
    } else {
        const openvdb::GridBase::Ptr grid = readVdbGrid(vdbPath, options.grid);
        if (!isSliceable(*grid)) {
            throw ValueError("grid '" + options.grid + "' has value type '" + grid->valueType() +
                             "', which cannot be sliced (scalar and Vec3 grids can)");
        }
        grids.push_back(grid);
    }
    const openvdb::math::Transform& transform = grids.front()->transform();
    for (const auto& grid : grids) {
        if (!(grid->transform() == transform)) {
            throw ValueError("grids '" + grids.front()->getName() + "' and '" + grid->getName() +
                             "' have different transforms; slice them one at a time with --grid");
        }
    }
    return grids;
}

/// The index of the plane along the slice axis: options.world or options.index if given, else
/// the middle of bounds (0 if bounds is empty).
int64_t requestedIndex(const SliceOptions& options, const openvdb::math::Transform& transform,
                       const openvdb::CoordBBox& bounds, const std::string& whose)
{
    const int a = axisIndex(options.axis);
    const char* axisName = sliceAxisName(options.axis);
    if (options.world) {
        if (!transform.isLinear() ||
            !openvdb::math::isDiagonal(transform.baseMap()->getAffineMap()->getMat4().getMat3())) {
            throw ValueError(
                "a world coordinate needs an axis-aligned transform; give a voxel index");
        }
        openvdb::Vec3d p(0.0);
        p[a] = *options.world;
        const double ik = transform.worldToIndex(p)[a];
        if (!(std::fabs(ik) < 2.0e9)) {
            throw ValueError("world " + std::string(axisName) + " = " + number(*options.world) +
                             " is far outside " + whose + " " + axisName + " range");
        }
        return int64_t(std::floor(ik + 0.5));
    }
    if (options.index) return *options.index;
    if (bounds.empty()) return 0;
    return int64_t(std::floor((double(bounds.min()[a]) + double(bounds.max()[a])) / 2.0));
}

/// The plane's index along the slice axis (requestedIndex); throws if it misses non-empty bounds.
int64_t sliceIndex(const SliceOptions& options, const openvdb::math::Transform& transform,
                   const openvdb::CoordBBox& bounds, const std::string& whose)
{
    const int64_t k = requestedIndex(options, transform, bounds, whose);
    const int a = axisIndex(options.axis);
    const char* axisName = sliceAxisName(options.axis);
    if (!bounds.empty() && (k < bounds.min()[a] || k > bounds.max()[a])) {
        std::string message = "index " + std::to_string(k);
        if (options.world) {
            message = "world " + std::string(axisName) + " = " + number(*options.world) +
                      " (voxel index " + std::to_string(k) + ")";
        }
        message += " is outside " + whose + " " + std::string(axisName) + " range [" +
                   std::to_string(bounds.min()[a]) + ", " + std::to_string(bounds.max()[a]) + "]";
        openvdb::Vec3d lo(0.0), hi(0.0);
        lo[a] = bounds.min()[a] - 0.5;
        hi[a] = bounds.max()[a] + 0.5;
        const double w0 = transform.indexToWorld(lo)[a], w1 = transform.indexToWorld(hi)[a];
        message += " (world [" + number(std::min(w0, w1)) + ", " + number(std::max(w0, w1)) + "])";
        throw ValueError(message);
    }
    return k;
}

/// Sets result's plane (axis, index, world) and window in EXR pixels (px = u, py = -v) from the
/// bounds; throws if the image would be too large.
void setSliceWindow(const SliceOptions& options, int64_t k,
                    const openvdb::math::Transform& transform, const openvdb::CoordBBox& bounds,
                    SliceResult& result)
{
    int ua, va;
    planeAxes(options.axis, ua, va);
    result.axis = options.axis;
    result.index = int(k);
    {
        openvdb::Vec3d centre(0.0);
        centre[axisIndex(options.axis)] = double(k);
        result.world = transform.indexToWorld(centre)[axisIndex(options.axis)];
    }
    result.emptyGrids = bounds.empty();
    if (bounds.empty()) {
        result.window[0] = result.window[1] = result.window[2] = result.window[3] = 0;
    } else {
        result.window[0] = bounds.min()[ua];
        result.window[1] = -bounds.max()[va];
        result.window[2] = bounds.max()[ua];
        result.window[3] = -bounds.min()[va];
    }
    const int width = result.window[2] - result.window[0] + 1;
    const int height = result.window[3] - result.window[1] + 1;
    if (int64_t(width) * height > (int64_t(1) << 30)) {
        throw ValueError("the slice would be " + std::to_string(width) + " x " +
                         std::to_string(height) + " pixels, too large for an image");
    }
}

/// The EXR header of a slice (channels and attributes) and the frame buffer of its planes.
void makeExrHeader(const std::string& vdbPath, const openvdb::GridPtrVec& grids,
                   const std::vector<GridPlane>& planes, SliceResult& result, Imf::Header& header,
                   Imf::FrameBuffer& frameBuffer)
{
    const Imath::Box2i window(Imath::V2i(result.window[0], result.window[1]),
                              Imath::V2i(result.window[2], result.window[3]));
    header = Imf::Header(window, window);
    header.compression() = Imf::ZIP_COMPRESSION;
    for (const GridPlane& plane : planes) {
        for (size_t c = 0; c < plane.channels.size(); ++c) {
            const std::string name = plane.isVector ? plane.name + "." + "RGB"[c] : plane.name;
            if (header.channels().findChannel(name)) {
                throw ValueError("two grids would both write EXR channel '" + name + "'");
            }
            header.channels().insert(name, Imf::Channel(Imf::FLOAT));
            frameBuffer.insert(name,
                               Imf::Slice::Make(Imf::FLOAT, plane.channels[c].data(), window));
            result.channels.push_back(name);
        }
    }
    for (const auto& grid : grids) addGridAttributes(header, *grid);
    const openvdb::Vec3d h = grids.front()->transform().voxelSize();
    int ua, va;
    planeAxes(result.axis, ua, va);
    header.insert("vdbnoise_generator",
                  Imf::StringAttribute(std::string("vdbnoise ") + kVersionString));
    header.insert("vdbnoise_source", Imf::StringAttribute(vdbPath));
    header.insert("vdbnoise_voxel_size", Imf::V3dAttribute(Imath::V3d(h[0], h[1], h[2])));
    header.insert("vdbnoise_slice_axis", Imf::StringAttribute(sliceAxisName(result.axis)));
    header.insert("vdbnoise_slice_index", Imf::IntAttribute(result.index));
    header.insert("vdbnoise_slice_world", Imf::DoubleAttribute(result.world));
    const char* names = "xyz";
    header.insert(
        "vdbnoise_image_axes",
        Imf::StringAttribute(std::string("image x = index ") + names[ua] + ", image y = index " +
                             names[va] + " (up); pixel (px, py) is voxel " + names[ua] + " = px, " +
                             names[va] + " = -py"));
}

/// Writes the EXR (and with png the PNGs) to temporary files, then renames them into place.
void writeSliceFiles(const std::string& exrPath, const Imf::Header& header,
                     const Imf::FrameBuffer& frameBuffer, const std::vector<GridPlane>& planes,
                     bool png, SliceResult& result)
{
    const int width = result.window[2] - result.window[0] + 1;
    const int height = result.window[3] - result.window[1] + 1;
    TempFiles temps;
    const std::string exrTemp = temps.create(exrPath);
    try {
        Imf::OutputFile file(exrTemp.c_str(), header);
        file.setFrameBuffer(frameBuffer);
        file.writePixels(height);
    } catch (const std::exception& e) {
        OPENVDB_THROW(openvdb::IoError, "cannot write '" << exrPath << "': " << e.what());
    }
    if (png) {
        for (const GridPlane& plane : planes) {
            PngMapping mapping;
            mapping.grid = plane.name;
            mapping.path = slicePngPath(exrPath, planes.size() == 1 ? "" : plane.name);
            checkOutput(mapping.path);
            planeRange(plane, mapping.low, mapping.high);
            const std::string pngTemp = temps.create(mapping.path);
            writePng(pngTemp, plane, width, height, mapping.low, mapping.high);
            result.pngs.push_back(mapping);
        }
    }
    temps.commit();
}

}  // namespace

SliceResult writeSlice(const std::string& vdbPath, const std::string& exrPath,
                       const SliceOptions& options)
{
    checkSliceRequest(vdbPath, exrPath, options);
    // 1. The grids.
    const openvdb::GridPtrVec grids = sliceGrids(vdbPath, options);
    const openvdb::math::Transform& transform = grids.front()->transform();
    const std::string whose = grids.size() == 1 ? "the grid's" : "the grids'";
    // 2. Bounds: the union of the active index boxes.
    openvdb::CoordBBox bounds;
    for (const auto& grid : grids) bounds.expand(grid->evalActiveVoxelBoundingBox());
    // 3. The plane.
    const int64_t k = sliceIndex(options, transform, bounds, whose);
    // 4. The window, in EXR pixels: px = u, py = -v.
    SliceResult result;
    result.exrPath = exrPath;
    setSliceWindow(options, k, transform, bounds, result);
    const int width = result.window[2] - result.window[0] + 1;
    const int height = result.window[3] - result.window[1] + 1;
    // 5. Sample.
    std::vector<GridPlane> planes(grids.size());
    for (size_t g = 0; g < grids.size(); ++g) {
        planes[g].name = grids[g]->getName();
        grids[g]->apply<SliceableGridTypes>(SamplePlane{
            options.axis, int(k), result.window[0], result.window[1], width, height, &planes[g]});
        result.grids.push_back(planes[g].name);
    }
    // 6. The EXR header: channels and attributes.
    Imf::Header header;
    Imf::FrameBuffer frameBuffer;
    makeExrHeader(vdbPath, grids, planes, result, header, frameBuffer);
    // 7. Write everything to temporary files, then rename them into place.
    writeSliceFiles(exrPath, header, frameBuffer, planes, options.png, result);
    return result;
}

std::string describeSlice(const SliceResult& result)
{
    const int width = result.window[2] - result.window[0] + 1;
    const int height = result.window[3] - result.window[1] + 1;
    std::string line = "wrote " + result.exrPath + ": " + sliceAxisName(result.axis) +
                       " slice at index " + std::to_string(result.index) + " (world " +
                       number(result.world) + "), ";
    line += result.grids.size() == 1 ? "grid " : "grids ";
    for (size_t i = 0; i < result.grids.size(); ++i) line += (i ? ", " : "") + result.grids[i];
    line += " (channels ";
    for (size_t i = 0; i < result.channels.size(); ++i)
        line += (i ? ", " : "") + result.channels[i];
    line += "), window [" + std::to_string(result.window[0]) + ", " +
            std::to_string(result.window[1]) + "]..[" + std::to_string(result.window[2]) + ", " +
            std::to_string(result.window[3]) + "] (" + std::to_string(width) + " x " +
            std::to_string(height) + ")";
    if (result.emptyGrids) line += ", empty grid: background only";
    for (const PngMapping& png : result.pngs) {
        line += "; " + png.path + ": " + png.grid + " [" + number(png.low) + ", " +
                number(png.high) + "] -> [0, 255]";
        if (!(png.high > png.low)) line += " (constant, all 0)";
    }
    return line;
}

}  // namespace vdbnoise
