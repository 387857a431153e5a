#include "ariadne/planning/oscillation_guard.h"

#include <algorithm>

namespace ariadne::planning {

OscillationGuard::OscillationGuard(int window) : window_(std::clamp(window, 2, kMaxWindow)) {}

void OscillationGuard::Reset() {
  count_ = next_ = 0;
  in_fallback_ = false;
  fallback_decisions_ = fallback_entries_ = 0;
}

void OscillationGuard::Observe(Point robot, int64_t total_utility) {
  constexpr int kSlots = kMaxWindow + 1;
  history_[next_] = {robot, total_utility};
  next_ = (next_ + 1) % kSlots;
  count_ = std::min(count_ + 1, kSlots);
  if (in_fallback_ && total_utility != fallback_utility_) in_fallback_ = false;
  if (in_fallback_) ++fallback_decisions_;
}

bool OscillationGuard::ClosesEmptyCycle(Point target) const {
  constexpr int kSlots = kMaxWindow + 1;
  if (count_ == 0) return false;
  const Entry& now = history_[(next_ + kSlots - 1) % kSlots];
  // Entries before the current decision, newest first.
  for (int back = 1; back <= window_ && back < count_; ++back) {
    const Entry& then = history_[(next_ + kSlots - 1 - back) % kSlots];
    if (then.robot == target) return then.total_utility == now.total_utility;
  }
  return false;
}

void OscillationGuard::EnterFallback() {
  if (in_fallback_ || count_ == 0) return;
  constexpr int kSlots = kMaxWindow + 1;
  in_fallback_ = true;
  fallback_utility_ = history_[(next_ + kSlots - 1) % kSlots].total_utility;
  ++fallback_entries_;
  ++fallback_decisions_;
}

}  // namespace ariadne::planning
