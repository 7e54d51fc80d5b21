#include "infermod/core/progress.h"

#include "infermod/core/error.h"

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
