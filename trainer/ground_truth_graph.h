// The ground-truth critic's graph (Cao et al., RAL 2024: the large-scale
// follow-up of ARiADNE and its successors): the critics see the graph built
// on the true map, with every viewpoint of its free space and edges checked
// against the truth, while the policy sees only the observation. A node's
// features are its position from the robot (as the policy's), the observed
// utility where the observation has the node and -1 where it does not yet,
// and whether its cell is still unknown to the robot (1) or known (0).
//
// So that the critics' Q values are over the policy's actions, the robot's
// node lists the policy's actions (the current node's neighbour list in the
// graph the policy sees), each as the node at its position; and the graph's
// node 0 is the node of the policy graph's node 0 (a key-node view's node 0
// is not the start once the start is outside its window), so that both
// networks mask the same actions (trainable_network.h: the published quirk
// masks entries equal to local node 0).
#ifndef ARIADNE_TRAINER_GROUND_TRUTH_GRAPH_H_
#define ARIADNE_TRAINER_GROUND_TRUTH_GRAPH_H_

#include <string>
#include <vector>

#include "ariadne/observation_builder.h"
#include "ariadne/planning/key_node_graph.h"
#include "ariadne/sim/episode.h"
#include "trainer/episode_record.h"

namespace ariadne::trainer {

class GroundTruthGraph {
 public:
  // The graph of `truth` in `config` (an episode's observation): the
  // observation builder run on the true map as if it were all known.
  bool Build(const sim::GroundTruth& truth, const ObservationConfig& config, std::string* error);
  int node_count() const { return builder_.node_count(); }

  // The critics' graph of `episode`'s state. `view`: the policy's key-node
  // view of it, built (null: the policy sees the observation itself). False
  // with a message when a node the policy sees is not in the truth's graph,
  // which an episode on this graph's map cannot make.
  bool CriticGraph(const sim::Episode& episode, const planning::KeyNodeGraph* view,
                   GraphRecord* out, std::string* error) const;

 private:
  ObservationBuilder builder_;
};

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_GROUND_TRUTH_GRAPH_H_
