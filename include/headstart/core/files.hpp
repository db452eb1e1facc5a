// File helpers: atomic writes (temporary file, then rename) and whole-file reads.
#pragma once

#include <string>

namespace headstart {

/// Writes `content` to `path` atomically: a reader sees the old file or the new one,
/// never a truncated one. Creates missing parent folders. Throws std::runtime_error.
void writeFileAtomic(const std::string& path, const std::string& content);

/// Reads a whole file. Throws InputError naming the path when it cannot be read.
std::string readFile(const std::string& path);

}  // namespace headstart
