#include "vision/aruco.hpp"

#include <array>
#include <utility>

namespace ffibvs::vision {

namespace {
using cv::aruco::PREDEFINED_DICTIONARY_NAME;
constexpr std::array<std::pair<const char*, PREDEFINED_DICTIONARY_NAME>, 21> kDicts{{
    {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
    {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
    {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
    {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
    {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
    {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
    {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
    {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
    {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
    {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
    {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
    {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
    {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
    {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
    {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
    {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
    {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
    {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
    {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
    {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
    {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11},
}};
}  // namespace

std::string dictionary_names() {
  std::string s;
  for (const auto& d : kDicts) {
    if (!s.empty()) s += ", ";
    s += d.first;
  }
  return s;
}

cv::Ptr<cv::aruco::Dictionary> dictionary_from_name(std::string_view name, std::string_view key) {
  for (const auto& d : kDicts)
    if (name == d.first) return cv::aruco::getPredefinedDictionary(d.second);
  throw InvalidParameter(std::string(key), "\"" + std::string(name) + "\"",
                         "one of " + dictionary_names());
}

int marker_cells(const cv::aruco::Dictionary& dict) { return dict.markerSize + 2; }

void validate_pad_for_aruco(const pad::PadLayout& pad, std::string_view prefix) {
  pad.validate(prefix);
  const auto dict = dictionary_from_name(pad.dictionary, check::join_key(prefix, "dictionary"));
  const int n = dict->bytesList.rows;
  for (std::size_t i = 0; i < pad.tags.size(); ++i)
    check::closed(check::join_key(prefix, "tags[" + std::to_string(i) + "]"), "id", pad.tags[i].id,
                  0, n - 1);
}

}  // namespace ffibvs::vision
