// Shapes from files and the level-set shape mask (lib/include/vdbnoise/vdb/Shape.h).

#include "vdbnoise/vdb/Shape.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/vdb/VdbFile.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <openvdb/tools/ChangeBackground.h>
#include <openvdb/tools/FindActiveValues.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetRebuild.h>
#include <openvdb/tools/MeshToVolume.h>

#include <sys/stat.h>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace vdbnoise {

namespace {

using openvdb::BBoxd;
using openvdb::Coord;
using openvdb::CoordBBox;
using openvdb::FloatGrid;
using openvdb::FloatTree;
using openvdb::Vec3d;
using openvdb::Vec3I;
using openvdb::Vec3s;

constexpr double kPi = 3.14159265358979323846;

std::string lowerExtension(const std::string& path)
{
    const size_t slash = path.find_last_of('/');
    const size_t dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string ext = path.substr(dot);
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

/// Throws openvdb::IoError unless path is a non-empty regular file.
void checkShapeFile(const std::string& path)
{
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) {
        if (errno == ENOENT)
            OPENVDB_THROW(openvdb::IoError, "shape file '" << path << "' does not exist");
        OPENVDB_THROW(openvdb::IoError,
                      "cannot access shape file '" << path << "': " << std::strerror(errno));
    }
    if (S_ISDIR(st.st_mode)) {
        OPENVDB_THROW(openvdb::IoError, "shape file '" << path << "' is a directory");
    }
    if (!S_ISREG(st.st_mode)) {
        OPENVDB_THROW(openvdb::IoError, "shape file '" << path << "' is not a regular file");
    }
    if (st.st_size == 0) OPENVDB_THROW(openvdb::IoError, "shape file '" << path << "' is empty");
}

void validateOptions(const ShapeOptions& o)
{
    if (o.resolution < 1 || o.resolution > 16384) {
        throw ValueError("shape resolution must be in [1, 16384], got " +
                         std::to_string(o.resolution));
    }
    if (!(std::isfinite(o.bandWidth) && o.bandWidth >= 1.0 && o.bandWidth <= 1000.0)) {
        throw ValueError("shape band width must be in [1, 1000] voxels, got " +
                         std::to_string(o.bandWidth));
    }
    if (!(std::isfinite(o.interiorWidth) && o.interiorWidth >= 0.0)) {
        throw ValueError("shape interior width must be finite and >= 0, got " +
                         std::to_string(o.interiorWidth));
    }
}

/// Half-width of the band in voxels for a voxel size: the same on both sides, so the stored values
/// are the distance clamped to ±background and stay 1-Lipschitz (the mask's bound relies on it).
float bandVoxels(const ShapeOptions& o, double voxelSize)
{
    return float(std::max(o.bandWidth, std::ceil(o.interiorWidth / voxelSize)));
}

// ---------------------------------------------------------------------------------------------
// Meshes

struct Mesh {
    std::vector<Vec3s> points;
    std::vector<Vec3I> triangles;
};

void collectNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent, bool yUp,
                 Mesh& mesh)
{
    const aiMatrix4x4 m = parent * node.mTransformation;
    for (unsigned i = 0; i < node.mNumMeshes; ++i) {
        const aiMesh& am = *scene.mMeshes[node.mMeshes[i]];
        const auto base = uint32_t(mesh.points.size());
        for (unsigned v = 0; v < am.mNumVertices; ++v) {
            const aiVector3D w = m * am.mVertices[v];
            mesh.points.push_back(yUp ? Vec3s(w.x, -w.z, w.y) : Vec3s(w.x, w.y, w.z));
        }
        for (unsigned f = 0; f < am.mNumFaces; ++f) {
            const aiFace& face = am.mFaces[f];
            if (face.mNumIndices != 3) continue;  // points and lines enclose nothing
            mesh.triangles.emplace_back(base + face.mIndices[0], base + face.mIndices[1],
                                        base + face.mIndices[2]);
        }
    }
    for (unsigned c = 0; c < node.mNumChildren; ++c)
        collectNode(scene, *node.mChildren[c], m, yUp, mesh);
}

/// Edges used by an odd number of triangles once equal positions are welded (0 for a closed
/// mesh, however many parts it has or however they intersect).
size_t openEdgeCount(const Mesh& mesh)
{
    // Weld: one index per distinct position (exact), so UV seams and separate meshes that share
    // vertices do not count as holes.
    std::vector<uint32_t> order(mesh.points.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = uint32_t(i);
    const auto less = [&](uint32_t a, uint32_t b) {
        const Vec3s &p = mesh.points[a], &q = mesh.points[b];
        if (p.x() != q.x()) return p.x() < q.x();
        if (p.y() != q.y()) return p.y() < q.y();
        return p.z() < q.z();
    };
    std::sort(order.begin(), order.end(), less);
    std::vector<uint32_t> weld(mesh.points.size());
    uint32_t id = 0;
    for (size_t i = 0; i < order.size(); ++i) {
        if (i > 0 && less(order[i - 1], order[i])) ++id;
        weld[order[i]] = id;
    }
    std::vector<uint64_t> edges;
    edges.reserve(mesh.triangles.size() * 3);
    for (const Vec3I& t : mesh.triangles) {
        const uint32_t v[3] = {weld[t[0]], weld[t[1]], weld[t[2]]};
        if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) continue;  // degenerate
        for (int e = 0; e < 3; ++e) {
            const uint32_t a = std::min(v[e], v[(e + 1) % 3]), b = std::max(v[e], v[(e + 1) % 3]);
            edges.push_back(uint64_t(a) << 32 | b);
        }
    }
    std::sort(edges.begin(), edges.end());
    size_t open = 0;
    for (size_t i = 0; i < edges.size();) {
        size_t j = i;
        while (j < edges.size() && edges[j] == edges[i]) ++j;
        if ((j - i) % 2 == 1) ++open;
        i = j;
    }
    return open;
}

Mesh readMesh(const std::string& path, const ShapeOptions& options)
{
    Assimp::Importer importer;
    const std::string ext = lowerExtension(path);
    if (ext.empty() || !importer.IsExtensionSupported(ext)) {
        OPENVDB_THROW(openvdb::IoError,
                      "shape file '"
                          << path << "' has an unsupported format"
                          << (ext.empty() ? " (no extension)" : " (" + ext + ")")
                          << ": expected a mesh (.obj, .ply, .stl, .gltf, .glb) or .vdb");
    }
    const aiScene* scene =
        importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
    if (!scene || !scene->mRootNode) {
        OPENVDB_THROW(openvdb::IoError,
                      "cannot read shape file '" << path << "': " << importer.GetErrorString());
    }
    Mesh mesh;
    collectNode(*scene, *scene->mRootNode, aiMatrix4x4(), options.up == UpAxis::Y, mesh);
    if (mesh.triangles.empty()) {
        throw ValueError("shape file '" + path + "' has no faces (a mesh with triangles or " +
                         "polygons is needed)");
    }
    for (const Vec3s& p : mesh.points) {
        if (!(std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()))) {
            throw ValueError("shape file '" + path + "' has a vertex that is not finite");
        }
    }
    if (const size_t open = openEdgeCount(mesh)) {
        throw ValueError("shape mesh '" + path + "' is not closed: " + std::to_string(open) +
                         " edge(s) border a hole, so its inside is undefined (close the mesh, " +
                         "or export a volume)");
    }
    return mesh;
}

/// Voxels with a value below 0 (active or tiles), as an index box; empty when none.
CoordBBox interiorIndexBox(const FloatGrid& grid)
{
    CoordBBox box;
    for (auto it = grid.tree().cbeginValueAll(); it; ++it) {
        if (*it < 0.0f) box.expand(it.getBoundingBox());
    }
    return box;
}

BBoxd indexBoxToWorld(const FloatGrid& grid, const CoordBBox& box)
{
    if (box.empty()) return BBoxd();
    // Voxel extents: centres ± half a voxel.
    const BBoxd ib(box.min().asVec3d() - 0.5, box.max().asVec3d() + 0.5);
    return grid.transform().indexToWorld(ib);
}

Shape meshShape(const std::string& path, const ShapeOptions& options)
{
    const Mesh mesh = readMesh(path, options);
    BBoxd box;
    for (const Vec3s& p : mesh.points) box.expand(Vec3d(p));
    const double longest = box.extents()[box.maxExtent()];
    if (!(longest > 0.0) || !std::isfinite(longest)) {
        throw ValueError("shape mesh '" + path + "' has no extent (every vertex at one point)");
    }
    const double voxelSize = longest / options.resolution;
    const auto xform = openvdb::math::Transform::createLinearTransform(voxelSize);
    FloatGrid::Ptr grid = openvdb::tools::meshToSignedDistanceField<FloatGrid>(
        *xform, mesh.points, mesh.triangles, std::vector<openvdb::Vec4I>(),
        bandVoxels(options, voxelSize), bandVoxels(options, voxelSize));
    const CoordBBox inside = interiorIndexBox(*grid);
    float deepest = 0.0f;
    for (auto it = grid->tree().cbeginValueAll(); it; ++it) deepest = std::min(deepest, *it);
    if (inside.empty() || !(deepest < -0.5f * float(voxelSize))) {
        // Nothing at least half a voxel inside: a sheet, not a solid.
        throw ValueError("shape mesh '" + path + "' encloses no volume at resolution " +
                         std::to_string(options.resolution) +
                         " (flat, inside out, or thinner than a voxel)");
    }
    // Inside/outside must stay within the mesh: a sign that leaked past it means the mesh could
    // not be told apart (the hole check above normally catches this first).
    BBoxd allowed = box;
    allowed.expand(2.0 * voxelSize);
    const BBoxd insideWorld = indexBoxToWorld(*grid, inside);
    if (!allowed.isInside(insideWorld)) {
        throw ValueError("shape mesh '" + path + "': inside and outside cannot be told apart");
    }
    grid->setName("shape");
    Shape shape;
    shape.levelSet = grid;
    shape.worldBox = box;
    shape.description = "mesh '" + path + "': " + std::to_string(mesh.triangles.size()) +
                        " triangles, " + std::to_string(mesh.points.size()) + " vertices";
    return shape;
}

// ---------------------------------------------------------------------------------------------
// .vdb files

std::string gridList(const openvdb::GridPtrVec& grids)
{
    std::string s;
    for (const auto& g : grids) {
        if (!s.empty()) s += ", ";
        s += "'" + g->getName() + "' (" + g->valueType() + ", " +
             openvdb::GridBase::gridClassToString(g->getGridClass()) + ")";
    }
    return s.empty() ? "none" : s;
}

FloatGrid::Ptr pickGrid(const std::string& path, const openvdb::GridPtrVec& grids,
                        const std::string& name)
{
    if (!name.empty()) {
        for (const auto& g : grids) {
            if (g->getName() != name) continue;
            if (auto f = openvdb::gridPtrCast<FloatGrid>(g)) return f;
            throw ValueError("grid '" + name + "' of '" + path + "' is a " + g->valueType() +
                             " grid, not a float level set or fog volume");
        }
        throw ValueError("'" + path + "' has no grid named '" + name +
                         "' (grids: " + gridList(grids) + ")");
    }
    for (const auto& g : grids)
        if (g->getGridClass() == openvdb::GRID_LEVEL_SET)
            if (auto f = openvdb::gridPtrCast<FloatGrid>(g)) return f;
    for (const auto& g : grids)
        if (g->getName() == "density")
            if (auto f = openvdb::gridPtrCast<FloatGrid>(g)) return f;
    for (const auto& g : grids)
        if (g->getGridClass() == openvdb::GRID_FOG_VOLUME)
            if (auto f = openvdb::gridPtrCast<FloatGrid>(g)) return f;
    throw ValueError("'" + path + "' has no level set or fog volume (grids: " + gridList(grids) +
                     ")");
}

Shape vdbShape(const std::string& path, const ShapeOptions& options)
{
    const openvdb::GridPtrVecPtr grids = readVdb(path);
    const FloatGrid::Ptr source = pickGrid(path, *grids, options.gridName);
    const std::string name = source->getName();
    if (!source->transform().isLinear() || !source->hasUniformVoxels()) {
        throw ValueError("grid '" + name + "' of '" + path + "' must have cubic voxels");
    }
    FloatGrid::Ptr grid;
    std::string kind;
    if (source->getGridClass() == openvdb::GRID_LEVEL_SET) {
        kind = "level set";
        grid = source->deepCopy();
        const float bg = grid->background();
        if (!(bg > 0.0f) || !std::isfinite(bg)) {
            throw ValueError("level set '" + name + "' of '" + path +
                             "' has a background that is not a positive distance");
        }
        // Inactive values become exactly ±background by their sign (the mask's bound relies on it).
        openvdb::tools::changeLevelSetBackground(grid->tree(), bg);
    } else {
        // A fog volume: the surface where the density is half its largest value, at the
        // resolution asked for along the longest side of the active voxels.
        kind = "fog volume";
        float lo = 0, hi = 0;
        bool any = false;
        for (auto it = source->cbeginValueOn(); it; ++it) {
            const float v = *it;
            if (!std::isfinite(v)) continue;
            hi = any ? std::max(hi, v) : v;
            lo = any ? std::min(lo, v) : v;
            any = true;
        }
        if (!any || !(hi > 0.0f) || !(hi > lo)) {
            throw ValueError("fog volume '" + name + "' of '" + path +
                             "' has no positive density to take a shape from");
        }
        const BBoxd world = indexBoxToWorld(*source, source->evalActiveVoxelBoundingBox());
        const double voxelSize = world.extents()[world.maxExtent()] / options.resolution;
        const auto xform = openvdb::math::Transform::createLinearTransform(voxelSize);
        const float band = bandVoxels(options, voxelSize);
        grid = openvdb::tools::levelSetRebuild(*source, 0.5f * hi, band, band, xform.get());
    }
    if (options.up == UpAxis::Y) grid->transform().postRotate(0.5 * kPi, openvdb::math::X_AXIS);
    const CoordBBox inside = interiorIndexBox(*grid);
    if (inside.empty()) {
        throw ValueError(kind + " '" + name + "' of '" + path + "' has nothing inside its surface");
    }
    grid->setName("shape");
    grid->setGridClass(openvdb::GRID_LEVEL_SET);
    Shape shape;
    shape.levelSet = grid;
    shape.worldBox = indexBoxToWorld(*grid, inside);
    shape.description = kind + " '" + name + "' of '" + path + "'";
    return shape;
}

// ---------------------------------------------------------------------------------------------
// The mask

using SdfAccessor = openvdb::tree::ValueAccessor<const FloatTree, /*IsSafe=*/false>;

inline double ramp(double e0, double e1, double x)
{
    if (!(e1 > e0)) return x < e0 ? 0.0 : 1.0;
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3 - 2 * t);
}

class LevelSetShapeField final : public Field {
public:
    LevelSetShapeField(FloatGrid::ConstPtr grid, double edge)
        : mGrid(std::move(grid)), mEdge(edge), mFinder(mGrid->tree())
    {
        mVoxel = mGrid->voxelSize()[0];
    }

    double evaluate(const glm::dvec3& p, double) const override
    {
        SdfAccessor acc(mGrid->tree());
        return profile(sdf(acc, p));
    }

    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        SdfAccessor acc(mGrid->tree());
        for (int n = 0; n < kLeafVoxels; ++n) out[n] = profile(sdf(acc, leaf.point(n)));
    }

    Interval bound(const Box& box, double) const override
    {
        const openvdb::math::Transform& xf = mGrid->transform();
        // The index box of the voxels trilinear sampling anywhere in box reads.
        Vec3d lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
        for (int c = 0; c < 8; ++c) {
            const Vec3d w(c & 1 ? box.max.x : box.min.x, c & 2 ? box.max.y : box.min.y,
                          c & 4 ? box.max.z : box.min.z);
            const Vec3d i = xf.worldToIndex(w);
            lo = openvdb::math::minComponent(lo, i);
            hi = openvdb::math::maxComponent(hi, i);
        }
        constexpr double kLimit = 1e9;  // far beyond any grid: stay within Coord's range
        if (!(lo.x() > -kLimit && lo.y() > -kLimit && lo.z() > -kLimit && hi.x() < kLimit &&
              hi.y() < kLimit && hi.z() < kLimit)) {
            return {0.0, 1.0};
        }
        const CoordBBox support(Coord::floor(lo), Coord::floor(hi).offsetBy(1));
        const glm::dvec3 centre = 0.5 * (box.min + box.max);
        SdfAccessor acc(mGrid->tree());
        if (!mFinder.anyActiveValues(support)) {
            // No band voxel: the box is on one side of the surface, every value read ±background.
            const float v =
                acc.getValue(Coord::floor(xf.worldToIndex(Vec3d(centre.x, centre.y, centre.z))));
            const double f = profile(v);
            return {f, f};
        }
        // |∂sdf/∂x_a| ≤ 1 per axis for a distance sampled trilinearly, so the values differ from
        // the centre's by at most the half-extents summed (+ one voxel for the band's rounding).
        const glm::dvec3 h = 0.5 * (box.max - box.min);
        const double r = h.x + h.y + h.z + mVoxel;
        const double s = sdf(acc, centre);
        return {profile(s + r), profile(s - r)};
    }

private:
    double sdf(SdfAccessor& acc, const glm::dvec3& p) const
    {
        if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) {
            return std::numeric_limits<double>::infinity();
        }
        const Vec3d i = mGrid->transform().worldToIndex(Vec3d(p.x, p.y, p.z));
        if (!(std::fabs(i.x()) < 1e9 && std::fabs(i.y()) < 1e9 && std::fabs(i.z()) < 1e9)) {
            return std::numeric_limits<double>::infinity();
        }
        return double(openvdb::tools::BoxSampler::sample(acc, i));
    }

    /// 1 − smoothstep(−edge, 0, s): 1 deep inside, 0 at and outside the surface.
    double profile(double s) const { return 1.0 - ramp(-mEdge, 0.0, s); }

    FloatGrid::ConstPtr mGrid;
    double mEdge;
    double mVoxel = 1.0;
    openvdb::tools::FindActiveValues<FloatTree> mFinder;
};

}  // namespace

Shape loadShape(const std::string& path, const ShapeOptions& options)
{
    validateOptions(options);
    checkShapeFile(path);
    if (lowerExtension(path) == ".vdb") return vdbShape(path, options);
    return meshShape(path, options);
}

openvdb::FloatGrid::Ptr loadShapeLevelSet(const std::string& path, const ShapeOptions& options)
{
    return loadShape(path, options).levelSet;
}

openvdb::BBoxd shapeWorldBox(const openvdb::FloatGrid& levelSet)
{
    return indexBoxToWorld(levelSet, interiorIndexBox(levelSet));
}

FieldPtr levelSetShapeField(openvdb::FloatGrid::ConstPtr levelSet, double edge)
{
    if (!levelSet) throw ValueError("levelSetShapeField: no level set");
    if (!(std::isfinite(edge) && edge >= 0.0)) {
        throw ValueError("shape edge must be finite and >= 0, got " + std::to_string(edge));
    }
    if (!levelSet->transform().isLinear() || !levelSet->hasUniformVoxels()) {
        throw ValueError("shape level set must have cubic voxels");
    }
    const double voxel = levelSet->voxelSize()[0];
    const double bg = double(levelSet->background());
    if (!(bg > 0.0) || !std::isfinite(bg)) {
        throw ValueError("shape level set must have a positive background distance");
    }
    const double depth = edge + 4.0 * voxel;
    if (bg < depth) {
        // Too shallow for the edge: rebuild with a band of edge + 4 voxels on both sides, so a
        // point reading an inactive interior voxel is deeper than edge and the mask is 1 there.
        const float band = float(std::ceil(depth / voxel));
        FloatGrid::Ptr deeper = openvdb::tools::levelSetRebuild(*levelSet, 0.0f, band, band);
        deeper->setName(levelSet->getName());
        return std::make_shared<LevelSetShapeField>(deeper, edge);
    }
    return std::make_shared<LevelSetShapeField>(std::move(levelSet), edge);
}

}  // namespace vdbnoise
