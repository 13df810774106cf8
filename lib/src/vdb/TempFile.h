#pragma once

// Temporary files beside their targets, for writing outputs atomically (Io.cc, Nano.cc,
// Slice.cc). Private to lib/src; defined in Io.cc.

#include <functional>
#include <string>

namespace vdbnoise::detail {

/// Creates an empty temporary file ".<name>.tmp.XXXXXX" beside path, with mode 0666 & ~umask
/// (what the finished output should get), and returns its name. Throws openvdb::IoError naming
/// the directory when it cannot.
std::string makeTemporaryBeside(const std::string& path);

/// Writes path atomically: write(tmp) fills a temporary file beside it (makeTemporaryBeside),
/// which is then renamed over path. On any error the temporary file is removed and nothing is
/// left; openvdb::Exception passes through, other exceptions become openvdb::IoError
/// "cannot write '<path>': ...".
void writeAtomically(const std::string& path,
                     const std::function<void(const std::string& tmp)>& write);

}  // namespace vdbnoise::detail
