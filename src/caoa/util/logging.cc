#include "caoa/util/logging.h"

#include <mutex>

namespace caoa {

void InitLogging(const char* program_name) {
  static std::once_flag once;
  std::call_once(once, [program_name]() {
    FLAGS_logtostderr = true;
    FLAGS_colorlogtostderr = false;
    google::InitGoogleLogging(program_name);
  });
}

}  // namespace caoa
