// The CLI on bad input (reliability issue, part 2), one ctest per case: malformed numbers, NaN and
// Inf in options, absurd sizes, unknown subcommands and options, missing files, directories given
// as files, unwritable outputs, a file size limit and a full disk, bad scene files and bad CSV,
// VDB files that are empty, not VDB, truncated, bit-flipped or without a `density` grid, bad LOD
// ranges and NanoVDB types, and .nvdb files that are empty, not NanoVDB, truncated or corrupt.
// Every case must print exactly one line "vdbnoise: error: …" naming the problem, exit with a
// non-zero code and not by a signal, and leave no file behind (not even a temporary one).
//
// No OpenVDB here: the VDB and NanoVDB inputs are written by the CLI and corrupted byte by byte.

#include "TestUtil.h"

#include <openvdb/openvdb.h>

#include <gtest/gtest.h>

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

using vdbnoise::test::fileBytes;
using vdbnoise::test::RunResult;
using vdbnoise::test::runShell;

namespace {

void writeBytes(const std::string& path, const std::string& bytes)
{
    std::ofstream(path, std::ios::binary) << bytes;
}

/// Every entry below dir (relative names, directories with a trailing '/').
std::set<std::string> listTree(const std::string& dir, const std::string& prefix = "")
{
    std::set<std::string> names;
    DIR* d = opendir((dir + "/" + prefix).c_str());
    if (!d) return names;
    while (dirent* e = readdir(d)) {
        const std::string n = e->d_name;
        if (n == "." || n == "..") continue;
        struct stat st {};
        const std::string rel = prefix + n;
        if (lstat((dir + "/" + rel).c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
            names.insert(rel + "/");
            for (const std::string& sub : listTree(dir, rel + "/")) names.insert(sub);
        } else {
            names.insert(rel);
        }
    }
    closedir(d);
    return names;
}

/// The bytes of a 32³ cloud written by the CLI with a compression ("blosc", "none", "zip"),
/// made once per test process when a case first needs it.
const std::string& fixtureVdb(const std::string& compression)
{
    static std::map<std::string, std::string> files;
    auto it = files.find(compression);
    if (it != files.end()) return it->second;
    char tmpl[] = "/tmp/vdbnoise_badinput_XXXXXX";
    const std::string dir = mkdtemp(tmpl);
    const std::string path = dir + "/fixture.vdb";
    const RunResult r = vdbnoise::test::runCli("cloud --res 32 --quiet --compression " +
                                               compression + " -o '" + path + "'");
    std::string bytes = fileBytes(path);
    runShell("rm -rf '" + dir + "'");
    if (r.exitCode != 0 || bytes.empty())
        throw std::runtime_error("cannot write the fixture: " + r.err);
    return files[compression] = bytes;
}

/// The bytes of a 32³ cloud with levels 0-1 written by the CLI as NanoVDB (.nvdb), made once.
const std::string& fixtureNvdb()
{
    static std::string bytes;
    if (!bytes.empty()) return bytes;
    char tmpl[] = "/tmp/vdbnoise_badinput_XXXXXX";
    const std::string dir = mkdtemp(tmpl);
    const std::string path = dir + "/fixture.nvdb";
    const RunResult r =
        vdbnoise::test::runCli("cloud --res 32 --lod 0-1 --quiet -o '" + path + "'");
    bytes = fileBytes(path);
    runShell("rm -rf '" + dir + "'");
    if (r.exitCode != 0 || bytes.empty())
        throw std::runtime_error("cannot write the fixture: " + r.err);
    return bytes;
}

/// Offset of the first occurrence of text in a fixture (the tests need it present).
size_t offsetOf(const std::string& text, const std::string& compression = "blosc")
{
    const size_t at = fixtureVdb(compression).find(text);
    if (at == std::string::npos) throw std::runtime_error("fixture has no '" + text + "'");
    return at;
}

/// Prepares a case's scratch directory; returns false when the case cannot run here (a mount
/// that is not permitted), which skips it.
using Setup = std::function<bool(const std::string& dir)>;

struct BadInput {
    BadInput(std::string name_, std::string args_, std::string mention_, Setup setup_ = {},
             std::string input_ = "", std::string prefix_ = "")
        : name(std::move(name_)),
          args(std::move(args_)),
          mention(std::move(mention_)),
          setup(std::move(setup_)),
          input(std::move(input_)),
          prefix(std::move(prefix_))
    {}

    std::string name;     ///< the test's name
    std::string args;     ///< CLI arguments; "{dir}" is the case's scratch directory
    std::string mention;  ///< the error line must contain this
    Setup setup;          ///< writes input files (may be empty)
    std::string input;    ///< standard input
    std::string prefix;   ///< shell commands before the CLI (e.g. a ulimit)
};

std::ostream& operator<<(std::ostream& os, const BadInput& c)
{
    return os << c.name;
}

Setup file(const std::string& name, const std::string& bytes)
{
    return [=](const std::string& dir) {
        writeBytes(dir + "/" + name, bytes);
        return true;
    };
}

/// The blosc fixture (or another compression's) as in.vdb, changed by edit.
Setup vdbInput(std::function<void(std::string&)> edit, const std::string& compression = "blosc")
{
    return [=](const std::string& dir) {
        std::string bytes = fixtureVdb(compression);
        edit(bytes);
        writeBytes(dir + "/in.vdb", bytes);
        return true;
    };
}

Setup truncatedVdb(std::function<size_t(size_t)> length, const std::string& compression = "blosc")
{
    return vdbInput([=](std::string& b) { b.resize(length(b.size())); }, compression);
}

Setup flippedVdb(std::function<size_t()> offset, unsigned char mask)
{
    return vdbInput([=](std::string& b) { b[offset()] = char(b[offset()] ^ mask); });
}

/// The .nvdb fixture as in.nvdb, changed by edit.
Setup nvdbInput(std::function<void(std::string&)> edit)
{
    return [=](const std::string& dir) {
        std::string bytes = fixtureNvdb();
        edit(bytes);
        writeBytes(dir + "/in.nvdb", bytes);
        return true;
    };
}

/// A .vdb holding only a vector grid (no level set, no fog volume) as dir/name.
Setup vectorOnlyVdb(const std::string& name)
{
    return [=](const std::string& dir) {
        openvdb::initialize();
        auto grid = openvdb::Vec3SGrid::create();
        grid->setName("velocity");
        grid->tree().setValue(openvdb::Coord(0), openvdb::Vec3s(1, 0, 0));
        openvdb::io::File(dir + "/" + name).write({grid});
        return true;
    };
}

/// A tmpfs of the given size at dir/mnt, read-only on request.
Setup tinyMount(const std::string& options)
{
    return [=](const std::string& dir) {
        const std::string mnt = dir + "/mnt";
        mkdir(mnt.c_str(), 0755);
        return runShell("mount -t tmpfs -o " + options + " vdbnoise_test '" + mnt + "'").exitCode ==
               0;
    };
}

std::string repeat(const std::string& s, size_t n)
{
    std::string out;
    out.reserve(s.size() * n);
    for (size_t i = 0; i < n; ++i) out += s;
    return out;
}

std::vector<BadInput> cases()
{
    const std::string out = " -o '{dir}/out.vdb'";
    const std::string exr = " -o '{dir}/out.exr'";
    const auto scene = [](const std::string& json) { return file("scene.json", json); };
    std::vector<BadInput> c = {
        // Malformed numbers, NaN and Inf in options, sizes out of range.
        {"ResNotANumber", "cloud --res abc" + out, "--res"},
        {"ResTrailingGarbage", "cloud --res 12x" + out, "--res"},
        {"ResZero", "cloud --res 0" + out, "--res must be in [1, 65536]"},
        {"ResNegative", "cloud --res -5" + out, "--res must be in [1, 65536]"},
        {"ResAbsurd", "cloud --res 1000000" + out, "--res must be in [1, 65536]"},
        {"ResBeyondInt", "marble --res 99999999999" + out, "--res"},
        {"ResMissingValue", "field" + out + " --res", "--res"},
        {"CoverageNaN", "cloud --coverage nan" + out, "coverage"},
        {"CoverageInf", "cloud --coverage inf" + out, "coverage"},
        {"FrequencyMinusInf", "cloud --frequency -inf" + out, "frequency"},
        {"FrequencyTwoPoints", "cloud --frequency 1.5.2" + out, "--frequency"},
        {"OmegaAboveOne", "field --omega 1.5" + out, "omega must be in [0, 1]"},
        {"OmegaNaN", "marble --omega nan" + out, "omega"},
        {"OctavesMillion", "field --octaves 1000000" + out, "--octaves must be at most 64"},
        {"OctavesNegative", "field --octaves -1" + out, "octaves must be >= 0"},
        {"CloudOctavesMillion", "cloud --octaves 1000000" + out, "octaves must be in [0, 64]"},
        {"WorleyDensityZero", "field --noise worley --density 0" + out,
         "--density must be in [0.01, 64]"},
        {"WorleyDensityInf", "sample --noise worley --density inf",
         "--density must be in [0.01, 64]"},
        {"VoxelSizeBelowOpenVdbLimit", "field --voxel-size 1e-6" + out, "is below 1.5e-05"},
        {"VoxelSizeNaN", "field --voxel-size nan" + out, "--voxel-size must be finite"},
        {"MaxMemoryNegative", "cloud --max-memory -1" + out, "--max-memory"},
        {"MaxMemoryNaN", "cloud --max-memory nan" + out, "--max-memory"},
        {"MaxMemoryExceeded", "cloud --res 512 --max-memory 0.001" + out, "memory estimate"},
        {"ThreadsNegative", "cloud --threads -1" + out, "--threads"},
        {"SeedNegative", "cloud --seed -1" + out, "--seed"},
        {"LowAboveHigh", "field --low 1 --high 0" + out, "low < high"},
        {"MarbleScaleZero", "marble --scale 0" + out, "scale"},
        {"ErosionOne", "cloud --erosion 1" + out, "erosion"},
        {"CompressionUnknown", "cloud --compression lz4" + out, "--compression"},
        {"PrecisionUnknown", "sample --precision quad", "--precision"},
        {"PointsCellTwoNumbers", "points --cell 1,2", "--cell takes 3"},
        {"PointsCellBeyondInt64", "points --cell 99999999999999999999,0,0", "64-bit"},
        {"PointsBlockHuge", "points --block 0,0,0,1000,1000,1000", "more than 1000000 cubes"},
        {"SliceIndexNotANumber", "slice '{dir}/in.vdb' --index abc" + exr, "--index",
         vdbInput([](std::string&) {})},
        {"SliceAxisUnknown", "slice '{dir}/in.vdb' --axis w" + exr, "--axis",
         vdbInput([](std::string&) {})},

        // Unknown subcommands and options.
        {"UnknownSubcommand", "frobnicate", "unknown subcommand 'frobnicate'"},
        {"NoSubcommand", "", "subcommand"},
        {"UnknownOption", "cloud --frobnicate" + out, "--frobnicate"},
        {"UnexpectedArgument", "cloud extra" + out, "extra"},
        {"UnknownNoise", "field --noise nosuch" + out, "unknown noise 'nosuch'"},
        {"UnknownShape", "cloud --shape blob" + out, "--shape"},
        // Shape files (issue 12): bad meshes and .vdb files, each named in the message.
        {"ShapeMissing", "cloud --shape '{dir}/none.obj'" + out, "no such file"},
        {"ShapeEmpty", "cloud --shape '{dir}/m.obj'" + out, "is empty", file("m.obj", "")},
        {"ShapeUnreadable", "cloud --shape '{dir}/m.obj'" + out, "m.obj",
         file("m.obj", "\x01\x02garbage\xff\xfe not a mesh")},
        {"ShapeNoFaces", "cloud --shape '{dir}/m.obj'" + out, "no faces",
         file("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n")},
        {"ShapeNotClosed", "cloud --shape '{dir}/m.obj'" + out, "is not closed",
         file("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\n")},
        {"ShapeVdbNoLevelSet", "cloud --shape '{dir}/v.vdb'" + out,
         "has no level set or fog volume", vectorOnlyVdb("v.vdb")},
        {"ShapeGridAbsent", "cloud --shape '{dir}/in.vdb' --shape-grid nope" + out,
         "no grid named 'nope'", vdbInput([](std::string&) {})},
        {"ShapeGridWithoutFile", "cloud --shape-grid density" + out, "shape 'file' only"},
        // Cloudscapes (issue 15): the area, the clouds and the coverage map.
        {"ScapeExtentShort", "cloudscape --extent 100,200" + out, "--extent"},
        {"ScapeExtentZero", "cloudscape --extent 1000,0,300" + out, "--extent"},
        {"ScapeCloudTooBig", "cloudscape --extent 500,500,300 --cloud-size 800" + out,
         "--cloud-size 800 m is larger than the extent"},
        {"ScapeBaseTooHigh", "cloudscape --base 390" + out, "--base"},
        {"ScapeSizeGiven", "cloudscape --size 30" + out, "extent gives the world size"},
        {"ScapeCoverage", "cloudscape --coverage 1.5" + out, "--coverage"},
        {"ScapeMapMissing", "cloudscape --coverage-map '{dir}/none.png'" + out, "none.png"},
        {"ScapeMapNotImage", "cloudscape --coverage-map '{dir}/map.png'" + out, "map.png",
         file("map.png", "not a png at all")},
        {"ScapeMapFormat", "cloudscape --coverage-map '{dir}/map.txt'" + out, ".png or .exr",
         file("map.txt", "0 1\n1 0\n")},
        // Animation: frame ranges and output names.
        {"FramesReversed", "cloud --frames 5:2 -o '{dir}/c_####.vdb'", "reversed"},
        {"FramesEmpty", "cloud --frames : -o '{dir}/c_####.vdb'", "--frames must be A:B"},
        {"FramesNotNumbers", "cloud --frames a:b -o '{dir}/c_####.vdb'", "--frames must be A:B"},
        {"FramesNoHash", "cloud --res 8 --frames 1:3" + out, "need '#'"},
        {"FrameAndFrames", "cloud --frame 1 --frames 1:3 -o '{dir}/c_####.vdb'", "exclude"},
        {"FpsZero", "cloud --frame 1 --fps 0 -o '{dir}/c_####.vdb'", "--fps"},
        {"WindTwoNumbers", "cloud --wind 1,2" + out, "--wind"},
        {"WindNaN", "cloud --wind 1,nan,0" + out, "--wind"},
        {"FieldTimeInf", "field --time inf" + out, "time"},
        {"UnknownWorleyFeature", "field --noise worley --feature F9" + out, "F9"},

        // Missing files, directories given as files, unwritable outputs, full disks.
        {"RunMissingScene", "run '{dir}/missing.json'", "no such file"},
        {"RunSceneIsDirectory", "run '{dir}'", "is a directory"},
        {"InfoMissingFile", "info '{dir}/missing.vdb'", "does not exist"},
        {"InfoDirectory", "info '{dir}'", "is a directory"},
        {"SliceMissingInput", "slice '{dir}/missing.vdb'" + exr, "does not exist"},
        {"OutputInMissingDirectory", "cloud --res 8 -o '{dir}/no/such/dir/out.vdb'",
         "cannot write to directory"},
        {"OutputIsDirectory", "cloud --res 8 -o '{dir}/sub'", "is a directory",
         [](const std::string& dir) { return mkdir((dir + "/sub").c_str(), 0755) == 0; }},
        {"OutputTrailingSlash", "cloud --res 8 -o '{dir}/'", "is a directory"},
        {"OutputParentIsAFile", "cloud --res 8 -o '{dir}/plain.txt/out.vdb'", "Not a directory",
         file("plain.txt", "text\n")},
        {"OutputInProcFs", "cloud --res 8 -o /proc/vdbnoise_test.vdb",
         "cannot write to directory '/proc'"},
        {"OutputReadOnlyFileSystem", "cloud --res 8 -o '{dir}/mnt/out.vdb'",
         "Read-only file system", tinyMount("ro,size=64k")},
        {"OutputFileSizeLimit", "cloud --res 64" + out, "File too large", {}, "", "ulimit -f 8; "},
        // Compressed and over 4 MiB: the failing block is written by the parallel leaf writer,
        // on whichever thread, and its cause still reaches the message.
        {"OutputFileSizeLimitWhileCompressing",
         "field --noise fbm --res 256 --threads 2" + out,
         "File too large",
         {},
         "",
         "ulimit -f 8192; "},
        {"OutputDiskFullWhileCompressing",
         "field --noise fbm --res 256 --threads 2 -o '{dir}/mnt/out.vdb'",
         "No space left on device", tinyMount("size=8m")},
        {"OutputDiskFull", "cloud --res 64 --compression none -o '{dir}/mnt/out.vdb'",
         "No space left on device", tinyMount("size=64k")},
        {"SliceOutputInMissingDirectory", "slice '{dir}/in.vdb' -o '{dir}/no/dir/out.exr'",
         "no/dir", vdbInput([](std::string&) {})},
        {"SliceOutputFileSizeLimit", "slice '{dir}/in.vdb' --grid all --png" + exr,
         "File too large",
         [](const std::string& dir) {  // a dense field: its slice is well over the 2 KiB limit
             return vdbnoise::test::runCli("field --noise fbm --res 64 --quiet -o '" + dir +
                                           "/in.vdb'")
                        .exitCode == 0;
         },
         "", "ulimit -f 2; "},

        // Scene files.
        {"SceneEmpty", "run '{dir}/scene.json'", "not valid JSON", scene("")},
        {"SceneNotJson", "run '{dir}/scene.json'", "not valid JSON", scene("this is not json\n")},
        {"SceneBinary", "run '{dir}/scene.json'", "not valid JSON",
         scene(std::string("\0\x01\x02{", 4))},
        {"SceneInvalidUtf8", "run '{dir}/scene.json'", "not valid JSON",
         scene("{\"output\": \"\xff\x01\"}")},
        {"SceneNotAnObject", "run '{dir}/scene.json'", "must be an object", scene("[1, 2, 3]")},
        {"SceneWrongType", "run '{dir}/scene.json'", "'cloud.coverage' must be a number",
         scene(R"({"command": "cloud", "output": "x.vdb", "cloud": {"coverage": "lots"}})")},
        {"SceneFloatForInteger", "run '{dir}/scene.json'", "'res' must be an integer",
         scene(R"({"res": 3.5})")},
        {"SceneUnknownKey", "run '{dir}/scene.json'", "'colour' is not a known key",
         scene(R"({"command": "cloud", "output": "x.vdb", "colour": 1})")},
        {"SceneUnknownNestedKey", "run '{dir}/scene.json'", "'field.noize' is not a known key",
         scene(R"({"command": "field", "output": "x.vdb", "field": {"noize": "fbm"}})")},
        {"SceneHugeArray", "run '{dir}/scene.json'", "'res' must be an integer, got array",
         scene("{\"res\": [" + repeat("0,", 1000000) + "0]}")},
        {"SceneDeepNesting", "run '{dir}/scene.json'", "must be an object",
         scene(repeat("[", 100000) + repeat("]", 100000))},
        {"SceneNumberOverflow", "run '{dir}/scene.json'", "number overflow",
         scene(R"({"res": 1e400})")},
        {"SceneNaNLiteral", "run '{dir}/scene.json'", "not valid JSON", scene(R"({"res": NaN})")},
        {"SceneResOutOfRange", "run '{dir}/scene.json'", "'res' must be in [1, 65536]",
         scene(R"({"res": 0})")},
        {"SceneUnknownCommand", "run '{dir}/scene.json'", "'command' must be",
         scene(R"({"command": "explode"})")},
        {"SceneNoOutput", "run '{dir}/scene.json'", "names no \"output\"",
         scene(R"({"command": "cloud"})")},
        {"SceneOutputUnwritable", "run '{dir}/scene.json'", "cannot write to directory",
         scene(R"({"command": "cloud", "res": 8, "output": "/nonexistent/dir/x.vdb"})")},
        {"SceneTooLarge", "run '{dir}/scene.json'", "larger than 64 MiB",
         [](const std::string& dir) {
             writeBytes(dir + "/scene.json", "");  // sparse: 65 MiB of zeros on disk for free
             return truncate((dir + "/scene.json").c_str(), off_t(65) << 20) == 0;
         }},

        // CSV on standard input.
        {"SampleNoHeader", "sample", "no CSV header"},
        {"SampleMissingColumn", "sample", "no column 'z'", {}, "x,y\n1,2\n"},
        {"SampleNotANumber",
         "sample",
         "line 3, column 'y': 'abc' is not a number",
         {},
         "x,y,z\n1,2,3\n1,abc,3\n"},
        {"SampleFieldCount",
         "sample",
         "line 2: 4 fields, but the header has 3",
         {},
         "x,y,z\n1,2,3,4\n"},
        {"SampleNulByte",
         "sample",
         "line 2, column 'y': '?' is not a number",
         {},
         std::string("x,y,z\n1,\0,3\n", 12)},
        {"SampleEmptyHeaderName", "sample", "header column 2 has no name", {}, "x,,z\n"},
        {"SampleIncompleteFootprint",
         "sample",
         "footprint columns are incomplete",
         {},
         "x,y,z,dpdx_x\n1,2,3,4\n"},

        // VDB inputs: empty, not VDB, truncated, bit-flipped, no density grid.
        {"VdbEmpty", "info '{dir}/in.vdb'", "is empty", file("in.vdb", "")},
        {"VdbNotVdb", "info '{dir}/in.vdb'", "is not a VDB file",
         file("in.vdb", "just some text, not a VDB\n")},
        {"VdbOnlyMagic", "info '{dir}/in.vdb'", "corrupt or truncated",
         truncatedVdb([](size_t) { return 8; })},
        {"SliceOfNotVdb", "slice '{dir}/in.vdb'" + exr, "is not a VDB file",
         file("in.vdb", "text\n")},
        {"SliceNoDensityGrid", "slice '{dir}/in.vdb'" + exr, "no grid 'density'",
         vdbInput([](std::string& b) {
             for (size_t at = b.find("density"); at != std::string::npos;
                  at = b.find("density", at)) {
                 b[at + 1] = 'u';  // the grid (and a metadata string) becomes "dunsity"
             }
         })},
        {"SliceUnknownGrid", "slice '{dir}/in.vdb' --grid temperature" + exr,
         "no grid 'temperature'", vdbInput([](std::string&) {})},
        {"VdbFlipMagic", "info '{dir}/in.vdb'", "is not a VDB file",
         flippedVdb([] { return size_t(0); }, 0x01)},
        {"VdbFlipGridCount", "info '{dir}/in.vdb'", "corrupt or truncated",
         flippedVdb([] { return offsetOf("density") - 8; }, 0x80)},
        {"VdbFlipGridNameLength", "info '{dir}/in.vdb'", "corrupt or truncated",
         flippedVdb([] { return offsetOf("density") - 4; }, 0x80)},
        {"VdbFlipTreeType", "info '{dir}/in.vdb'", "corrupt or truncated",
         flippedVdb([] { return offsetOf("Tree_float_5_4_3"); }, 0x04)},
        {"VdbFlipMapType", "info '{dir}/in.vdb'", "corrupt or truncated",
         flippedVdb([] { return offsetOf("UniformScaleTranslateMap"); }, 0x04)},
        {"SliceOfFlippedVdb", "slice '{dir}/in.vdb'" + exr, "corrupt or truncated",
         flippedVdb([] { return offsetOf("Tree_float_5_4_3"); }, 0x04)},
    };
    // Truncations at several offsets: in the header, the UUID, the grid descriptor, the
    // metadata, the voxel data, one byte short; for each compression.
    const std::vector<std::pair<std::string, std::function<size_t(size_t)>>> cuts = {
        {"12", [](size_t) { return 12; }},
        {"21", [](size_t) { return 21; }},
        {"40", [](size_t) { return 40; }},
        {"64", [](size_t) { return 64; }},
        {"100", [](size_t) { return 100; }},
        {"200", [](size_t) { return 200; }},
        {"1000", [](size_t) { return 1000; }},
        {"Half", [](size_t n) { return n / 2; }},
        {"Minus100", [](size_t n) { return n - 100; }},
        {"Minus1", [](size_t n) { return n - 1; }},
    };
    // Levels of detail and NanoVDB outputs.
    const std::string nvdb = " -o '{dir}/out.nvdb'";
    const std::vector<BadInput> lod = {
        {"LodReversed", "cloud --lod 3-1" + out, "is reversed"},
        {"LodNegative", "cloud --lod=-1" + out, "non-negative integer levels"},
        {"LodNegativeLast", "cloud --lod 0--2" + out, "non-negative integer levels"},
        {"LodFractional", "cloud --lod 0-1.5" + out, "non-negative integer levels"},
        {"LodNotANumber", "marble --lod all" + out, "non-negative integer levels"},
        {"LodCoarserThanOneVoxel", "field --res 16 --lod 0-5" + out, "coarser than one voxel"},
        {"LodCoarserThanOneVoxelNvdb", "cloud --res 16 --lod 2-9" + nvdb, "coarser than one voxel"},
        {"LodBeyondDeepest", "cloud --lod 0-99" + out,
         "--lod must be levels A to B with 0 <= A <= B <= 24"},
        {"SceneLodReversed", "run '{dir}/scene.json'", "'lod' must be [first, last]",
         scene(R"({"command": "cloud", "output": "x.vdb", "lod": [2, 1]})")},
        {"SceneLodFractional", "run '{dir}/scene.json'", "'lod' must be [first, last]",
         scene(R"({"command": "cloud", "output": "x.vdb", "lod": [0, 1.5]})")},
        {"SceneLodString", "run '{dir}/scene.json'", "'lod' must be [first, last]",
         scene(R"({"command": "cloud", "output": "x.vdb", "lod": "0-2"})")},
        {"SceneLodCoarserThanOneVoxel", "run '{dir}/scene.json'", "coarser than one voxel",
         scene(R"({"command": "cloud", "res": 8, "output": "x.vdb", "lod": [0, 4]})")},
        {"SceneLodTooDeep", "run '{dir}/scene.json'", "scene: 'lod' must be levels A to B",
         scene(R"({"command": "marble", "output": "x.vdb", "lod": [0, 30]})")},
        {"SceneVoxelSizeNegative", "run '{dir}/scene.json'", "scene: 'voxel_size' must be finite",
         scene(R"({"command": "field", "output": "x.vdb", "voxel_size": -1})")},
        {"NanoTypeUnknown", "cloud --nano-type fp12" + nvdb, "unknown NanoVDB type 'fp12'"},
        {"NanoTypeWithVdbOutput", "cloud --nano-type fp8" + out,
         "--nano-type applies to .nvdb outputs only"},
        {"NanoTypeFloatWithVdbOutput", "field --nano-type float" + out,
         "--nano-type applies to .nvdb"},
        {"NanoHalf", "marble --half" + nvdb, "--half applies to .vdb outputs only"},
        {"NanoBrick", "cloud --brick 0/2" + nvdb, "--brick parts are .vdb files"},
        {"SceneNanoBrick", "run '{dir}/scene.json' --brick 1/2" + nvdb,
         "brick parts are .vdb files", scene(R"({"command": "field", "res": 16})")},
        {"SceneNanoTypeUnknown", "run '{dir}/scene.json'", "unknown NanoVDB type 'half'",
         scene(R"({"command": "cloud", "output": "x.nvdb", "nano_type": "half"})")},
        {"SceneNanoTypeWithVdbOutput", "run '{dir}/scene.json'",
         "nano type applies to .nvdb outputs only",
         scene(R"({"command": "cloud", "output": "x.vdb", "nano_type": "fp4"})")},
        {"NvdbEmpty", "info '{dir}/in.nvdb'", "is empty", file("in.nvdb", "")},
        {"NvdbNotNano", "info '{dir}/in.nvdb'", "is not a NanoVDB file",
         file("in.nvdb", "not NanoVDB at all\n")},
        {"NvdbMissing", "slice '{dir}/missing.nvdb'" + exr, "does not exist"},
        {"NvdbFlippedData", "info '{dir}/in.nvdb'", "is not a valid NanoVDB file",
         nvdbInput([](std::string& b) { b[b.size() - 1000] = char(b[b.size() - 1000] ^ 0x10); })},
        {"SliceOfFlippedNvdb", "slice '{dir}/in.nvdb' --grid density_level_0" + exr,
         "is not a valid NanoVDB file",
         nvdbInput([](std::string& b) { b[b.size() / 2] = char(b[b.size() / 2] ^ 0x01); })},
        {"SliceNvdbUnknownGrid", "slice '{dir}/in.nvdb'" + exr, "no grid 'density'",
         nvdbInput([](std::string&) {})},
    };
    c.insert(c.end(), lod.begin(), lod.end());
    for (const auto& [label, length] : cuts) {
        const auto cut = [length = length](std::string& b) { b.resize(length(b.size())); };
        c.push_back({"NvdbTruncated" + label, "info '{dir}/in.nvdb'", "is not a valid NanoVDB file",
                     nvdbInput(cut)});
    }
    c.push_back({"SliceOfTruncatedNvdb", "slice '{dir}/in.nvdb' --grid density_level_1 --png" + exr,
                 "is not a valid NanoVDB file",
                 nvdbInput([](std::string& b) { b.resize(b.size() / 2); })});
    for (const char* compression : {"blosc", "none", "zip"}) {
        for (const auto& [label, length] : cuts) {
            std::string name = std::string("VdbTruncated") + label + "_" + compression;
            c.push_back({name, "info '{dir}/in.vdb'", "corrupt or truncated",
                         truncatedVdb(length, compression)});
        }
    }
    c.push_back({"SliceOfTruncatedVdb", "slice '{dir}/in.vdb' --png" + exr, "corrupt or truncated",
                 truncatedVdb([](size_t n) { return n / 2; })});
    return c;
}

class CliBadInput : public ::testing::TestWithParam<BadInput> {
protected:
    void SetUp() override
    {
        char tmpl[] = "/tmp/vdbnoise_case_XXXXXX";
        mDir = mkdtemp(tmpl);
    }

    void TearDown() override
    {
        runShell("umount '" + mDir + "/mnt' 2>/dev/null; rm -rf '" + mDir + "'");
    }

    std::string mDir;
};

std::string substitute(std::string text, const std::string& dir)
{
    for (size_t at = text.find("{dir}"); at != std::string::npos;
         at = text.find("{dir}", at + dir.size())) {
        text.replace(at, 5, dir);
    }
    return text;
}

}  // namespace

TEST_P(CliBadInput, FailsWithOneLineAndNoFile)
{
    const BadInput& c = GetParam();
    if (c.setup && !c.setup(mDir))
        GTEST_SKIP() << "cannot prepare " << c.name << " here (mount not permitted)";
    const std::set<std::string> before = listTree(mDir);
    const std::string command =
        c.prefix + "exec '" + std::string(VDBNOISE_CLI) + "' " + substitute(c.args, mDir);
    const RunResult r = runShell(command, c.input);
    std::string firstLine = r.err.substr(0, r.err.find('\n'));
    std::printf("%-32s exit %3d  %s\n", c.name.c_str(), r.exitCode, firstLine.c_str());

    EXPECT_NE(r.exitCode, 0) << "the command succeeded";
    EXPECT_LT(r.exitCode, 128) << "killed by signal " << r.exitCode - 128;
    EXPECT_EQ(r.err.rfind("vdbnoise: error: ", 0), 0u) << r.err;
    EXPECT_FALSE(std::regex_search(firstLine, std::regex("^vdbnoise: error: [A-Za-z]*Error: ")))
        << "an exception type name instead of the problem: " << firstLine;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "not one line: " << r.err;
    EXPECT_TRUE(std::all_of(firstLine.begin(), firstLine.end(),
                            [](char ch) { return (unsigned char)ch >= 0x20 && ch != 0x7f; }))
        << "control bytes in: " << firstLine;
    EXPECT_NE(r.err.find(substitute(c.mention, mDir)), std::string::npos)
        << "the message does not mention '" << c.mention << "': " << r.err;

    const std::set<std::string> after = listTree(mDir);
    std::vector<std::string> left;
    std::set_difference(after.begin(), after.end(), before.begin(), before.end(),
                        std::back_inserter(left));
    EXPECT_TRUE(left.empty()) << "left behind: " << (left.empty() ? "" : left.front());
}

// Numbered instances whose printed value is the case's name: ctest shows them by name.
INSTANTIATE_TEST_SUITE_P(Case, CliBadInput, ::testing::ValuesIn(cases()));

// Single bit flips all over a file (40 places spread over it, for each compression). The VDB format
// has no checksum, so a flip inside voxel data may decode to other valid values and `info`
// succeeds; what must hold is: never a signal, and either exit 0 or one error line; no output file.
TEST(CliBadInputSweep, BitFlipsNeverCrash)
{
    char tmpl[] = "/tmp/vdbnoise_flip_XXXXXX";
    const std::string dir = mkdtemp(tmpl);
    std::printf("%-6s %8s %8s %8s %8s\n", "codec", "flips", "read ok", "error", "crashed");
    size_t crashed = 0, badMessages = 0;
    for (const char* compression : {"blosc", "none", "zip"}) {
        const std::string& good = fixtureVdb(compression);
        size_t flips = 0, ok = 0, errors = 0, signals = 0;
        for (size_t at = 3; at < good.size(); at += good.size() / 40) {
            std::string bytes = good;
            bytes[at] = char(bytes[at] ^ (1 << (at % 8)));
            writeBytes(dir + "/in.vdb", bytes);
            const RunResult r = vdbnoise::test::runCli("info '" + dir + "/in.vdb'");
            ++flips;
            if (r.exitCode == 0) {
                ++ok;
            } else if (r.exitCode < 128) {
                ++errors;
                const bool oneLine = r.err.rfind("vdbnoise: error: ", 0) == 0 &&
                                     std::count(r.err.begin(), r.err.end(), '\n') == 1;
                if (!oneLine) {
                    ++badMessages;
                    ADD_FAILURE() << "flip at " << at << ": " << r.err;
                }
            } else {
                ++signals;
                ADD_FAILURE() << "flip at " << at << " killed by signal " << r.exitCode - 128;
            }
        }
        crashed += signals;
        std::printf("%-6s %8zu %8zu %8zu %8zu\n", compression, flips, ok, errors, signals);
    }
    EXPECT_EQ(crashed, 0u);
    EXPECT_EQ(badMessages, 0u);
    const std::set<std::string> left = listTree(dir);
    EXPECT_EQ(left.size(), 1u) << "only in.vdb may remain";
    runShell("rm -rf '" + dir + "'");
}
