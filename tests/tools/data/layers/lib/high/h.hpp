#pragma once
#include "core/error.hpp"  // core comes first in both orders the tests use
