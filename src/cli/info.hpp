// Human summaries of instances.
#pragma once

#include <string>

#include "headstart/world/instance.hpp"

namespace headstart::cli {

std::string describeInstance(const Instance& instance);

}  // namespace headstart::cli
