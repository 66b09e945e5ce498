#include "formats/output_dir.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/file_kind.hpp"

namespace ffibvs::io {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kManifestHead = "# ffibvs ";

std::string partial_of(const fs::path& p) { return p.string() + ".partial"; }

/// A manifest entry must stay inside the directory: relative, no "..", not the manifest itself.
bool plain_relative(const std::string& e) {
  if (e.empty()) return false;
  const fs::path p(e);
  if (p.is_absolute() || p.has_root_name() || p.has_root_directory()) return false;
  for (const auto& part : p)
    if (part == ".." || part == ".") return false;
  return true;
}

/// Removes a file or a directory tree; InputError naming it when that fails.
void remove_entry(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
  if (ec) throw InputError(p.string() + ": cannot remove: " + ec.message());
}

/// write_file_atomic into a parent created if missing; on failure the .partial is removed and
/// InputError names the file.
void write_in_place(const fs::path& file, const std::string& bytes) {
  std::error_code ec;
  if (file.has_parent_path()) fs::create_directories(file.parent_path(), ec);
  try {
    write_file_atomic(file, bytes);
  } catch (const std::exception& e) {
    fs::remove(partial_of(file), ec);
    throw InputError(file.string() + ": cannot write: " + e.what());
  }
}

/// Refuses, before anything is computed, an output path that cannot be created because its
/// nearest existing ancestor is not a directory ("file/sub" under a regular file).
void check_creatable(const fs::path& path, const std::string& name) {
  std::error_code ec;
  for (fs::path a = path.parent_path(); !a.empty(); a = a.parent_path()) {
    const fs::file_status st = fs::status(a, ec);
    if (fs::exists(st)) {
      if (!fs::is_directory(st))
        throw InputError(name + ": cannot be created: " + a.string() + " is " + file_kind::name(st) +
                         ", not a directory");
      return;
    }
    if (a == a.parent_path()) return;  // the root
  }
}

void append_line(const fs::path& file, const std::string& line) {
  std::ofstream f(file, std::ios::binary | std::ios::app);
  if (!f) throw InputError(file.string() + ": cannot open for writing");
  f << line << '\n';  // one short write: a killed run leaves whole lines (a partial one is ignored)
  if (!f.flush()) throw InputError(file.string() + ": write failed");
}

}  // namespace

void write_file_atomic(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".partial";
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw InputError(tmp.string() + ": cannot open for writing");
    f << text;
    if (!f.flush()) throw InputError(tmp.string() + ": write failed");
  }
  fs::rename(tmp, file);
}

std::string OutputDir::manifest_name(std::string_view verb) {
  std::string v(verb);
  std::replace(v.begin(), v.end(), ' ', '-');
  return ".ffibvs-" + v + ".manifest";
}

OutputDir OutputDir::open(const fs::path& dir, Spec spec) {
  OutputDir o(dir, std::move(spec));
  const std::string d = dir.string();
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (!fs::exists(st)) {
    check_creatable(dir, d);
    return o;
  }
  if (!fs::is_directory(st))
    throw InputError(d + ": is " + file_kind::name(st) + ", not a directory (the output must be a directory)");
  const fs::path manifest = dir / manifest_name(o.spec_.verb);
  // Earlier entries of this verb: only whole lines, each a plain path inside the directory.
  if (fs::exists(manifest)) {
    std::ifstream in(manifest, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    const std::string s = text.str();
    std::size_t line_no = 0, at = 0;
    while (at < s.size()) {
      const std::size_t nl = s.find('\n', at);
      if (nl == std::string::npos) break;  // an interrupted last line: ignored
      const std::string e = s.substr(at, nl - at);
      at = nl + 1;
      ++line_no;
      if (e.rfind(kManifestHead, 0) == 0 || e.empty()) continue;
      if (!plain_relative(e))
        throw InputError(manifest.string() + ":" + std::to_string(line_no) + ": \"" + e +
                         "\": not a path inside the directory; refusing to use this manifest");
      if (std::find(o.previous_.begin(), o.previous_.end(), e) == o.previous_.end()) o.previous_.push_back(e);
    }
  }
  if (o.spec_.force) return o;
  if (o.spec_.sharing == Sharing::Exclusive) {
    if (!fs::is_empty(dir, ec))
      throw InputError(d + ": not empty" +
                       (fs::exists(manifest) ? std::string(" (holds an earlier ") + o.spec_.verb + " output)" : "") +
                       "; use --force to replace what ffibvs " + o.spec_.verb + " wrote there, or another --out");
  } else {
    for (const std::string& f : o.spec_.files)
      if (fs::exists(fs::symlink_status(dir / f)))
        throw InputError((dir / f).string() + ": exists; use --force to replace it, or another --out");
  }
  return o;
}

void OutputDir::begin() {
  if (begun_) return;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (!fs::is_directory(dir_)) throw InputError(dir_.string() + ": cannot create the directory: " + ec.message());
  const fs::path manifest = dir_ / manifest_name(spec_.verb);
  if (spec_.force) {
    // The marker first: from here on the directory never looks complete with mixed files.
    if (!spec_.marker.empty()) remove_entry(dir_ / spec_.marker);
    const fs::path root = fs::canonical(dir_);
    for (const std::string& e : previous_) {
      // Never through a symbolic link out of the directory ("link/x" with link -> /etc).
      const fs::path parent = fs::weakly_canonical(dir_ / fs::path(e).parent_path());
      if (std::mismatch(root.begin(), root.end(), parent.begin(), parent.end()).first != root.end())
        throw InputError((dir_ / manifest_name(spec_.verb)).string() + ": \"" + e +
                         "\" leads out of the directory; refusing to remove it");
      remove_entry(dir_ / e);
      remove_entry(partial_of(dir_ / e));
      // The sub-directories it made ("log/replay.csv"), once empty.
      for (fs::path p = fs::path(e).parent_path(); !p.empty(); p = p.parent_path()) {
        std::error_code ec;
        if (!fs::is_directory(dir_ / p) || !fs::is_empty(dir_ / p, ec)) break;
        fs::remove(dir_ / p, ec);
      }
    }
    // Shared: the declared entries are replaced (an earlier output without a manifest).
    for (const std::string& f : spec_.files) remove_entry(partial_of(dir_ / f));
  }
  std::ofstream m(manifest, std::ios::binary | std::ios::trunc);
  m << kManifestHead << spec_.verb << ": the files it wrote here (docs/verbs.md)\n";
  if (!m.flush()) throw InputError(manifest.string() + ": cannot write");
  begun_ = true;
  if (!spec_.marker.empty()) record(spec_.marker);
}

void OutputDir::record(const fs::path& rel) {
  const std::string e = rel.lexically_normal().generic_string();
  if (!plain_relative(e)) throw std::logic_error("OutputDir: \"" + e + "\" is not a path inside the directory");
  if (std::find(recorded_.begin(), recorded_.end(), e) != recorded_.end()) return;
  append_line(dir_ / manifest_name(spec_.verb), e);
  recorded_.push_back(e);
}

void OutputDir::write(const fs::path& rel, const std::string& bytes) {
  begin();
  record(rel);
  update(rel, bytes);
}

void OutputDir::update(const fs::path& rel, const std::string& bytes) {
  begin();
  const fs::path file = dir_ / rel;
  write_in_place(file, bytes);
}

fs::path OutputDir::add(const fs::path& rel) {
  begin();
  record(rel);
  if (spec_.force) remove_entry(dir_ / rel);  // replaced, as write() replaces a file
  remove_entry(partial_of(dir_ / rel));
  return dir_ / rel;
}

void OutputDir::note(const fs::path& rel) {
  begin();
  record(rel);
}

void OutputDir::adopt(const fs::path& built) {
  begin();
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(built)) entries.push_back(e.path().filename());
  std::sort(entries.begin(), entries.end());
  const auto marker_last = std::stable_partition(entries.begin(), entries.end(),
                                                 [&](const fs::path& p) { return p != spec_.marker; });
  (void)marker_last;
  for (const fs::path& e : entries) {
    record(e);
    const fs::path to = dir_ / e;
    if (spec_.force) remove_entry(to);
    std::error_code ec;
    fs::rename(built / e, to, ec);
    if (ec) throw InputError(to.string() + ": cannot move into place: " + ec.message());
  }
  remove_entry(built);
}

void OutputDir::commit(const std::string& bytes) {
  begin();
  if (!spec_.marker.empty()) write(spec_.marker, bytes);
}

OutputFiles OutputFiles::open(std::vector<fs::path> files, std::vector<std::string> what, bool force) {
  OutputFiles o;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const fs::path& f = files[i];
    const std::string name = i < what.size() && !what[i].empty() ? what[i] + " " + f.string() : f.string();
    if (f.empty() || f.filename().empty()) throw InputError(name + ": not a file name");
    for (std::size_t j = 0; j < i; ++j)
      if (fs::weakly_canonical(files[j]) == fs::weakly_canonical(f))
        throw InputError(name + ": the same file as " + files[j].string());
    std::error_code ec;
    const fs::file_status st = fs::status(f, ec);
    if (fs::is_directory(st)) throw InputError(name + ": is a directory, not a file");
    if (fs::exists(st) && !fs::is_regular_file(st)) throw InputError(name + ": is " + file_kind::name(st) + ", not a file");
    if (fs::exists(st) && !force) throw InputError(name + ": exists; use --force to replace it");
    check_creatable(f, name);
  }
  o.files_ = std::move(files);
  return o;
}

void OutputFiles::write(const fs::path& file, const std::string& bytes) const {
  if (std::find(files_.begin(), files_.end(), file) == files_.end())
    throw std::logic_error("OutputFiles: " + file.string() + " was not opened");
  write_in_place(file, bytes);
}

}  // namespace ffibvs::io
