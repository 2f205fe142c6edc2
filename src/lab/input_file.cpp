#include "lab/input_file.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

namespace bpm2d {

namespace {

std::string kind_of(std::filesystem::file_type t) {
  using std::filesystem::file_type;
  switch (t) {
    case file_type::directory: return "a directory";
    case file_type::fifo: return "a FIFO (named pipe)";
    case file_type::socket: return "a socket";
    case file_type::character: return "a character device";
    case file_type::block: return "a block device";
    default: return "not a regular file";
  }
}

}  // namespace

std::string read_input_file(const std::filesystem::path& path, std::string_view what, std::size_t max_bytes) {
  const std::string name = std::string(what) + " '" + path.string() + "'";
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (ec || st.type() == std::filesystem::file_type::not_found)
    throw InputError("cannot open " + name + ": no such file");
  // The type is checked before the file is opened: opening a FIFO for reading blocks until a
  // writer comes, which may be never.
  if (st.type() != std::filesystem::file_type::regular)
    throw InputError(name + " is " + kind_of(st.type()) + ", not a file");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(name + ": cannot read its size: " + ec.message());
  if (size > max_bytes)
    throw InputError(name + " is " + std::to_string(size) + " bytes, more than the " +
                     std::to_string(max_bytes) + " an input file may have: is it the right file?");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(name + ": cannot open it: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad() || (size > 0 && !text)) throw InputError(name + ": cannot read it");
  return text.str();
}

}  // namespace bpm2d
