#pragma once
/// \file file_kind.hpp
/// The one wording of "this path is not a file you can read" (docs/verbs.md, "Messages"): a
/// directory, a FIFO or a device given as an input file is named as such, before it is opened
/// (a FIFO would block the read, /dev/zero would never end), and a UTF-8 byte order mark is
/// named as a BOM.

#include <filesystem>
#include <string>
#include <string_view>

namespace ffibvs::file_kind {

/// What the existing path is: "a file", "a directory", "a FIFO (named pipe)", "a character
/// device", "a block device", "a socket", or "not a regular file".
inline std::string name(const std::filesystem::file_status& st) {
  namespace fs = std::filesystem;
  switch (st.type()) {
    case fs::file_type::regular: return "a file";
    case fs::file_type::directory: return "a directory";
    case fs::file_type::fifo: return "a FIFO (named pipe)";
    case fs::file_type::character: return "a character device";
    case fs::file_type::block: return "a block device";
    case fs::file_type::socket: return "a socket";
    default: return "not a regular file";
  }
}

/// "" when `p` is a regular file (or a link to one); else "no such <what>" or "is a directory,
/// not a <what>", ... (`what`: "config file", "CSV file").
inline std::string problem(const std::filesystem::path& p, std::string_view what) {
  std::error_code ec;
  const auto st = std::filesystem::status(p, ec);
  if (std::filesystem::is_regular_file(st)) return {};
  if (!std::filesystem::exists(st)) return "no such " + std::string(what);
  return "is " + name(st) + ", not a " + std::string(what);
}

/// True when text starts with the UTF-8 byte order mark EF BB BF.
inline bool starts_with_bom(std::string_view text) { return text.substr(0, 3) == "\xEF\xBB\xBF"; }

/// What a file that starts with a BOM is told (after its "file:1: ").
inline constexpr const char* kBomProblem =
    "starts with a UTF-8 byte order mark (BOM); save the file as UTF-8 without a BOM";

}  // namespace ffibvs::file_kind
