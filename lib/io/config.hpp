#pragma once
/// \file config.hpp
/// A TOML configuration file read once into plain structs: typed getters with defaults, every
/// key that was read remembered, unknown keys and wrong types reported with file and line.
///
/// Errors are ffibvs::ConfigError with messages of the form
/// `configs/x.toml:12: ibvs.level1.lambda = -1: allowed (0, inf)`.

#include <filesystem>
#include <functional>
#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/error.hpp"

namespace ffibvs::io {

/// A configuration error: file, line (when known), key and what was wrong.
class ConfigError : public InputError {
 public:
  explicit ConfigError(const std::string& what) : InputError(what) {}
};

/// A parsed TOML document plus the set of keys read so far. Keys are dotted paths
/// ("estimator.gps.q_psd"); an element of an array of tables is "pad.tags[3].id".
class Config {
 public:
  /// Parses a file. Throws ConfigError for a missing file or a TOML syntax error (with line).
  /// A top-level `base = "other.toml"` (a path relative to this file) loads that file first and
  /// lays this one over it: tables merge key by key, any other value (arrays included) replaces
  /// the base's. `base = ["a.toml", "b.toml"]` lays b over a, then this file over both. Bases may
  /// chain (at most 8 deep; a cycle is an error). `overlays` are laid over the result in order
  /// (e.g. a stack over a fault config: `ffibvs faults --stack`). Messages name the file a key
  /// came from (docs/config.md, "Inheriting a config").
  static Config load(const std::filesystem::path& file, const std::vector<std::filesystem::path>& overlays = {});
  /// Parses text; `source_name` stands for the file name in messages.
  static Config parse(std::string_view text, std::string source_name);

  bool has(std::string_view key) const;
  double number(std::string_view key, double fallback) const;
  int integer(std::string_view key, int fallback) const;
  bool boolean(std::string_view key, bool fallback) const;
  std::string string(std::string_view key, std::string fallback) const;
  std::vector<double> numbers(std::string_view key, std::vector<double> fallback) const;
  /// Number of elements of an array (of tables or values) at key; 0 when absent.
  std::size_t array_size(std::string_view key) const;
  /// Marks a whole table as known: none of the keys under it is reported as unknown.
  void touch(std::string_view key) const;

  /// A string chosen among names; an unknown name is an error listing the allowed ones.
  template <class Enum>
  Enum choice(std::string_view key, Enum fallback,
              std::initializer_list<std::pair<const char*, Enum>> names) const {
    if (!has(key)) return fallback;
    const std::string s = string(key, "");
    std::string allowed;
    for (const auto& [n, e] : names) {
      if (s == n) return e;
      allowed += allowed.empty() ? "" : ", ";
      allowed += n;
    }
    fail(key, "\"" + s + "\": allowed one of " + allowed);
  }

  /// Throws ConfigError naming every key in the file that no getter read.
  void reject_unknown() const;

  /// Runs f (typically a validate() call); an InvalidParameter it throws becomes a ConfigError
  /// with the file and the line of the offending key.
  void validated(const std::function<void()>& f) const;

  /// "file:line" of key (or just "file" when the key is absent).
  std::string where(std::string_view key) const;
  const std::string& source_name() const;
  /// The document as TOML text: the file's own text, or, when it has a `base`, the merged
  /// document (what was read, self-contained, e.g. for a dataset's meta.json).
  const std::string& text() const;

  /// Throws ConfigError "<where(key)>: <key> = <what>".
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;

  Config(const Config&) = default;
  Config& operator=(const Config&) = default;
  ~Config();

 private:
  struct Impl;
  explicit Config(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;
};

}  // namespace ffibvs::io
