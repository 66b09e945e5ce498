#pragma once
/// \file json_number.hpp
/// How ffibvs writes a floating-point number into JSON (scores.json, summary.json, report.json,
/// faults.json, import.json): the number, or null when it is NaN or infinite (JSON has neither).
/// Header-only; the including target links nlohmann_json.

#include <cmath>
#include <nlohmann/json.hpp>

namespace ffibvs::io {

/// v as a JSON number, or JSON null when v is not finite.
inline nlohmann::json json_number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace ffibvs::io
