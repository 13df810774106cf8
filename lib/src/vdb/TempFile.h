#pragma once

// Temporary files beside their targets, for writing outputs atomically (Io.cc, Slice.cc). Private
// to lib/src; defined in Io.cc.

#include <string>

namespace vdbnoise::detail {

/// Creates an empty temporary file ".<name>.tmp.XXXXXX" beside path, with mode 0666 & ~umask
/// (what the finished output should get), and returns its name. Throws openvdb::IoError naming
/// the directory when it cannot.
std::string makeTemporaryBeside(const std::string& path);

}  // namespace vdbnoise::detail
