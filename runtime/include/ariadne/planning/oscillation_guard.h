// A deployment guard against the failure robots report most of learned and
// greedy exploration planners: moving back and forth (A-B-A-B, or a short
// cycle) without learning anything. Fixed memory, no allocation.
//
// Once per decision the planner calls Observe() with the robot's position and
// the observation's total utility (frontier cells its viewpoints still see),
// then asks ClosesEmptyCycle() about the target it chose: true when the robot
// stood at that target within the last `window` decisions and the total
// utility is what it was then, so the move would repeat a state with no new
// information. The planner then enters fallback and plans with a classical
// planner (the nearest frontier, planning/guarded_graph_planner.h) until the
// total utility changes.
#ifndef ARIADNE_PLANNING_OSCILLATION_GUARD_H_
#define ARIADNE_PLANNING_OSCILLATION_GUARD_H_

#include <cstdint>

#include "ariadne/geometry.h"

namespace ariadne::planning {

class OscillationGuard {
 public:
  static constexpr int kMaxWindow = 16;
  static constexpr int kDefaultWindow = 6;

  // `window`: decisions looked back, clamped to [2, kMaxWindow].
  explicit OscillationGuard(int window = kDefaultWindow);

  // Forgets the history (a new exploration).
  void Reset();
  // Records the state of this decision; leaves fallback once the total
  // utility differs from the one at which fallback began.
  void Observe(Point robot, int64_t total_utility);
  // True when moving to `target` would close a cycle with no new information
  // (see above). Call after Observe() of the same decision.
  bool ClosesEmptyCycle(Point target) const;

  void EnterFallback();
  bool in_fallback() const { return in_fallback_; }
  // Decisions taken in fallback since Reset(), and how often it began.
  int fallback_decisions() const { return fallback_decisions_; }
  int fallback_entries() const { return fallback_entries_; }

 private:
  struct Entry {
    Point robot;
    int64_t total_utility = 0;
  };
  int window_;
  Entry history_[kMaxWindow + 1];  // Ring: the current decision and `window_` before it.
  int count_ = 0;                  // Entries recorded since Reset().
  int next_ = 0;
  bool in_fallback_ = false;
  int64_t fallback_utility_ = 0;
  int fallback_decisions_ = 0;
  int fallback_entries_ = 0;
};

}  // namespace ariadne::planning

#endif  // ARIADNE_PLANNING_OSCILLATION_GUARD_H_
