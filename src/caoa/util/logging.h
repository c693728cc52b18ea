// glog-style logging: LOG(INFO) << ...; VLOG(1) << ...
#pragma once

#include <glog/logging.h>

namespace caoa {
// Initialises glog to log to stderr (no log files), once per process.
void InitLogging(const char* program_name);
}  // namespace caoa
