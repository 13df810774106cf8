// End-to-end tests of `vdbnoise points` and `vdbnoise sample --noise worley` against the library.

#include "TestUtil.h"

#include "vdbnoise/noise/Worley.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace vdbnoise;
using vdbnoise::test::runCli;

namespace {

// Splits CSV text into its header and rows of fields.
struct Csv {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
};

std::vector<std::string> splitFields(const std::string& line)
{
    std::vector<std::string> fields;
    std::stringstream s(line);
    for (std::string f; std::getline(s, f, ',');) fields.push_back(f);
    return fields;
}

Csv parseCsv(const std::string& text)
{
    Csv csv;
    std::stringstream in(text);
    std::string line;
    if (std::getline(in, line)) csv.header = splitFields(line);
    while (std::getline(in, line)) {
        if (!line.empty()) csv.rows.push_back(splitFields(line));
    }
    return csv;
}

int64_t toInt(const std::string& s)
{
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    EXPECT_EQ(*end, '\0') << s;
    return int64_t(v);
}

double toDouble(const std::string& s)
{
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    EXPECT_EQ(*end, '\0') << s;
    return v;
}

// Checks rows [begin, begin + n) of csv against the library's points of cube, to the bit (%.17g
// round-trips a double).
size_t expectCubeRows(const Csv& csv, size_t begin, const glm::i64vec3& cube, double density,
                      uint32_t seed)
{
    const std::vector<glm::dvec3> points = worleyFeaturePoints(cube, density, seed);
    EXPECT_LE(begin + points.size(), csv.rows.size());
    for (size_t n = 0; n < points.size() && begin + n < csv.rows.size(); ++n) {
        const std::vector<std::string>& row = csv.rows[begin + n];
        EXPECT_EQ(row.size(), 6u);
        if (row.size() != 6) continue;
        EXPECT_EQ(toInt(row[0]), cube.x);
        EXPECT_EQ(toInt(row[1]), cube.y);
        EXPECT_EQ(toInt(row[2]), cube.z);
        EXPECT_EQ(toDouble(row[3]), points[n].x);
        EXPECT_EQ(toDouble(row[4]), points[n].y);
        EXPECT_EQ(toDouble(row[5]), points[n].z);
    }
    return points.size();
}

void expectUserError(const std::string& args, const std::string& input = "")
{
    const auto r = runCli(args, input);
    EXPECT_NE(r.exitCode, 0) << args;
    EXPECT_EQ(r.err.rfind("vdbnoise: error:", 0), 0u) << args << "\nstderr: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace

TEST(TestCliWorley, PointsOfOneCell)
{
    int nonEmpty = 0;
    for (const glm::i64vec3& cube :
         {glm::i64vec3(5, -3, 7), glm::i64vec3(0, 0, 0), glm::i64vec3(-1, -2, -3),
          glm::i64vec3(3000000000, -3000000000, 42)}) {
        const std::string cell =
            std::to_string(cube.x) + "," + std::to_string(cube.y) + "," + std::to_string(cube.z);
        const auto r = runCli("points --cell=" + cell + " --density 4 --seed 9");
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const Csv csv = parseCsv(r.out);
        EXPECT_EQ(csv.header, (std::vector<std::string>{"i", "j", "k", "x", "y", "z"}));
        const size_t n = expectCubeRows(csv, 0, cube, 4.0, 9);
        EXPECT_EQ(csv.rows.size(), n) << cell;
        nonEmpty += n > 0;
    }
    EXPECT_GE(nonEmpty, 3);
}

TEST(TestCliWorley, PointsOfBlockInLoopOrder)
{
    const auto r = runCli("points --block=-1,0,2,1,2,3 --density 2 --seed 11");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Csv csv = parseCsv(r.out);
    size_t row = 0;
    for (int64_t i = -1; i <= 1; ++i) {
        for (int64_t j = 0; j <= 2; ++j) {
            for (int64_t k = 2; k <= 3; ++k) {
                row += expectCubeRows(csv, row, glm::i64vec3(i, j, k), 2.0, 11);
            }
        }
    }
    EXPECT_EQ(csv.rows.size(), row);
    EXPECT_GT(row, 20u);

    // Same seed, another process: the same bytes; another seed: other points.
    EXPECT_EQ(runCli("points --block=-1,0,2,1,2,3 --density 2 --seed 11").out, r.out);
    EXPECT_NE(runCli("points --block=-1,0,2,1,2,3 --density 2 --seed 12").out, r.out);
}

TEST(TestCliWorley, SampleMatchesLibrary)
{
    std::mt19937_64 rng(71);
    std::vector<glm::dvec3> points;
    std::string input = "x,y,z\n";
    char buf[128];
    for (int i = 0; i < 300; ++i) {
        glm::dvec3 p;
        for (int a = 0; a < 3; ++a) p[a] = (double(rng() >> 11) * 0x1.0p-53 - 0.5) * 60.0;
        if (i == 0) p = glm::dvec3(1e12 + 0.3, -3e9 + 0.7, 0.5);
        std::snprintf(buf, sizeof(buf), "%.17g,%.17g,%.17g\n", p.x, p.y, p.z);
        input += buf;
        points.push_back(p);
    }
    for (const char* metric : {"euclidean", "manhattan", "chebyshev"}) {
        for (const char* feature : {"F1", "F2", "F3", "F4", "F2-F1"}) {
            const auto r = runCli(std::string("sample --noise worley --density 0.3 --seed 5") +
                                      " --metric " + metric + " --feature " + feature,
                                  input);
            ASSERT_EQ(r.exitCode, 0) << r.err;
            const Csv csv = parseCsv(r.out);
            ASSERT_EQ(csv.header, std::vector<std::string>{"value"});
            ASSERT_EQ(csv.rows.size(), points.size());
            const WorleyParams params{0.3, parseWorleyMetric(metric), parseWorleyFeature(feature),
                                      5};
            for (size_t n = 0; n < points.size(); ++n) {
                const double expected = worley(points[n], params);
                const double got = toDouble(csv.rows[n][0]);
                EXPECT_LE(std::fabs(got - expected), 1e-15 * std::fabs(expected))
                    << metric << " " << feature << " row " << n;
            }
        }
    }
}

TEST(TestCliWorley, SeedSetsWorleySeed)
{
    const std::string input = "x,y,z\n0.5,0.5,0.5\n1.5,2.5,3.5\n";
    const auto a = runCli("sample --noise worley --seed 1", input);
    const auto b = runCli("sample --noise worley --seed 2", input);
    ASSERT_EQ(a.exitCode, 0) << a.err;
    ASSERT_EQ(b.exitCode, 0) << b.err;
    EXPECT_NE(a.out, b.out);
}

TEST(TestCliWorley, BadWorleyOptions)
{
    const std::string input = "x,y,z\n0.5,0.5,0.5\n";
    for (const char* density : {"0", "-1", "=-1", "nan", "100", "1e400", "abc"}) {
        const std::string opt = density[0] == '=' ? std::string("--density") + density
                                                  : std::string("--density ") + density;
        expectUserError("sample --noise worley " + opt, input);
        expectUserError("points --cell 0,0,0 " + opt);
    }
    expectUserError("sample --noise worley --feature F9", input);
    expectUserError("sample --noise worley --feature ''", input);
    expectUserError("sample --noise worley --metric euclid", input);
    const auto r = runCli("sample --noise worley --metric bogus", input);
    EXPECT_NE(r.err.find("euclidean, manhattan, chebyshev"), std::string::npos) << r.err;
}

TEST(TestCliWorley, BadPointsArguments)
{
    expectUserError("points");
    expectUserError("points --cell 0,0,0 --block 0,0,0,1,1,1");
    expectUserError("points --cell 1,2");
    expectUserError("points --cell 1,2,3,4");
    expectUserError("points --cell a,b,c");
    expectUserError("points --cell 1,,3");
    expectUserError("points --cell 1.5,2,3");
    expectUserError("points --cell 99999999999999999999,0,0");
    expectUserError("points --block 0,0,0,1,1");
    expectUserError("points --block 0,0,0,-1,0,0");
    expectUserError("points --block 0,5,0,0,4,0");
    expectUserError("points --block 0,0,0,100,100,100");  // 1030301 cubes
    expectUserError("points --block=-9223372036854775808,0,0,9223372036854775807,0,0");
    const auto ok = runCli("points --block 0,0,0,99,99,99 --density 0.01");  // exactly 1e6 cubes
    EXPECT_EQ(ok.exitCode, 0) << ok.err;
}
