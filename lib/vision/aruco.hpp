#pragma once
/// \file aruco.hpp
/// The OpenCV 4.6 aruco (contrib, "old" API) dictionaries by name, and checks that a pad layout
/// can be drawn and decoded with its dictionary.

#include <opencv2/aruco.hpp>
#include <string>
#include <string_view>

#include "pad/pad.hpp"

namespace ffibvs::vision {

/// The predefined dictionary called `name` ("DICT_4X4_50", ..., "DICT_APRILTAG_36h11").
/// Throws InvalidParameter(key, name, list of names) for an unknown name.
cv::Ptr<cv::aruco::Dictionary> dictionary_from_name(std::string_view name,
                                                     std::string_view key = "pad.dictionary");

/// Every accepted dictionary name, comma separated (for messages and --help).
std::string dictionary_names();

/// Cells along one side of a drawn marker of this dictionary: its bits plus one black border cell
/// on each side (markerBorderBits = 1, the only value the pad uses).
int marker_cells(const cv::aruco::Dictionary& dict);

/// The pad's layout validated (PadLayout::validate) and checked against its dictionary: the name
/// is known and every id is below the dictionary's size. Keys: prefix + ".dictionary",
/// prefix + ".tags[i].id".
void validate_pad_for_aruco(const pad::PadLayout& pad, std::string_view prefix = "pad");

}  // namespace ffibvs::vision
