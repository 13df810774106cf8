// vdbnoise_bench, section "farm": a cloudscape made by one process against the same cloudscape
// made as N bricks (`--brick K/N`, one thread each, two at a time as two farm slots on this
// 2-core machine) and merged (`vdbnoise merge`), through the real binary; and a model of the time
// on M machines. Every run here is a child process of the CLI, timed by wall clock.

#include "Bench.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace vdbnoise::bench {

namespace {

/// Wall seconds of a shell command; throws when it fails.
double timedCommand(const std::string& command)
{
    const auto start = std::chrono::steady_clock::now();
    if (std::system(command.c_str()) != 0) throw std::runtime_error("failed: " + command);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct BrickRun {
    double wall = 0;     ///< all bricks, two at a time
    double slowest = 0;  ///< the slowest brick
    double sum = 0;      ///< the bricks one after another
    double merge = 0;    ///< vdbnoise merge
};

/// A path quoted for the shell.
std::string quoted(const std::string& path)
{
    return "'" + path + "'";
}

/// Runs bricks 0..n-1 of `args` in `slots` concurrent processes, then merges them.
BrickRun runBricks(const std::string& cli, const std::string& args, const std::string& dir, int n,
                   int slots)
{
    BrickRun r;
    std::vector<double> seconds(size_t(n), 0.0);
    std::atomic<int> next{0};
    std::atomic<bool> failed{false};
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::thread> workers;
    for (int w = 0; w < slots; ++w)
        workers.emplace_back([&] {
            for (int k = next++; k < n && !failed; k = next++) {
                try {
                    seconds[size_t(k)] =
                        timedCommand(cli + " " + args + " --threads 1 --quiet --brick " +
                                     std::to_string(k) + "/" + std::to_string(n) + " -o " +
                                     quoted(dir + "/part_" + std::to_string(k) + ".vdb"));
                } catch (const std::exception&) {
                    failed = true;
                }
            }
        });
    for (std::thread& t : workers) t.join();
    if (failed) throw std::runtime_error("a brick failed");
    r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (double s : seconds) r.slowest = std::max(r.slowest, s), r.sum += s;
    std::string parts;
    for (int k = 0; k < n; ++k) parts += " " + quoted(dir + "/part_" + std::to_string(k) + ".vdb");
    r.merge = timedCommand(cli + " merge" + parts + " -o " + quoted(dir + "/merged.vdb"));
    return r;
}

}  // namespace

void runFarm(const Options& o)
{
    if (o.cli.empty()) {
        std::printf("\n== farm: skipped (no CLI path; --cli PATH)\n");
        return;
    }
    const int res = o.quick ? 128 : 1024;
    const std::string args = "cloudscape --res " + std::to_string(res);
    std::printf(
        "\n== farm: `vdbnoise %s` in one process (2 threads) against N bricks (1 thread "
        "each, 2 at a time) and `vdbnoise merge`, wall seconds\n",
        args.c_str());
    const std::string dir = o.out + "/farm-tmp";
    if (std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str()) != 0)
        throw std::runtime_error("cannot make " + dir);
    const double single = [&] {
        double best = 1e300;
        for (int i = 0; i < (o.quick ? 1 : 2); ++i)
            best = std::min(best, timedCommand(o.cli + " " + args + " --threads 2 --quiet -o " +
                                               quoted(dir + "/single.vdb")));
        return best;
    }();
    Csv csv(o.out + "/farm.csv",
            "bricks,one_process_s,bricks_wall_s,slowest_brick_s,sum_of_bricks_s,merge_s,total_s,"
            "total_vs_one_process");
    std::printf("%7s %12s %12s %14s %12s %9s %9s %8s\n", "bricks", "one process", "bricks wall",
                "slowest brick", "sum bricks", "merge", "total", "ratio");
    std::vector<std::pair<int, BrickRun>> runs;
    for (int n : {1, 2, 4, 8}) {
        const BrickRun r = runBricks(o.cli, args, dir, n, 2);
        const double total = r.wall + r.merge;
        std::printf("%7d %12.2f %12.2f %14.2f %12.2f %9.2f %9.2f %7.2fx\n", n, single, r.wall,
                    r.slowest, r.sum, r.merge, total, total / single);
        csv.row(n, single, r.wall, r.slowest, r.sum, r.merge, total, total / single);
        runs.emplace_back(n, r);
    }
    // The model: on M machines of 2 slots the N bricks run in ceil(N / 2M) rounds of the
    // slowest brick; the merge (reading every part, writing one file) stays serial.
    const BrickRun& eight = runs.back().second;
    std::printf(
        "model for 8 bricks on M machines of 2 slots: T(M) = ceil(8 / 2M) x %.2f s "
        "(slowest brick) + %.2f s (merge, serial)\n",
        eight.slowest, eight.merge);
    for (int m : {1, 2, 4}) {
        const double t = std::ceil(8.0 / (2.0 * m)) * eight.slowest + eight.merge;
        std::printf("  M = %d: %.2f s (%.2fx one process on one machine)\n", m, t, t / single);
    }
    if (std::system(("rm -rf '" + dir + "'").c_str()) != 0)
        throw std::runtime_error("cannot remove " + dir);
}

}  // namespace vdbnoise::bench
