// The settings that the runtime's NetworkConfig and ObservationConfig share,
// under the same names, with the schema's Architecture and Observation tables
// (model.fbs): the one list that the model writer (model_io) and the loader
// (runtime/src/model.cc) both expand, so that a setting cannot be written
// without being read, or read without being written. Each list takes a macro
// X(field). Fields that need a conversion (utility_rule, an enum) or exist on
// one side only (sensor_range, the cell encoding) are handled beside them.
#ifndef ARIADNE_SCHEMA_CONFIG_FIELDS_H_
#define ARIADNE_SCHEMA_CONFIG_FIELDS_H_

#define ARIADNE_ARCHITECTURE_FIELDS(X) \
  X(input_dim)                         \
  X(embedding_dim)                     \
  X(heads)                             \
  X(encoder_layers)                    \
  X(decoder_layers)                    \
  X(feed_forward_dim)                  \
  X(k)                                 \
  X(max_nodes)                         \
  X(tanh_clip)

#define ARIADNE_OBSERVATION_FIELDS(X) \
  X(map_width)                        \
  X(map_height)                       \
  X(frontier_downsample)              \
  X(frontier_min_unknown)             \
  X(frontier_max_unknown)             \
  X(lattice_cols)                     \
  X(lattice_rows)                     \
  X(k)                                \
  X(max_nodes)                        \
  X(utility_range)                    \
  X(utility_update_radius)            \
  X(utility_update_range)             \
  X(utility_zero_threshold)           \
  X(coord_scale)                      \
  X(utility_scale)                    \
  X(lattice_spacing)                  \
  X(robot_relative_coords)            \
  X(policy_window)                    \
  X(key_cluster_cells)                \
  X(max_policy_nodes)

#endif  // ARIADNE_SCHEMA_CONFIG_FIELDS_H_
