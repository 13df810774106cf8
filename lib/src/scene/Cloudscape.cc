// A cloudscape: many cumulus over a rectangular area, placed by a weather map (a coverage map
// file or a low-frequency noise), each the cloud recipe in its own cube, joined by a union that
// only looks at the clouds near what it evaluates, so empty sky costs one bin lookup.

#include "vdbnoise/scene/Scene.h"

#include "scene/CloudRecipe.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/noise/Fractal.h"

#include <glm/common.hpp>
#include <glm/vec2.hpp>

#include <OpenEXR/ImfArray.h>
#include <OpenEXR/ImfRgbaFile.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace vdbnoise {

namespace {

// ---- the coverage map
// ----------------------------------------------------------------------------

/// A 2D map of values in [0, 1]: row 0 is the top of the image (the largest Y).
struct CoverageMap {
    int width = 0, height = 0;
    std::vector<float> values;

    /// Bilinear value at (u, v) in [0, 1]² (u along X, v along Y, v = 1 the top row).
    double at(double u, double v) const
    {
        const double x = std::clamp(u * width - 0.5, 0.0, double(width - 1));
        const double y = std::clamp((1.0 - v) * height - 0.5, 0.0, double(height - 1));
        const int x0 = int(x), y0 = int(y);
        const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
        const double fx = x - x0, fy = y - y0;
        const auto p = [&](int i, int j) { return double(values[size_t(j) * width + i]); };
        return (1 - fy) * ((1 - fx) * p(x0, y0) + fx * p(x1, y0)) +
               fy * ((1 - fx) * p(x0, y1) + fx * p(x1, y1));
    }
};

bool endsWith(const std::string& s, const char* suffix)
{
    const size_t n = std::strlen(suffix);
    if (s.size() < n) return false;
    for (size_t i = 0; i < n; ++i)
        if (std::tolower((unsigned char)s[s.size() - n + i]) != suffix[i]) return false;
    return true;
}

CoverageMap readPng(const std::string& path)
{
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&image, path.c_str()))
        throw ValueError("coverage map '" + path + "': " + image.message);
    image.format = PNG_FORMAT_GRAY;  // 8 bits, the stored values (colour maps become grey)
    CoverageMap map;
    map.width = int(image.width);
    map.height = int(image.height);
    std::vector<png_byte> bytes(PNG_IMAGE_SIZE(image));
    if (!png_image_finish_read(&image, nullptr, bytes.data(), 0, nullptr)) {
        const std::string message = image.message;
        png_image_free(&image);
        throw ValueError("coverage map '" + path + "': " + message);
    }
    map.values.resize(bytes.size());
    for (size_t i = 0; i < bytes.size(); ++i) map.values[i] = float(bytes[i]) / 255.0f;
    return map;
}

CoverageMap readExr(const std::string& path)
{
    CoverageMap map;
    try {
        Imf::RgbaInputFile file(path.c_str());
        const Imath::Box2i window = file.dataWindow();
        map.width = window.max.x - window.min.x + 1;
        map.height = window.max.y - window.min.y + 1;
        Imf::Array2D<Imf::Rgba> pixels(map.height, map.width);
        file.setFrameBuffer(&pixels[0][0] - window.min.x - window.min.y * map.width, 1,
                            size_t(map.width));
        file.readPixels(window.min.y, window.max.y);
        map.values.resize(size_t(map.width) * map.height);
        for (int j = 0; j < map.height; ++j)
            for (int i = 0; i < map.width; ++i) {
                const float r = pixels[j][i].r;  // a Y (luminance) file reads as R = G = B = Y
                map.values[size_t(j) * map.width + i] = std::isfinite(r) ? r : 0.0f;
            }
    } catch (const std::exception& e) {
        throw ValueError("coverage map '" + path + "': " + e.what());
    }
    return map;
}

CoverageMap readCoverageMap(const std::string& path)
{
    CoverageMap map;
    if (endsWith(path, ".png"))
        map = readPng(path);
    else if (endsWith(path, ".exr"))
        map = readExr(path);
    else
        throw ValueError("coverage map '" + path + "': must be a .png or .exr file");
    if (map.width < 1 || map.height < 1) throw ValueError("coverage map '" + path + "' is empty");
    for (float& v : map.values) v = std::clamp(v, 0.0f, 1.0f);
    return map;
}

// ---- placing the clouds
// --------------------------------------------------------------------------

/// splitmix64's finaliser: a well-mixed 64-bit value of x.
uint64_t mix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

/// A value in [0, 1) for (seed, cell i, j, what).
double unitHash(uint32_t seed, int i, int j, int what)
{
    const uint64_t key = (uint64_t(seed) << 32) ^ (uint64_t(uint32_t(i)) << 16) ^
                         (uint64_t(uint32_t(j)) << 40) ^ uint64_t(what);
    return double(mix64(mix64(key) ^ uint64_t(uint32_t(j))) >> 11) * 0x1p-53;
}

/// One placed cloud: its density (domain units) and a box outside which it is exactly 0.
struct PlacedCloud {
    FieldPtr density;
    Box box;
};

bool overlaps(const Box& a, const Box& b)
{
    for (int k = 0; k < 3; ++k)
        if (a.max[k] < b.min[k] || b.max[k] < a.min[k]) return false;
    return true;
}

bool contains(const Box& b, const glm::dvec3& p)
{
    for (int k = 0; k < 3; ++k)
        if (p[k] < b.min[k] || p[k] > b.max[k]) return false;
    return true;
}

/// The union (max) of placed clouds and 0, with a 2D bin index over the ground plane: each query
/// visits only the clouds whose boxes meet it. Every cloud is 0 outside its box, so the clouds a
/// leaf's box meets give, at each voxel, the value evaluate() gives from the clouds there.
class CloudUnionField final : public Field {
public:
    CloudUnionField(std::vector<PlacedCloud> clouds, glm::dvec2 area, double binSize)
        : mClouds(std::move(clouds)), mBin(binSize)
    {
        mBinsX = std::max(1, int(std::ceil(area.x / binSize)));
        mBinsY = std::max(1, int(std::ceil(area.y / binSize)));
        mBins.resize(size_t(mBinsX) * mBinsY);
        for (size_t c = 0; c < mClouds.size(); ++c) {
            int x0, x1, y0, y1;
            binRange(mClouds[c].box, x0, x1, y0, y1);
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) mBins[size_t(y) * mBinsX + x].push_back(int(c));
        }
    }

    double evaluate(const glm::dvec3& p, double h) const override
    {
        double v = 0.0;
        for (int c : near(Box{p, p}))
            if (contains(mClouds[size_t(c)].box, p))
                v = std::max(v, mClouds[size_t(c)].density->evaluate(p, h));
        return v;
    }

    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        joinLeaf(leaf, out, [&](const Field& f, double* values) { f.evaluateLeaf(leaf, values); });
    }

    void evaluateLeafAbove(const LeafPoints& leaf, double threshold, double* out) const override
    {
        // Where the union exceeds threshold the cloud giving it is exact, and the others give
        // at most their value or at most threshold: the max is exact there.
        joinLeaf(leaf, out, [&](const Field& f, double* values) {
            f.evaluateLeafAbove(leaf, threshold, values);
        });
    }

    Interval bound(const Box& box, double h) const override
    {
        // Each cloud's bound holds over the whole box (0 where it does not reach): the max of
        // them and 0 lies in [max lo, max hi].
        Interval r{0.0, 0.0};
        for (int c : near(box)) {
            if (!overlaps(mClouds[size_t(c)].box, box)) continue;
            const Interval b = mClouds[size_t(c)].density->bound(box, h);
            r.lo = std::max(r.lo, b.lo);
            r.hi = std::max(r.hi, b.hi);
        }
        return r;
    }

    double octavesUsed(double h) const override
    {
        double n = -1.0;
        for (const PlacedCloud& c : mClouds) n = std::max(n, c.density->octavesUsed(h));
        return n;
    }

private:
    void binRange(const Box& b, int& x0, int& x1, int& y0, int& y1) const
    {
        const auto bin = [this](double x, int count) {
            return int(std::clamp(std::floor(x / mBin), 0.0, double(count - 1)));
        };
        x0 = bin(b.min.x, mBinsX), x1 = bin(b.max.x, mBinsX);
        y0 = bin(b.min.y, mBinsY), y1 = bin(b.max.y, mBinsY);
    }

    /// The clouds registered in the bins box meets, each once, in index order.
    std::vector<int> near(const Box& box) const
    {
        int x0, x1, y0, y1;
        binRange(box, x0, x1, y0, y1);
        std::vector<int> found;
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const std::vector<int>& bin = mBins[size_t(y) * mBinsX + x];
                found.insert(found.end(), bin.begin(), bin.end());
            }
        if (y1 > y0 || x1 > x0) {
            std::sort(found.begin(), found.end());
            found.erase(std::unique(found.begin(), found.end()), found.end());
        }
        return found;
    }

    template <typename Evaluate>
    void joinLeaf(const LeafPoints& leaf, double* out, Evaluate&& evaluate) const
    {
        const Box box{leaf.origin, leaf.origin + double(kLeafDim - 1) * leaf.voxelSize};
        std::fill(out, out + kLeafVoxels, 0.0);
        double values[kLeafVoxels];
        for (int c : near(box)) {
            const PlacedCloud& cloud = mClouds[size_t(c)];
            if (!overlaps(cloud.box, box)) continue;
            evaluate(*cloud.density, values);
            for (int n = 0; n < kLeafVoxels; ++n) out[n] = std::max(out[n], values[n]);
        }
    }

    std::vector<PlacedCloud> mClouds;
    double mBin;
    int mBinsX = 1, mBinsY = 1;
    std::vector<std::vector<int>> mBins;
};

/// Probability weight w in [0, 1] of a cloud at (x, y) metres without a map: a low-frequency FBm
/// of about four cloud sizes per cell, mean 0.5, so clouds gather in fields with clear sky between.
double weatherNoise(const CloudscapeParams& p, double x, double y)
{
    FractalParams f{0.5, 3, 0.0, p.cloud.fractal.seed ^ 0x5eedu, Compat::Default};
    const double k = 1.0 / (4.0 * p.cloudSize);
    const double v = fbmOctaves<double>(glm::dvec3(x * k, y * k, 0.37), 3.0, f);
    return std::clamp(0.5 + 1.2 * v, 0.0, 1.0);
}

/// The probability of a cloud at (x, y) metres. A map gives it as min(1, 2·coverage·w): at
/// coverage 0.5 the map's value itself. The weather noise w (mean 0.5) gives
/// c + 2c(1 − c)(2w − 1), clamped: mean c, from clear sky at c = 0 through clusters with clear
/// gaps to overcast at c = 1, growing with c everywhere.
double cloudProbability(const CloudscapeParams& p, const CoverageMap& map, double x, double y)
{
    const double c = p.coverage;
    if (map.width > 0) return std::min(1.0, 2.0 * c * map.at(x / p.extent.x, y / p.extent.y));
    const double w = weatherNoise(p, x, y);
    return std::clamp(c + 2.0 * c * (1.0 - c) * (2.0 * w - 1.0), 0.0, 1.0);
}

}  // namespace

FieldPtr makeCloudscapeField(const CloudscapeParams& p)
{
    const glm::dvec3 extent = p.extent;
    const double longest = std::max({extent.x, extent.y, extent.z});
    CoverageMap map;
    if (!p.coverageMap.empty()) map = readCoverageMap(p.coverageMap);
    const int nx = std::max(1, int(extent.x / p.cloudSize));
    const int ny = std::max(1, int(extent.y / p.cloudSize));
    const double cellX = extent.x / nx, cellY = extent.y / ny;
    const uint32_t seed = p.cloud.fractal.seed;

    std::vector<PlacedCloud> clouds;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            // Where in the cell, and whether the sky there holds a cloud.
            const double x = cellX * (i + 0.2 + 0.6 * unitHash(seed, i, j, 0));
            const double y = cellY * (j + 0.2 + 0.6 * unitHash(seed, i, j, 1));
            if (!(unitHash(seed, i, j, 2) < cloudProbability(p, map, x, y))) continue;

            // The cloud: the recipe at its size, with its own seed and puffs.
            CloudParams cp = p.cloud;
            cp.fractal.seed = uint32_t(mix64((uint64_t(seed) << 32) ^ uint64_t(j * nx + i)));
            const std::vector<recipe::Puff> puffs =
                recipe::randomCumulusPuffs(mix64(uint64_t(cp.fractal.seed) ^ 0xC10D5ull));
            double size =
                p.cloudSize * (kCloudscapeMinSize +
                               (kCloudscapeMaxSize - kCloudscapeMinSize) * unitHash(seed, i, j, 3));
            recipe::Cumulus local = cumulusOf(cp, size);
            const double reach = recipe::cumulusReach(local).outward + 2 * local.edge;
            // The box the cloud can reach, in its unit cube: its puffs grown by the reach.
            glm::dvec3 lo(1e300), hi(-1e300);
            for (const recipe::Puff& q : puffs) {
                lo = glm::min(lo, q.centre - glm::dvec3(q.radius + reach));
                hi = glm::max(hi, q.centre + glm::dvec3(q.radius + reach));
            }
            lo.z = recipe::kPuffBase;  // cut flat
            // Shrink a cloud that would rise above the top or spread past the area's sides.
            size = std::min({size, (extent.z - p.base) / (hi.z - lo.z), extent.x / (hi.x - lo.x),
                             extent.y / (hi.y - lo.y)});
            local = cumulusOf(cp, size);
            // Move it into the area: its base at p.base, its box inside [0, X] × [0, Y].
            glm::dvec3 origin(x - size * 0.5 * (lo.x + hi.x), y - size * 0.5 * (lo.y + hi.y),
                              p.base - size * recipe::kPuffBase);
            origin.x = std::clamp(origin.x, -size * lo.x, extent.x - size * hi.x);
            origin.y = std::clamp(origin.y, -size * lo.y, extent.y - size * hi.y);

            // In domain units (world / longest side).
            const glm::dvec3 o = origin / longest;
            const double s = size / longest;
            const recipe::ShapeDistance shape = recipe::puffShape(puffs, o, s);
            recipe::Cumulus c = recipe::placeCumulus(local, o, s);
            c.shapeDistance = shape.distance;
            c.zBase = shape.zBase;
            c.zTop = shape.zTop;
            clouds.push_back({recipe::makeCumulusField(c), Box{o + s * lo, o + s * hi}});
        }
    const double bin = std::max(cellX, cellY) / longest;
    return std::make_shared<CloudUnionField>(std::move(clouds),
                                             glm::dvec2(extent.x, extent.y) / longest, bin);
}

glm::dvec3 domainExtent(const Scene& scene)
{
    if (const CloudscapeParams* c = std::get_if<CloudscapeParams>(&scene.params)) {
        const glm::dvec3 e = c->extent;
        return e / std::max({e.x, e.y, e.z});
    }
    return glm::dvec3(1.0);
}

}  // namespace vdbnoise
