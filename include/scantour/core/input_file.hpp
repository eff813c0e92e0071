#pragma once
// Opening what the user names as an input: every reader of scantour (clouds, .bt octrees,
// scenarios, tour instances) comes through here, so that a folder, a FIFO, a device or a path
// that cannot be opened gets one clear error naming it instead of a hang or a bad_alloc.

#include <string>

#include "scantour/core/status.hpp"

namespace scantour {

/// Ok when `path` names a regular file (symbolic links followed) that can be opened for
/// reading. Otherwise an I/O error "PATH: WHAT" that says what the path is instead: missing, a
/// folder, a FIFO, a socket, a device, or why opening failed (the system's reason). `what`
/// names the kind of file in the message ("the scenario file"); empty: "file".
/// It does not read the file; a file replaced between this check and its reading is not caught.
Status check_input_file(const std::string& path, const std::string& what = "");

/// The whole content of a regular file after check_input_file; an I/O error when the read
/// stops early.
Result<std::string> read_input_file(const std::string& path, const std::string& what = "");

}  // namespace scantour
