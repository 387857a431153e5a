// The bytes that travel between the learner and its collectors
// (trainer/collection.fbs): episodes one way, policy snapshots the other.
// Decoding verifies the flatbuffer, then every invariant the replay buffer
// and the networks rely on (sizes, node indices, actions, finite numbers), so
// that a malformed, truncated, oversized or foreign message is refused with
// a reason before anything reads it.
#ifndef ARIADNE_TRAINER_COLLECTION_MESSAGES_H_
#define ARIADNE_TRAINER_COLLECTION_MESSAGES_H_

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "trainer/episode_record.h"
#include "trainer/remote_collection.h"
#include "trainer/train_config.h"

namespace ariadne::trainer {

// Bumped whenever a message's meaning changes.
inline constexpr uint32_t kCollectionFormat = 1;

// FNV-1a of the config's JSON and the format: runs that may exchange
// messages have equal fingerprints.
uint64_t CollectionFingerprint(const TrainConfig& config);

// What a receiver accepts.
struct MessageLimits {
  uint64_t fingerprint = 0;
  int k = 0;               // The network's neighbour count.
  size_t policy_size = 0;  // Parameters of a snapshot.
  size_t max_bytes = size_t(1) << 28;
};

// The limits of a run of `config`.
MessageLimits MessageLimitsFor(const TrainConfig& config);

std::vector<uint8_t> EncodeEpisode(const EpisodeRecord& episode, double collect_seconds,
                                   uint64_t fingerprint, int rank);
std::vector<uint8_t> EncodeWeights(uint64_t version, uint64_t collection_seed,
                                   std::span<const float> policy, uint64_t fingerprint, int rank);

// What a message held. kind says which payload was filled.
struct DecodedMessage {
  enum class Kind { kEpisode, kWeights } kind = Kind::kEpisode;
  int rank = 0;
  EpisodeRecord episode;
  double collect_seconds = 0.0;
  WeightsSnapshot weights;
};

// False with the reason when `bytes` is not a valid message for `limits`.
bool DecodeMessage(std::span<const uint8_t> bytes, const MessageLimits& limits, DecodedMessage* out,
                   std::string* reason);

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_COLLECTION_MESSAGES_H_
