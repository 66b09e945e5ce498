#pragma once
/// \file output_dir.hpp
/// The output policy of every ffibvs verb that writes (docs/verbs.md, "Outputs"): one home for
/// the rules, so that no verb mixes old and new outputs, loses an earlier result or leaves a file
/// that looks finished after a failure.
///
///  - A directory output (OutputDir) belongs to one verb. Without `force` it must be absent or
///    empty (Exclusive), or, for a directory several outputs share (Shared: import's dataset,
///    faults' report directory), hold none of the files this run declares. Everything is checked
///    by open(), before the verb computes anything and before anything is written or removed.
///  - The verb's manifest `.ffibvs-<verb>.manifest` in the directory lists every entry (file or
///    sub-directory) the verb wrote there, one relative path a line. An entry is appended to it
///    *before* the entry is written, so an interrupted run leaves a manifest naming everything it
///    may have left, `.partial` temporaries included.
///  - begin() (the first write) with `force` removes the completion marker first, then every
///    entry of the earlier manifest and its `<entry>.partial`, and nothing else; other files in
///    the directory are kept.
///  - Files are written atomically (io::write_file_atomic); the completion
///    marker is written last by commit(). An output is complete exactly when its marker exists.
///  - Single-file outputs (OutputFiles: detect's CSV, pad's image and layout, bands' curves, the
///    demo's trace): every file is checked before any is written; an existing one is refused
///    without `force`; each is replaced atomically.
///
/// Errors are InputError (a bad output path is bad input: exit code 2), naming the path.

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ffibvs::io {

/// Writes `text` to `file` atomically: a temporary sibling "<file>.partial" renamed over the
/// target on success. Throws InputError naming the file when it cannot be opened or written.
void write_file_atomic(const std::filesystem::path& file, const std::string& text);

/// A directory output of one verb (see the file comment). Not copyable: one writer.
class OutputDir {
 public:
  enum class Sharing {
    Exclusive,  ///< the directory is this verb's: absent or empty unless `force`
    Shared,     ///< other outputs may be there: only the declared files must be absent
  };
  struct Spec {
    Spec(std::string verb_, std::string marker_, bool force_, Sharing sharing_ = Sharing::Exclusive,
         std::vector<std::string> files_ = {})
        : verb(std::move(verb_)), marker(std::move(marker_)), force(force_), sharing(sharing_),
          files(std::move(files_)) {}
    std::string verb;          ///< names the manifest: ".ffibvs-<verb>.manifest" (spaces -> '-')
    std::string marker;        ///< completion marker written by commit() (e.g. "summary.json"); "" none
    bool force = false;        ///< --force: replace this verb's earlier output
    Sharing sharing = Sharing::Exclusive;
    std::vector<std::string> files;  ///< Shared: the entries this run writes (checked by open())
  };

  /// Checks `dir` against the policy and reads the earlier manifest; writes and removes nothing.
  /// Throws InputError: the path exists and is not a directory; a non-empty directory (Exclusive)
  /// or a declared file that exists (Shared) without force; a manifest line that is not a plain
  /// relative path inside the directory.
  static OutputDir open(const std::filesystem::path& dir, Spec spec);

  /// Creates the directory and, with force, removes the marker, then the earlier manifest's
  /// entries (and their .partial temporaries), then starts the new manifest. Called by the first
  /// write()/add(); call it directly to clean before a long computation writes elsewhere.
  void begin();

  /// Writes `bytes` to dir/rel atomically, after recording rel in the manifest.
  void write(const std::filesystem::path& rel, const std::string& bytes);
  /// Writes a file several outputs of a Shared directory keep up to date together (import's
  /// import.json: the origin and clock every import of the dataset uses): atomically, but not
  /// in the manifest, so a --force rerun never removes it.
  void update(const std::filesystem::path& rel, const std::string& bytes);
  /// Records an entry another writer puts at dir/rel (a dataset directory built under
  /// "<rel>.partial" and renamed, a figure a script writes) and returns its full path. Removes a
  /// leftover "<rel>.partial".
  std::filesystem::path add(const std::filesystem::path& rel);
  /// Records an entry another writer has already put at dir/rel (a figure a plot script wrote
  /// and listed), leaving it as it is.
  void note(const std::filesystem::path& rel);
  /// Moves every entry of `built` (a directory another writer completed, e.g. a dataset built
  /// under its own ".partial" name) into the output, recording each; the marker, if `built` has
  /// one, moves last and completes the output. `built` is removed.
  void adopt(const std::filesystem::path& built);
  /// Writes the completion marker (spec.marker) with `bytes`, last. Without a marker: only
  /// checks that begin() ran.
  void commit(const std::string& bytes);

  const std::filesystem::path& path() const { return dir_; }
  /// The manifest's file name for a verb (".ffibvs-<verb>.manifest").
  static std::string manifest_name(std::string_view verb);

  OutputDir(OutputDir&&) = default;
  OutputDir& operator=(OutputDir&&) = default;
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

 private:
  OutputDir(std::filesystem::path dir, Spec spec) : dir_(std::move(dir)), spec_(std::move(spec)) {}
  void record(const std::filesystem::path& rel);
  std::filesystem::path dir_;
  Spec spec_;
  std::vector<std::string> previous_;  ///< entries of the earlier manifest
  std::vector<std::string> recorded_;  ///< entries of this run, in order
  bool begun_ = false;
};

/// Single-file outputs of one verb (see the file comment).
class OutputFiles {
 public:
  /// Checks every file (nothing is written): not a directory, not given twice, absent unless
  /// force; its parent directory is created by write() if missing. `what` names each file's
  /// option in messages (e.g. "--out"), in the same order (may be shorter: "" for the rest).
  static OutputFiles open(std::vector<std::filesystem::path> files, std::vector<std::string> what, bool force);
  /// Writes one of the opened files atomically.
  void write(const std::filesystem::path& file, const std::string& bytes) const;

 private:
  std::vector<std::filesystem::path> files_;
};

}  // namespace ffibvs::io
