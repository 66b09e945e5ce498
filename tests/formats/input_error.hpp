#pragma once
/// \file input_error.hpp
/// Test helper of the formats and io tests: the message of the InputError a call throws.

#include <functional>
#include <string>

#include "core/error.hpp"

namespace ffibvs::test {

/// The message of the InputError `f` throws ("" if it throws none).
inline std::string input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace ffibvs::test
