#include "infermod/base/progress.h"

#include "infermod/base/error.h"

namespace infermod {

void Progress::step(double fraction, const std::string& message) {
  report(fraction, message);
  if (cancelled()) throw Cancelled();
}

Progress& no_progress() {
  static Progress silent;
  return silent;
}

}  // namespace infermod
