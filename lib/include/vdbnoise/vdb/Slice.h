#pragma once

/// @file Slice.h
/// @brief Axis-aligned slices of the grids of a .vdb file written as an OpenEXR image (one FLOAT
///        channel per scalar grid, NAME.R/.G/.B per vector grid, the grid metadata as header
///        attributes), with an optional 8-bit PNG preview. OpenEXR stays out of this header.
///
/// Image axes: a slice perpendicular to z has image x = index x and image y = index y; a slice
/// perpendicular to y has image x = index x, image y = index z; a slice perpendicular to x has
/// image x = index y, image y = index z (the views of Blender's Top, Front and Right cameras).
/// Image y points up: EXR pixel (px, py) holds voxel (u, v) = (px, -py) of the plane, so the
/// data window is [umin, -vmax] .. [umax, -vmin] in pixels and the top row is the largest v.
/// The window covers the union of the selected grids' active index boxes projected onto the
/// plane, whether or not the plane itself holds active voxels; voxels outside the active set
/// read as their stored (usually background) value.
///
/// @code
/// vdbnoise::SliceOptions options;                   // grid "density", middle of its box
/// options.axis = vdbnoise::SliceAxis::Y;
/// options.png = true;                               // also noise.png
/// vdbnoise::SliceResult r = vdbnoise::writeSlice("noise.vdb", "noise.exr", options);
/// std::cout << vdbnoise::describeSlice(r) << "\n";   // r.channels == {"density"}
/// @endcode

#include <optional>
#include <string>
#include <vector>

namespace vdbnoise {

/// The axis a slice is perpendicular to.
enum class SliceAxis { X, Y, Z };

/// Parses "x", "y" or "z"; throws ValueError otherwise.
SliceAxis parseSliceAxis(const std::string& name);

/// "x", "y" or "z".
const char* sliceAxisName(SliceAxis axis);

/// What to slice and how.
struct SliceOptions {
    /// The axis the slice plane is perpendicular to.
    SliceAxis axis = SliceAxis::Z;
    /// Voxel index of the plane along the axis; unset (and no world) means the middle of the
    /// selected grids' active bounding box.
    std::optional<int> index;
    /// World coordinate of the plane along the axis (the voxel containing it is sliced); needs an
    /// axis-aligned linear transform. Mutually exclusive with index.
    std::optional<double> world;
    /// Name of the grid to slice, or "all" for every scalar and Vec3 grid of the file.
    std::string grid = "density";
    /// Also write an 8-bit preview PNG beside the EXR (OUT.png for OUT.exr).
    bool png = false;
};

/// The linear map of one grid's values to the 0..255 levels of its preview PNG.
struct PngMapping {
    /// The grid shown.
    std::string grid;
    /// The PNG file written.
    std::string path;
    /// Value mapped to level 0 (the smallest value, or component for vectors, in the window).
    double low = 0.0;
    /// Value mapped to level 255 (the largest value, or component for vectors, in the window).
    double high = 0.0;
};

/// What writeSlice wrote.
struct SliceResult {
    /// The EXR file written.
    std::string exrPath;
    /// The axis of the plane.
    SliceAxis axis = SliceAxis::Z;
    /// Voxel index of the plane along the axis.
    int index = 0;
    /// World coordinate of the centre of the sliced voxels along the axis.
    double world = 0.0;
    /// Names of the grids in the image, in channel order.
    std::vector<std::string> grids;
    /// EXR channel names, in order.
    std::vector<std::string> channels;
    /// Data window in EXR pixel coordinates: min x, min y, max x, max y (inclusive).
    int window[4] = {0, 0, 0, 0};
    /// True when no selected grid had an active voxel (a 1x1 image of the background).
    bool emptyGrids = false;
    /// The preview images written, one per grid, when SliceOptions::png is set.
    std::vector<PngMapping> pngs;
};

/// The preview path for an EXR path: OUT.exr becomes OUT.png, any other name gets ".png" added;
/// with several grids, OUT.GRID.png per grid.
std::string slicePngPath(const std::string& exrPath, const std::string& grid = "");

/// Reads vdbPath safely (readVdb), slices the selected grids and writes exrPath atomically
/// (temporary file in the same directory, then rename; nothing is left behind on error).
/// Throws openvdb::IoError for file problems and ValueError for a bad grid name, an index or
/// world coordinate outside the grids' range (the message names the range) or conflicting
/// options.
SliceResult writeSlice(const std::string& vdbPath, const std::string& exrPath,
                       const SliceOptions& options = {});

/// One line describing a result: file, plane, grids, window and any PNG value mapping.
std::string describeSlice(const SliceResult& result);

}  // namespace vdbnoise
