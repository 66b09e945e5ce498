#include "io/config.hpp"

#include <algorithm>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "core/file_kind.hpp"

namespace ffibvs::io {

struct Config::Impl {
  toml::table root;
  std::string source;
  std::string text;
  mutable std::set<std::string, std::less<>> used;
};

namespace {

// Splits "a.b[2].c" into a toml path; toml++ understands this syntax directly.
toml::node_view<const toml::node> lookup(const toml::table& root, std::string_view key) {
  return root.at_path(key);
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date/time";
  }
}

/// "file:line" of a node: the file it was parsed from (a base file for an inherited key).
std::string location(const toml::node& n, const std::string& fallback_file) {
  const auto& src = n.source();
  const std::string file = src.path && !src.path->empty() ? *src.path : fallback_file;
  return file + ":" + std::to_string(src.begin.line);
}

void collect_leaves(const toml::node& n, const std::string& path, const std::string& file,
                    std::vector<std::pair<std::string, std::string>>& out) {
  if (const auto* t = n.as_table()) {
    if (t->empty() && !path.empty()) out.emplace_back(path, location(n, file));
    for (const auto& [k, v] : *t)
      collect_leaves(v, path.empty() ? std::string(k.str()) : path + "." + std::string(k.str()), file, out);
  } else if (const auto* a = n.as_array(); a && !a->empty() && a->front().is_table()) {
    for (std::size_t i = 0; i < a->size(); ++i)
      collect_leaves(*a->get(i), path + "[" + std::to_string(i) + "]", file, out);
  } else {
    out.emplace_back(path, location(n, file));
  }
}

std::string slurp(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  if (!in && !in.eof()) throw ConfigError(file.string() + ": cannot read the config file");
  return s.str();
}

toml::table parse_toml(const std::string& text, const std::string& source) {
  if (file_kind::starts_with_bom(text)) throw ConfigError(source + ":1: " + file_kind::kBomProblem);
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw ConfigError(source + ":" + std::to_string(e.source().begin.line) +
                      ": TOML syntax error: " + std::string(e.description()));
  }
}

/// Lays `over` onto `base`: tables merge key by key, anything else replaces. Nodes are moved,
/// not copied: a toml++ copy drops the node's source (file and line), which messages need.
void overlay(toml::table& base, toml::table&& over) {
  for (auto&& [k, v] : over) {
    toml::table* bt = base[k].as_table();
    if (toml::table* ot = v.as_table(); ot && bt) {
      overlay(*bt, std::move(*ot));
    } else {
      base.insert_or_assign(k, std::move(v));
    }
  }
}

constexpr int kMaxBaseDepth = 8;

/// Parses `file` and, recursively, its `base` chain (chain: the files being loaded, outermost
/// first, for cycle detection). Returns the merged table without any `base` key.
toml::table load_merged(const std::filesystem::path& file, std::vector<std::filesystem::path>& chain,
                        std::string* own_text = nullptr, bool* had_base = nullptr) {
  std::error_code ec;
  if (const std::string what = file_kind::problem(file, "config file"); !what.empty()) {
    if (chain.empty()) throw ConfigError(file.string() + ": " + what);
    throw ConfigError(chain.back().string() + ": base = \"" + file.string() + "\": " + what);
  }
  const std::filesystem::path canonical = std::filesystem::weakly_canonical(file, ec);
  for (const auto& c : chain)
    if (std::filesystem::weakly_canonical(c, ec) == canonical)
      throw ConfigError(chain.back().string() + ": base = \"" + file.string() + "\": a cycle of base files");
  if (static_cast<int>(chain.size()) >= kMaxBaseDepth)
    throw ConfigError(chain.back().string() + ": base files nested deeper than " + std::to_string(kMaxBaseDepth));
  std::string text = slurp(file);
  toml::table t = parse_toml(text, file.string());
  if (own_text) *own_text = std::move(text);
  const toml::node* b = t.get("base");
  if (had_base) *had_base = b != nullptr;
  if (!b) return t;
  // base = "a.toml" or base = ["a.toml", "b.toml", ...]: each laid over the one before.
  std::vector<std::string> names;
  if (const auto* name = b->as_string()) {
    names.push_back(name->get());
  } else if (const auto* list = b->as_array()) {
    for (const toml::node& e : *list) {
      if (const auto* n = e.as_string()) names.push_back(n->get());
      else names.emplace_back();
    }
  }
  const bool bad = names.empty() || std::any_of(names.begin(), names.end(), [](const auto& n) { return n.empty(); });
  if (bad)
    throw ConfigError(location(*b, file.string()) +
                      ": base = must be the path of a config file or a non-empty list of them (strings)");
  chain.push_back(file);
  toml::table merged = load_merged(file.parent_path() / names.front(), chain);
  for (std::size_t i = 1; i < names.size(); ++i) overlay(merged, load_merged(file.parent_path() / names[i], chain));
  chain.pop_back();
  t.erase("base");
  overlay(merged, std::move(t));
  return merged;
}

}  // namespace

Config::Config(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
Config::~Config() = default;

Config Config::load(const std::filesystem::path& file, const std::vector<std::filesystem::path>& overlays) {
  auto impl = std::make_shared<Impl>();
  impl->source = file.string();
  std::vector<std::filesystem::path> chain;
  std::string own;
  bool had_base = false;
  impl->root = load_merged(file, chain, &own, &had_base);
  for (const auto& o : overlays) {
    overlay(impl->root, load_merged(o, chain));
    had_base = true;
  }
  if (had_base) {
    std::ostringstream s;
    s << "# " << impl->source << " merged with its base files (ffibvs Config::load)\n"
      << toml::toml_formatter{impl->root} << "\n";
    impl->text = s.str();
  } else {
    impl->text = own;
  }
  return Config(std::move(impl));
}

Config Config::parse(std::string_view text, std::string source_name) {
  auto impl = std::make_shared<Impl>();
  impl->source = std::move(source_name);
  impl->text = std::string(text);
  impl->root = parse_toml(impl->text, impl->source);
  return Config(std::move(impl));
}

const std::string& Config::source_name() const { return impl_->source; }
const std::string& Config::text() const { return impl_->text; }

std::string Config::where(std::string_view key) const {
  const auto n = lookup(impl_->root, key);
  if (!n) return impl_->source;
  return location(*n.node(), impl_->source);
}

void Config::fail(std::string_view key, const std::string& what) const {
  throw ConfigError(where(key) + ": " + std::string(key) + " = " + what);
}

bool Config::has(std::string_view key) const {
  const bool h = static_cast<bool>(lookup(impl_->root, key));
  if (h) impl_->used.emplace(key);
  return h;
}

void Config::touch(std::string_view key) const { impl_->used.emplace(std::string(key) + ".*"); }

double Config::number(std::string_view key, double fallback) const {
  const auto n = lookup(impl_->root, key);
  if (!n) return fallback;
  impl_->used.emplace(key);
  if (const auto v = n.value_exact<double>()) return *v;
  if (const auto v = n.value_exact<int64_t>()) return static_cast<double>(*v);
  fail(key, type_name(*n.node()) + ": expected a number");
}

int Config::integer(std::string_view key, int fallback) const {
  const auto n = lookup(impl_->root, key);
  if (!n) return fallback;
  impl_->used.emplace(key);
  if (const auto v = n.value_exact<int64_t>()) {
    if (*v < INT32_MIN || *v > INT32_MAX) fail(key, std::to_string(*v) + ": out of integer range");
    return static_cast<int>(*v);
  }
  fail(key, type_name(*n.node()) + ": expected an integer");
}

bool Config::boolean(std::string_view key, bool fallback) const {
  const auto n = lookup(impl_->root, key);
  if (!n) return fallback;
  impl_->used.emplace(key);
  if (const auto v = n.value_exact<bool>()) return *v;
  fail(key, type_name(*n.node()) + ": expected true or false");
}

std::string Config::string(std::string_view key, std::string fallback) const {
  const auto n = lookup(impl_->root, key);
  if (!n) return fallback;
  impl_->used.emplace(key);
  if (const auto v = n.value_exact<std::string>()) return *v;
  fail(key, type_name(*n.node()) + ": expected a string");
}

std::vector<double> Config::numbers(std::string_view key, std::vector<double> fallback) const {
  const auto n = lookup(impl_->root, key);
  if (!n) return fallback;
  impl_->used.emplace(key);
  const auto* a = n.as_array();
  if (!a) fail(key, type_name(*n.node()) + ": expected an array of numbers");
  std::vector<double> out;
  out.reserve(a->size());
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    if (const auto v = e.value_exact<double>()) out.push_back(*v);
    else if (const auto w = e.value_exact<int64_t>()) out.push_back(static_cast<double>(*w));
    else fail(key, "element " + std::to_string(i) + " is " + type_name(e) + ": expected a number");
  }
  return out;
}

std::size_t Config::array_size(std::string_view key) const {
  const auto n = lookup(impl_->root, key);
  if (!n) return 0;
  impl_->used.emplace(key);
  const auto* a = n.as_array();
  if (!a) fail(key, type_name(*n.node()) + ": expected an array");
  return a->size();
}

void Config::reject_unknown() const {
  std::vector<std::pair<std::string, std::string>> leaves;
  collect_leaves(impl_->root, "", impl_->source, leaves);
  const auto known = [&](std::string p) {
    if (impl_->used.count(p)) return true;
    // A table marked whole by touch() covers everything under it.
    for (auto cut = p.find_last_of(".["); cut != std::string::npos; cut = p.find_last_of(".[")) {
      p.resize(cut);
      if (impl_->used.count(p + ".*")) return true;
    }
    return false;
  };
  std::ostringstream msg;
  int unknown = 0;
  for (const auto& [path, line] : leaves)
    if (!known(path))
      msg << (unknown++ ? "\n" : "") << line << ": unknown key " << path;
  if (unknown) throw ConfigError(msg.str());
}

void Config::validated(const std::function<void()>& f) const {
  try {
    f();
  } catch (const InvalidParameter& e) {
    throw ConfigError(where(e.key()) + ": " + e.what());
  }
}

}  // namespace ffibvs::io
