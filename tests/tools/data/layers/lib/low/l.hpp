#pragma once
// A lower module reaching up into a higher one: the violation check_layers.cmake must report.
#include "core/error.hpp"
#include "high/h.hpp"
