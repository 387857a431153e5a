// The small setting many runtime tests and the observation fuzzer share, with
// no test framework: a 64 x 16 map on a 9 x 2 lattice (x = 0, 8, 16, 24, 32,
// 39, 47, 55, 63; y = 0, 15) with k = 4, a utility range of 12 and room for
// the whole lattice and a start, and a tiny network for it.
#ifndef ARIADNE_TESTS_RUNTIME_CORRIDOR_SETTING_H_
#define ARIADNE_TESTS_RUNTIME_CORRIDOR_SETTING_H_

#include "ariadne/model.h"
#include "ariadne/observation_config.h"

namespace ariadne::testing {

inline ObservationConfig CorridorConfig() {
  ObservationConfig c;
  c.map_width = 64;
  c.map_height = 16;
  c.lattice_cols = 9;
  c.lattice_rows = 2;
  c.k = 4;
  c.max_nodes = 19;
  c.utility_range = 12;
  c.utility_update_range = 12;
  return c;
}

inline NetworkConfig CorridorNetwork() {
  NetworkConfig n;
  n.embedding_dim = 8;
  n.heads = 2;
  n.encoder_layers = 1;
  n.decoder_layers = 1;
  n.feed_forward_dim = 16;
  n.k = CorridorConfig().k;
  n.max_nodes = CorridorConfig().max_nodes;
  return n;
}

}  // namespace ariadne::testing

#endif  // ARIADNE_TESTS_RUNTIME_CORRIDOR_SETTING_H_
