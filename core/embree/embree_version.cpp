#include "core/embree/embree_version.h"

#include <embree3/rtcore_config.h>

namespace specula {

const char* embreeVersion() { return RTC_VERSION_STRING; }

}  // namespace specula
