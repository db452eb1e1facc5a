// File helpers: atomic writes (temporary file, then rename) and whole-file reads.
#pragma once

#include <string>
#include <vector>

namespace headstart {

/// Writes `content` to `path` atomically: a reader sees the old file or the new one,
/// never a truncated one. Creates missing parent folders. "-" writes to standard output; a
/// symlink is followed (the file it names is replaced, the link kept); a device or FIFO is
/// written in place. Every write, the fsync and the close are checked. Throws InputError
/// "cannot write PATH: why" (exit 2 from the CLI), naming the path the caller gave.
void writeFileAtomic(const std::string& path, const std::string& content);

/// Writes all of `content` to an open file descriptor, retrying interrupted and short writes;
/// false on the first failed write (errno tells why).
bool writeAll(int fd, const std::string& content);

/// Throws InputError when `output` exists and is the same file or folder as one of
/// `inputs` (so that `solve X --out X` cannot overwrite its instance).
void requireOutputNotInput(const std::string& output, const std::vector<std::string>& inputs);

/// Checks, before any work, that `path` can be written as a file (`folder` false) or used as
/// an output folder (`folder` true): a file output must not be an existing folder, a folder
/// output not an existing file; an existing file must be writable, and the nearest existing
/// folder on the way to a new one writable (missing folders are created later) and not a
/// file. Throws InputError "OPTION PATH: why" (exit 2). "-" and "" pass.
void requireWritableOutput(const std::string& path, const std::string& option, bool folder);

/// Reads a whole file ("-": standard input). Throws InputError naming the path when it
/// cannot be read.
std::string readFile(const std::string& path);

}  // namespace headstart
