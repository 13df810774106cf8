#pragma once

// Helpers shared by the tests: reading files and the reference CSVs, and running the CLI.

#include <sys/wait.h>
#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vdbnoise::test {

/// A CSV file read into named numeric columns (strtod: "nan" and "-0" read as such).
struct CsvTable {
    std::vector<std::string> names;
    std::vector<std::vector<double>> rows;

    size_t col(const std::string& name) const
    {
        for (size_t i = 0; i < names.size(); ++i)
            if (names[i] == name) return i;
        throw std::runtime_error("no column " + name);
    }
    double at(size_t row, const std::string& name) const { return rows[row][col(name)]; }
};

inline CsvTable readCsv(const std::string& path)
{
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open " + path);
    CsvTable t;
    std::string line;
    std::getline(in, line);
    std::stringstream hs(line);
    for (std::string f; std::getline(hs, f, ',');) t.names.push_back(f);
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        std::vector<double> row;
        std::stringstream ls(line);
        for (std::string f; std::getline(ls, f, ',');)
            row.push_back(std::strtod(f.c_str(), nullptr));
        t.rows.push_back(row);
    }
    return t;
}

/// The bytes of a file (empty when it cannot be read).
inline std::string fileBytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Path of a file in tests/data.
inline std::string dataPath(const std::string& name)
{
    return std::string(VDBNOISE_TEST_DATA_DIR) + "/" + name;
}

/// Result of running a shell command.
struct RunResult {
    int exitCode = -1;  ///< exit status, or 128 + signal number
    std::string out;    ///< standard output
    std::string err;    ///< standard error
};

/// Runs a shell command with optional standard input, capturing stdout and stderr.
inline RunResult runShell(const std::string& command, const std::string& input = "")
{
    char tmpl[] = "/tmp/vdbnoise_test_XXXXXX";
    const int fd = mkstemp(tmpl);
    if (fd < 0) throw std::runtime_error("mkstemp failed");
    close(fd);
    const std::string base = tmpl;
    {
        std::ofstream(base + ".in") << input;
    }
    const std::string cmd =
        "(" + command + ") <" + base + ".in >" + base + ".out 2>" + base + ".err";
    const int status = std::system(cmd.c_str());
    RunResult r;
    if (WIFEXITED(status))
        r.exitCode = WEXITSTATUS(status);
    else if (WIFSIGNALED(status))
        r.exitCode = 128 + WTERMSIG(status);
    r.out = fileBytes(base + ".out");
    r.err = fileBytes(base + ".err");
    for (const char* ext : {"", ".in", ".out", ".err"}) std::remove((base + ext).c_str());
    return r;
}

#ifdef VDBNOISE_CLI
/// Runs the vdbnoise binary with arguments (a shell string) and standard input.
inline RunResult runCli(const std::string& args, const std::string& input = "")
{
    return runShell(std::string("'") + VDBNOISE_CLI + "' " + args, input);
}
#endif

}  // namespace vdbnoise::test
