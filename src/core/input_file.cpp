#include "scantour/core/input_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace scantour {
namespace {

std::string kind_of(const std::string& what) {
  return what.empty() ? std::string("file") : what;
}

}  // namespace

Status check_input_file(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  const std::string kind = kind_of(what);
  if (path.empty()) return Status::Io("an empty path was given for the " + kind);
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec && st.type() != fs::file_type::not_found)
    return Status::Io(path + ": cannot open the " + kind + " (" + ec.message() + ")");
  switch (st.type()) {
    case fs::file_type::regular:
      break;
    case fs::file_type::not_found:
      return Status::Io(path + ": cannot open the " + kind + " (no such file)");
    case fs::file_type::directory:
      return Status::Io(path + ": is a folder, not a " + kind);
    case fs::file_type::fifo:
      return Status::Io(path + ": is a FIFO (named pipe), not a regular " + kind +
                        "; scantour reads inputs from regular files only");
    case fs::file_type::socket:
      return Status::Io(path + ": is a socket, not a regular " + kind);
    case fs::file_type::block:
    case fs::file_type::character:
      return Status::Io(path + ": is a device, not a regular " + kind);
    default:
      return Status::Io(path + ": is not a regular " + kind);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return Status::Io(path + ": cannot open the " + kind + " (" + std::strerror(errno) + ")");
  return Status::Ok();
}

Result<std::string> read_input_file(const std::string& path, const std::string& what) {
  if (auto s = check_input_file(path, what); !s.ok()) return s;
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return Status::Io(path + ": cannot open the " + kind_of(what) + " (" + std::strerror(errno) +
                      ")");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) return Status::Io(path + ": cannot read the size of the " + kind_of(what));
  in.seekg(0, std::ios::beg);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (size > 0 && !in.read(bytes.data(), size))
    return Status::Io(path + ": reading the " + kind_of(what) + " stopped after " +
                      std::to_string(in.gcount()) + " of " + std::to_string(size) + " bytes");
  return bytes;
}

}  // namespace scantour
