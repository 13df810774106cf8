// `vdbnoise sample` end to end: pbrt's reference points in, values out, and bad input.

#include "TestUtil.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

using vdbnoise::test::CsvTable;
using vdbnoise::test::dataPath;
using vdbnoise::test::fileBytes;
using vdbnoise::test::readCsv;
using vdbnoise::test::runCli;

namespace {

std::vector<std::vector<double>> parseOutput(const std::string& out, std::string& header)
{
    std::stringstream in(out);
    std::getline(in, header);
    std::vector<std::vector<double>> rows;
    for (std::string line; std::getline(in, line);) {
        std::vector<double> row;
        std::stringstream ls(line);
        for (std::string f; std::getline(ls, f, ',');)
            row.push_back(std::strtod(f.c_str(), nullptr));
        rows.push_back(row);
    }
    return rows;
}

void expectError(const vdbnoise::test::RunResult& r, const std::string& mention)
{
    EXPECT_NE(r.exitCode, 0);
    EXPECT_LT(r.exitCode, 128) << "killed by a signal";
    EXPECT_EQ(r.err.rfind("vdbnoise: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(mention), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_TRUE(r.out.empty() || r.out.find('\n') == r.out.size() - 1 ||
                r.out.rfind("value", 0) == 0);
}

}  // namespace

TEST(CliSample, PerlinReproducesPbrtBitForBit)
{
    const auto r = runCli("sample --noise perlin", fileBytes(dataPath("noise.csv")));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::string header;
    const auto rows = parseOutput(r.out, header);
    EXPECT_EQ(header, "value");
    const CsvTable t = readCsv(dataPath("noise.csv"));
    ASSERT_EQ(rows.size(), t.rows.size());
    for (size_t i = 0; i < rows.size(); ++i) {
        EXPECT_NEAR(rows[i][0], t.at(i, "noise_double"), 1e-12) << "row " << i + 1;
    }
}

TEST(CliSample, FBmAndTurbulenceWithCompatPbrt)
{
    for (const char* name : {"fbm", "turbulence"}) {
        const std::string file = std::string(name) + ".csv";
        const CsvTable t = readCsv(dataPath(file));
        // The CLI takes one omega/octaves per run, so feed each parameter group separately.
        for (double omega : {0.5, 0.6, 0.75}) {
            for (int oct : {1, 4, 8, 12}) {
                std::string in = "x,y,z,dpdx_x,dpdx_y,dpdx_z,dpdy_x,dpdy_y,dpdy_z\n";
                std::vector<double> expected;
                char buf[512];
                for (size_t i = 0; i < t.rows.size(); ++i) {
                    if (std::fabs(t.at(i, "omega") - omega) > 1e-6 ||
                        int(t.at(i, "maxOctaves")) != oct)
                        continue;
                    const auto& row = t.rows[i];
                    std::snprintf(buf, sizeof buf,
                                  "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", row[0],
                                  row[1], row[2], row[3], row[4], row[5], row[6], row[7], row[8]);
                    in += buf;
                    expected.push_back(t.at(i, "value_double"));
                }
                if (expected.empty()) continue;
                std::snprintf(buf, sizeof buf,
                              "sample --noise %s --compat pbrt --omega %.17g --octaves %d", name,
                              omega == 0.6 ? 0.59999999999999998 : omega, oct);
                const auto r = runCli(buf, in);
                ASSERT_EQ(r.exitCode, 0) << r.err;
                std::string header;
                const auto rows = parseOutput(r.out, header);
                ASSERT_EQ(rows.size(), expected.size());
                for (size_t i = 0; i < rows.size(); ++i) {
                    EXPECT_NEAR(rows[i][0], expected[i], 1e-12) << name << " " << buf;
                }
            }
        }
    }
}

TEST(CliSample, MarbleDefaultsAndDots)
{
    const CsvTable t = readCsv(dataPath("marble.csv"));
    std::string in = "x,y,z,dpdx_x,dpdx_y,dpdx_z,dpdy_x,dpdy_y,dpdy_z\n";
    std::vector<size_t> used;
    char buf[512];
    for (size_t i = 0; i < t.rows.size(); i += 4) {  // every 4th row uses the defaults
        const auto& row = t.rows[i];
        std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                      row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[7], row[8]);
        in += buf;
        used.push_back(i);
    }
    auto r = runCli("sample --noise marble --compat pbrt", in);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::string header;
    auto rows = parseOutput(r.out, header);
    EXPECT_EQ(header, "r,g,b");
    ASSERT_EQ(rows.size(), used.size());
    for (size_t k = 0; k < used.size(); ++k) {
        EXPECT_NEAR(rows[k][0], t.at(used[k], "r"), 1e-10);
        EXPECT_NEAR(rows[k][1], t.at(used[k], "g"), 1e-10);
        EXPECT_NEAR(rows[k][2], t.at(used[k], "b"), 1e-10);
    }

    const CsvTable d = readCsv(dataPath("dots.csv"));
    r = runCli("sample --noise dots", fileBytes(dataPath("dots.csv")));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    rows = parseOutput(r.out, header);
    EXPECT_EQ(header, "inside");
    ASSERT_EQ(rows.size(), d.rows.size());
    for (size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(rows[i][0], d.at(i, "inside_double")) << i;
}

TEST(CliSample, FloatPrecisionAndEveryNoiseRuns)
{
    const std::string in = "x,y,z\n0.5,1.25,3.75\n1e9,-2e9,3.5\nnan,1,2\n";
    for (const char* noise :
         {"perlin", "fbm", "turbulence", "windy", "wrinkled", "dots", "dots3d", "marble"}) {
        for (const char* prec : {"double", "float"}) {
            const auto r =
                runCli(std::string("sample --noise ") + noise + " --precision " + prec, in);
            ASSERT_EQ(r.exitCode, 0) << noise << " " << r.err;
            std::string header;
            const auto rows = parseOutput(r.out, header);
            ASSERT_EQ(rows.size(), 3u) << noise;
            for (const auto& row : rows)
                for (double v : row) EXPECT_TRUE(std::isfinite(v)) << noise << " " << r.out;
        }
    }
}

TEST(CliSample, BadCsvNamesLineAndColumn)
{
    expectError(runCli("sample --noise perlin", "x,y\n1,2\n"), "no column 'z'");
    expectError(runCli("sample --noise perlin", "x,y,z\n1,2,3\n4,abc,6\n"), "line 3, column 'y'");
    expectError(runCli("sample --noise perlin", "x,y,z\n1,2,3\n4,5\n"), "line 3");
    expectError(runCli("sample --noise perlin", "x,y,z\n1,2,\n"), "line 2, column 'z'");
    expectError(runCli("sample --noise perlin", ""), "no CSV header");
    expectError(runCli("sample --noise fbm", "x,y,z,dpdx_x\n1,2,3,4\n"), "dpdx_y");
}

TEST(CliSample, BadOptions)
{
    const std::string in = "x,y,z\n1,2,3\n";
    expectError(runCli("sample --noise fbm --octaves -1", in), "octaves");
    expectError(runCli("sample --noise fbm --octaves 1000", in), "octaves");
    expectError(runCli("sample --noise fbm --omega 1.5", in), "omega");
    expectError(runCli("sample --noise fbm --omega nan", in), "omega");
    expectError(runCli("sample --noise nosuch", in), "nosuch");
    expectError(runCli("sample --bogus", in), "bogus");
    expectError(runCli("sample --precision half", in), "precision");
    expectError(runCli("nosuchcommand", in), "nosuchcommand");
    const auto help = runCli("sample --help");
    EXPECT_EQ(help.exitCode, 0);
    EXPECT_NE(help.out.find("--precision"), std::string::npos);
}
