// vdbnoise cloud: a cloud density volume (a built-in shape or the artist's own from a file,
// billows, erosion); vdbnoise cloudscape: many of them over an area. Each a still or one file per
// frame of an animation.

#include "Commands.h"
#include "VolumeOptions.h"

#include "vdbnoise/Errors.h"

#include <sys/stat.h>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

namespace vdbnoise::cli {

namespace {

/// --frame, --frames and --fps.
struct FrameOptions {
    std::string frames;  // "A:B"
    int frame = 0;
    double fps = 24.0;
    CLI::Option* frameOption = nullptr;
    CLI::Option* framesOption = nullptr;
};

struct CloudOptions {
    VolumeSettings volume;
    CloudParams cloud;
    ReportOptions report;
    std::string shape = "cumulus";  // a built-in name or a file
    FrameOptions frames;
};

struct CloudscapeOptions {
    VolumeSettings volume;
    CloudscapeParams cloudscape;
    ReportOptions report;
    FrameOptions frames;
};

/// A frame number from text: digits only (frames are >= 0).
bool parseFrameNumber(const std::string& text, int& out)
{
    if (text.empty() || text.size() > 9 ||
        text.find_first_not_of("0123456789") != std::string::npos) {
        return false;
    }
    out = std::stoi(text);
    return true;
}

/// The first and last frame of "A:B" (inclusive, 0 <= A <= B).
void parseFrameRange(const std::string& text, int& first, int& last)
{
    const size_t colon = text.find(':');
    if (colon == std::string::npos || !parseFrameNumber(text.substr(0, colon), first) ||
        !parseFrameNumber(text.substr(colon + 1), last)) {
        throw UserError("--frames must be A:B (frame numbers >= 0), got '" + text + "'");
    }
    if (last < first) {
        throw UserError("--frames " + text +
                        " is reversed (the last frame comes before the first)");
    }
}

/// The output name of a frame: the last run of '#' replaced by the zero-padded frame number
/// (Blender's sequence convention); the name itself when it has no '#'.
std::string frameOutput(const std::string& pattern, int frame)
{
    const size_t end = pattern.find_last_of('#');
    if (end == std::string::npos) return pattern;
    size_t start = end;
    while (start > 0 && pattern[start - 1] == '#') --start;
    char number[32];
    std::snprintf(number, sizeof number, "%0*d", int(end - start + 1), frame);
    return pattern.substr(0, start) + number + pattern.substr(end + 1);
}

/// --shape: a built-in shape's name, or a file.
void applyShape(CloudParams& cloud, const std::string& shape)
{
    if (shape == "sphere" || shape == "box" || shape == "cumulus") {
        parseParam(shape, cloud.shape);
        return;
    }
    struct stat st {};
    if (shape == "file" || ::stat(shape.c_str(), &st) != 0) {
        throw UserError("--shape '" + shape +
                        "': no such file (built-in shapes: sphere, box, cumulus)");
    }
    cloud.shape = CloudShape::File;
    cloud.shapeFile = shape;
}

void addFrameOptions(CLI::App& cmd, FrameOptions& o)
{
    o.frameOption =
        cmd.add_option("--frame", o.frame, "write frame F of the animation (time F/fps)");
    o.framesOption = cmd.add_option("--frames", o.frames,
                                    "write frames A:B (A to B inclusive), one file each: the run "
                                    "of '#' in -o is the frame number");
    cmd.add_option("--fps", o.fps, "frames per second of the animation")->capture_default_str();
}

/// Runs the scene once, or once per frame with its time (setTime) and output name.
template <typename SetTime>
void runFrames(const Scene& still, const ReportOptions& report, const FrameOptions& o,
               SetTime&& setTime)
{
    const bool frameGiven = o.frameOption->count() > 0, framesGiven = o.framesOption->count() > 0;
    if (!(std::isfinite(o.fps) && o.fps > 0))
        throw UserError("--fps must be > 0, got " + std::to_string(o.fps));
    if (frameGiven && framesGiven) throw UserError("--frame and --frames exclude each other");
    if (frameGiven && o.frame < 0)
        throw UserError("--frame must be >= 0, got " + std::to_string(o.frame));
    int first = o.frame, last = o.frame;
    if (framesGiven) parseFrameRange(o.frames, first, last);
    const std::string pattern = still.volume.output;
    if (last > first && pattern.find('#') == std::string::npos) {
        throw UserError(
            "several frames need '#' in the output name (e.g. -o cloud_####.vdb), got '" + pattern +
            "'");
    }
    const bool animated = frameGiven || framesGiven;
    if (!animated && pattern.find('#') != std::string::npos) {
        throw UserError("'#' in the output name numbers frames: give --frame or --frames");
    }
    for (int f = first; f <= last; ++f) {
        Scene scene = still;
        if (animated) setTime(scene, double(f) / o.fps);
        scene.volume.output = frameOutput(pattern, f);
        runSceneFromCli(scene, report);
    }
}

}  // namespace

void addCloudCommand(CLI::App& app)
{
    auto o = std::make_shared<CloudOptions>();
    CLI::App* cmd =
        app.add_subcommand("cloud", "write a cloud density volume (.vdb) for renderers");
    addVolumeOptions(*cmd, o->volume, o->report, "cloud.vdb");
    cmd->add_option("--shape", o->shape,
                    "sphere|box|cumulus, or a shape file: a mesh (.obj .ply .stl .gltf .glb) or a "
                    ".vdb level set or fog volume (the cloud lies in its coordinates)")
        ->capture_default_str();
    addParamOptions(*cmd, o->cloud);
    addFrameOptions(*cmd, o->frames);
    cmd->callback([o] {
        applyShape(o->cloud, o->shape);
        runFrames(Scene{o->volume, o->cloud}, o->report, o->frames,
                  [](Scene& s, double t) { std::get<CloudParams>(s.params).fractal.time = t; });
    });
}

void addCloudscapeCommand(CLI::App& app)
{
    auto o = std::make_shared<CloudscapeOptions>();
    CLI::App* cmd = app.add_subcommand(
        "cloudscape", "write many cumulus over an area (.vdb), placed by a weather map");
    o->volume.res = 512;  // voxels along the longest side: a 2 km area at 4 m
    addVolumeOptions(*cmd, o->volume, o->report, "cloudscape.vdb");
    addParamOptions(*cmd, o->cloudscape);
    addFrameOptions(*cmd, o->frames);
    cmd->callback([o] {
        runFrames(Scene{o->volume, o->cloudscape}, o->report, o->frames, [](Scene& s, double t) {
            std::get<CloudscapeParams>(s.params).cloud.fractal.time = t;
        });
    });
}

}  // namespace vdbnoise::cli
