#pragma once
/// \file config_read.hpp
/// Small helpers shared by the config readers (params_io.cpp, world_io.cpp): read a key into a
/// field, keeping the field's value (its default) when the key is absent. Not public API.

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "core/error.hpp"
#include "io/config.hpp"

namespace ffibvs::io::internal {

inline std::string k(std::string_view a, std::string_view b) { return check::join_key(a, b); }
inline void read(const Config& c, std::string_view key, double& v) { v = c.number(key, v); }
inline void read(const Config& c, std::string_view key, int& v) { v = c.integer(key, v); }
inline void read(const Config& c, std::string_view key, bool& v) { v = c.boolean(key, v); }

/// Reads an array of exactly N numbers into v (unchanged when the key is absent).
template <int N>
void read_vec(const Config& c, std::string_view key, Eigen::Matrix<double, N, 1>& v) {
  if (!c.has(key)) return;
  const auto a = c.numbers(key, {});
  if (a.size() != static_cast<std::size_t>(N))
    c.fail(key, std::to_string(a.size()) + " numbers: expected " + std::to_string(N));
  for (int i = 0; i < N; ++i) v[i] = a[static_cast<std::size_t>(i)];
}

}  // namespace ffibvs::io::internal
