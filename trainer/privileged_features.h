// Ground-truth node features for the critic only: the privileged critic of the
// ARiADNE follow-up (Cao et al., RAL 2024), whose critic sees what the
// simulator knows and the robot does not, so that its value of a state need
// not guess how much is left to explore. The policy never sees them, and the
// runtime never computes them.
#ifndef ARIADNE_TRAINER_PRIVILEGED_FEATURES_H_
#define ARIADNE_TRAINER_PRIVILEGED_FEATURES_H_

#include <vector>

#include "ariadne/sim/episode.h"

namespace ariadne::trainer {

inline constexpr int kPrivilegedFeatureDim = 2;

// For every node of `episode`'s observation, in node order, appended to *out
// (node_count x kPrivilegedFeatureDim): (0) the cells free in the true map
// and still unknown to the robot within the node's utility range (a square of
// side 2 utility_range + 1, no line of sight), / 1000; (1) all such cells of
// the map, / 10000, the same for every node: the exploration left.
void AppendPrivilegedFeatures(const sim::Episode& episode, std::vector<float>* out);

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_PRIVILEGED_FEATURES_H_
