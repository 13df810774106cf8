#pragma once

/// @file Csv.h
/// @brief A strict reader for the numeric CSV that `vdbnoise sample` takes on standard input,
///        and the chunked writing of the CSV that `sample` and `points` print.

#include <istream>
#include <string>
#include <vector>

namespace vdbnoise::cli {

/// Reads a CSV with a header line and numeric cells. Errors name the line and column.
class CsvReader {
public:
    /// Reads the header from in; throws UserError when it is missing.
    explicit CsvReader(std::istream& in);

    /// Index of a column by name, or -1 when absent.
    int column(const std::string& name) const;

    /// Reads the next data row into values (one per header column); false at end of input.
    /// Blank lines are skipped. Throws UserError naming the line and column of a bad cell.
    bool next(std::vector<double>& values);

    /// The header's column names.
    const std::vector<std::string>& header() const { return mHeader; }

    /// The 1-based line number of the row last read.
    long line() const { return mLine; }

private:
    std::istream& mIn;
    std::vector<std::string> mHeader;
    long mLine = 0;
    std::string mBuffer;
};

/// CSV output (`sample`, `points`): rows are appended to out, and this writes out to standard
/// output and clears it once it holds more than 64 KiB, so the output goes in large chunks.
void writeCsvChunk(std::string& out);

/// Writes the rest of out and flushes standard output; throws UserError when writing failed.
void finishCsvOutput(const std::string& out);

/// Splits a line at commas, trimming spaces, tabs and a trailing carriage return of each field.
std::vector<std::string> splitCsvLine(const std::string& line);

}  // namespace vdbnoise::cli
