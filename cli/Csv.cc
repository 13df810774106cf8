#include "Csv.h"

#include "Commands.h"

#include <cerrno>
#include <cstdlib>
#include <iostream>

namespace vdbnoise::cli {

namespace {

/// A cell as it may appear in a one-line message: control and non-ASCII bytes as '?', at most
/// 40 characters.
std::string printableCell(const std::string& cell)
{
    std::string out;
    for (const char ch : cell) {
        if (out.size() == 40) return out + "...";
        const unsigned char c = static_cast<unsigned char>(ch);
        out += c < 0x20 || c >= 0x7f ? '?' : ch;
    }
    return out;
}

}  // namespace

std::vector<std::string> splitCsvLine(const std::string& line)
{
    std::vector<std::string> fields;
    size_t start = 0;
    while (true) {
        const size_t comma = line.find(',', start);
        std::string f =
            line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        const size_t b = f.find_first_not_of(" \t\r");
        const size_t e = f.find_last_not_of(" \t\r");
        fields.push_back(b == std::string::npos ? std::string() : f.substr(b, e - b + 1));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return fields;
}

CsvReader::CsvReader(std::istream& in) : mIn(in)
{
    while (std::getline(mIn, mBuffer)) {
        ++mLine;
        if (mBuffer.find_first_not_of(" \t\r") == std::string::npos) continue;
        mHeader = splitCsvLine(mBuffer);
        for (size_t i = 0; i < mHeader.size(); ++i) {
            if (mHeader[i].empty()) {
                throw UserError("line " + std::to_string(mLine) + ": header column " +
                                std::to_string(i + 1) + " has no name");
            }
        }
        return;
    }
    throw UserError("no CSV header on standard input (expected a line like 'x,y,z')");
}

int CsvReader::column(const std::string& name) const
{
    for (size_t i = 0; i < mHeader.size(); ++i)
        if (mHeader[i] == name) return int(i);
    return -1;
}

bool CsvReader::next(std::vector<double>& values)
{
    while (std::getline(mIn, mBuffer)) {
        ++mLine;
        if (mBuffer.find_first_not_of(" \t\r") == std::string::npos) continue;
        const std::vector<std::string> fields = splitCsvLine(mBuffer);
        const std::string where = "line " + std::to_string(mLine);
        if (fields.size() != mHeader.size()) {
            throw UserError(where + ": " + std::to_string(fields.size()) +
                            " fields, but the header has " + std::to_string(mHeader.size()));
        }
        values.resize(fields.size());
        for (size_t i = 0; i < fields.size(); ++i) {
            const std::string& f = fields[i];
            const char* begin = f.c_str();
            char* end = nullptr;
            errno = 0;
            const double v = f.empty() ? 0.0 : std::strtod(begin, &end);
            if (f.empty() || end != begin + f.size()) {
                throw UserError(where + ", column '" + printableCell(mHeader[i]) + "': '" +
                                printableCell(f) + "' is not a number");
            }
            values[i] = v;  // ERANGE overflow gives ±inf, which the noise maps to 0
        }
        return true;
    }
    return false;
}

void writeCsvChunk(std::string& out)
{
    if (out.size() > (1 << 16)) {
        std::cout << out;
        out.clear();
    }
}

void finishCsvOutput(const std::string& out)
{
    std::cout << out << std::flush;
    if (!std::cout) throw UserError("could not write to standard output");
}

}  // namespace vdbnoise::cli
