#pragma once
/// \file error.hpp
/// Errors with context, and the validation helpers every parameter struct uses.
///
/// A parameter struct validates itself with `validate(prefix)`, naming each field by its full
/// config key (e.g. "ibvs.level1.lambda"), so the same message reaches a test, a config file or
/// a command line.

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace ffibvs {

/// A parameter value outside its allowed range: names the key, the value and the range.
class InvalidParameter : public std::invalid_argument {
 public:
  InvalidParameter(std::string key, std::string value, std::string allowed)
      : std::invalid_argument(key + " = " + value + ": allowed " + allowed),
        key_(std::move(key)), value_(std::move(value)), allowed_(std::move(allowed)) {}
  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& allowed() const { return allowed_; }

 private:
  std::string key_, value_, allowed_;
};

/// Bad input data (a file, a line, a field): the message carries all three.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

namespace check {

inline std::string join_key(std::string_view prefix, std::string_view name) {
  if (prefix.empty()) return std::string(name);
  std::string k(prefix);
  k += '.';
  k += name;
  return k;
}

inline std::string fmt(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

/// Requires lo < v < hi (open interval); NaN always fails. Use +-inf for an open end.
inline void open(std::string_view prefix, std::string_view name, double v, double lo, double hi) {
  if (!(v > lo && v < hi))
    throw InvalidParameter(join_key(prefix, name), fmt(v), "(" + fmt(lo) + ", " + fmt(hi) + ")");
}

/// Requires lo <= v <= hi (closed interval); NaN always fails.
inline void closed(std::string_view prefix, std::string_view name, double v, double lo,
                   double hi) {
  if (!(v >= lo && v <= hi))
    throw InvalidParameter(join_key(prefix, name), fmt(v), "[" + fmt(lo) + ", " + fmt(hi) + "]");
}

/// Requires v > 0 and finite.
inline void positive(std::string_view prefix, std::string_view name, double v) {
  open(prefix, name, v, 0.0, std::numeric_limits<double>::infinity());
}

/// Requires v >= 0 and finite.
inline void non_negative(std::string_view prefix, std::string_view name, double v) {
  if (!(v >= 0.0 && std::isfinite(v)))
    throw InvalidParameter(join_key(prefix, name), fmt(v), "[0, inf)");
}

/// Requires v finite (any sign).
inline void finite(std::string_view prefix, std::string_view name, double v) {
  if (!std::isfinite(v)) throw InvalidParameter(join_key(prefix, name), fmt(v), "a finite number");
}

}  // namespace check
}  // namespace ffibvs
