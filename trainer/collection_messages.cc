#include "trainer/collection_messages.h"

#include <cmath>

#include "ariadne/schema/collection_generated.h"
#include "trainer/parameters.h"
#include "trainer/privileged_features.h"

namespace ariadne::trainer {
namespace {

namespace fb = ::ariadne::collection;

constexpr int kMaxGraphNodes = 32767;  // GraphRecord's int16 node indices.

template <typename T>
std::span<const T> AsSpan(const flatbuffers::Vector<T>* v) {
  return v == nullptr ? std::span<const T>() : std::span<const T>(v->data(), v->size());
}

bool AllFinite(std::span<const float> values) {
  for (float v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// Targets are NaN where an action has none; only infinities are malformed.
bool NoInfinity(std::span<const float> values) {
  for (float v : values) {
    if (std::isinf(v)) return false;
  }
  return true;
}

flatbuffers::Offset<fb::Graph> WriteGraph(flatbuffers::FlatBufferBuilder& b, const GraphRecord& g) {
  return fb::CreateGraph(b, g.node_count, g.current, b.CreateVector(g.features),
                         b.CreateVector(g.neighbors), b.CreateVector(g.counts),
                         g.privileged.empty() ? 0 : b.CreateVector(g.privileged));
}

// A graph the replay and the networks can take; its unused neighbour slots
// are zeroed, so that no index past a list's count reaches them.
bool ReadGraph(const fb::Graph& in, int k, GraphRecord* out, std::string* reason) {
  const int n = in.node_count();
  if (n < 1 || n > kMaxGraphNodes || in.current() < 0 || in.current() >= n) {
    *reason = "a graph of " + std::to_string(n) + " nodes with current node " +
              std::to_string(in.current());
    return false;
  }
  const auto features = AsSpan(in.features());
  const auto neighbors = AsSpan(in.neighbors());
  const auto counts = AsSpan(in.counts());
  const auto privileged = AsSpan(in.privileged());
  if (features.size() != size_t(n) * kNodeFeatureDim || neighbors.size() != size_t(n) * k ||
      counts.size() != size_t(n) ||
      (!privileged.empty() && privileged.size() != size_t(n) * kPrivilegedFeatureDim)) {
    *reason = "a graph of " + std::to_string(n) + " nodes whose arrays have other sizes";
    return false;
  }
  if (!AllFinite(features) || !AllFinite(privileged)) {
    *reason = "a graph with a non-finite feature";
    return false;
  }
  out->node_count = n;
  out->current = in.current();
  out->features.assign(features.begin(), features.end());
  out->counts.assign(counts.begin(), counts.end());
  out->privileged.assign(privileged.begin(), privileged.end());
  out->neighbors.assign(size_t(n) * k, 0);
  for (int i = 0; i < n; ++i) {
    if (counts[i] < 1 || counts[i] > k) {
      *reason = "node " + std::to_string(i) + " has " + std::to_string(counts[i]) + " neighbours";
      return false;
    }
    for (int j = 0; j < counts[i]; ++j) {
      const int16_t node = neighbors[size_t(i) * k + j];
      if (node < 0 || node >= n) {
        *reason = "node " + std::to_string(i) + " names neighbour " + std::to_string(node) +
                  " of " + std::to_string(n);
        return false;
      }
      out->neighbors[size_t(i) * k + j] = node;
    }
  }
  return true;
}

bool ReadGraphs(const flatbuffers::Vector<flatbuffers::Offset<fb::Graph>>* in, int k,
                std::vector<GraphRecord>* out, std::string* reason) {
  out->clear();
  if (in == nullptr) return true;
  out->resize(in->size());
  for (flatbuffers::uoffset_t i = 0; i < in->size(); ++i) {
    if (!ReadGraph(*in->Get(i), k, &(*out)[i], reason)) return false;
  }
  return true;
}

bool ReadEpisode(const fb::Episode& in, int k, DecodedMessage* out, std::string* reason) {
  EpisodeRecord& e = out->episode;
  e = EpisodeRecord();
  if (!ReadGraphs(in.states(), k, &e.states, reason) ||
      !ReadGraphs(in.critic_states(), k, &e.critic_states, reason)) {
    return false;
  }
  const size_t steps = in.steps() == nullptr ? 0 : in.steps()->size();
  if (e.states.size() != steps + 1 ||
      (!e.critic_states.empty() && e.critic_states.size() != e.states.size())) {
    *reason = "an episode of " + std::to_string(steps) + " steps with " +
              std::to_string(e.states.size()) + " states and " +
              std::to_string(e.critic_states.size()) + " critic states";
    return false;
  }
  e.steps.resize(steps);
  for (size_t t = 0; t < steps; ++t) {
    const fb::Step& s = *in.steps()->Get(flatbuffers::uoffset_t(t));
    const auto critic = AsSpan(s.critic_target()), policy = AsSpan(s.policy_target());
    if (s.action() < 1 || s.action() >= k || !std::isfinite(s.reward()) ||
        (!critic.empty() && critic.size() != size_t(k)) ||
        (!policy.empty() && policy.size() != size_t(k)) || !NoInfinity(critic) ||
        !NoInfinity(policy)) {
      *reason = "step " + std::to_string(t) + " has action " + std::to_string(s.action()) +
                ", a non-finite reward or targets of another size";
      return false;
    }
    StepRecord& r = e.steps[t];
    r.action = s.action();
    r.reward = s.reward();
    r.done = s.done();
    r.critic_target.assign(critic.begin(), critic.end());
    r.policy_target.assign(policy.begin(), policy.end());
  }
  if (!std::isfinite(in.length()) || in.length() < 0.0 || !std::isfinite(in.episode_return()) ||
      !std::isfinite(in.collect_seconds()) || in.collect_seconds() < 0.0) {
    *reason = "an episode with a non-finite or negative length, return or time";
    return false;
  }
  e.map = in.map() == nullptr ? std::string() : in.map()->str();
  e.length = in.length();
  e.episode_return = in.episode_return();
  e.done = in.done();
  e.weights_version = in.weights_version();
  out->collect_seconds = in.collect_seconds();
  return true;
}

std::vector<uint8_t> Finish(flatbuffers::FlatBufferBuilder& b, uint64_t fingerprint, int rank,
                            fb::Payload type, flatbuffers::Offset<void> payload) {
  b.Finish(fb::CreateMessage(b, kCollectionFormat, fingerprint, rank, type, payload),
           fb::MessageIdentifier());
  return std::vector<uint8_t>(b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize());
}

}  // namespace

uint64_t CollectionFingerprint(const TrainConfig& config) {
  uint64_t h = 1469598103934665603ull;
  const std::string text = config.ToJson() + "#format " + std::to_string(kCollectionFormat);
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

MessageLimits MessageLimitsFor(const TrainConfig& config) {
  MessageLimits limits;
  limits.fingerprint = CollectionFingerprint(config);
  limits.k = config.network.k;
  limits.policy_size = ParameterLayout(config.network, NetworkRole::kPolicy).total();
  return limits;
}

std::vector<uint8_t> EncodeEpisode(const EpisodeRecord& episode, double collect_seconds,
                                   uint64_t fingerprint, int rank) {
  flatbuffers::FlatBufferBuilder b(1 << 16);
  std::vector<flatbuffers::Offset<fb::Graph>> states, critic_states;
  for (const GraphRecord& g : episode.states) states.push_back(WriteGraph(b, g));
  for (const GraphRecord& g : episode.critic_states) critic_states.push_back(WriteGraph(b, g));
  std::vector<flatbuffers::Offset<fb::Step>> steps;
  for (const StepRecord& s : episode.steps) {
    steps.push_back(fb::CreateStep(b, s.action, s.reward, s.done,
                                   s.critic_target.empty() ? 0 : b.CreateVector(s.critic_target),
                                   s.policy_target.empty() ? 0 : b.CreateVector(s.policy_target)));
  }
  const auto payload =
      fb::CreateEpisode(b, b.CreateString(episode.map), b.CreateVector(states),
                        critic_states.empty() ? 0 : b.CreateVector(critic_states),
                        b.CreateVector(steps), episode.length, episode.episode_return, episode.done,
                        episode.weights_version, collect_seconds);
  return Finish(b, fingerprint, rank, fb::Payload::Episode, payload.Union());
}

std::vector<uint8_t> EncodeWeights(uint64_t version, uint64_t collection_seed,
                                   std::span<const float> policy, uint64_t fingerprint, int rank) {
  flatbuffers::FlatBufferBuilder b(policy.size() * sizeof(float) + 1024);
  const auto payload =
      fb::CreateWeights(b, version, b.CreateVector(policy.data(), policy.size()), collection_seed);
  return Finish(b, fingerprint, rank, fb::Payload::Weights, payload.Union());
}

bool DecodeMessage(std::span<const uint8_t> bytes, const MessageLimits& limits, DecodedMessage* out,
                   std::string* reason) {
  if (bytes.size() > limits.max_bytes) {
    *reason = "a message of " + std::to_string(bytes.size()) + " bytes, above the limit of " +
              std::to_string(limits.max_bytes);
    return false;
  }
  flatbuffers::Verifier::Options options;
  options.max_depth = 16;
  flatbuffers::Verifier verifier(bytes.data(), bytes.size(), options);
  if (bytes.size() < 8 || !fb::MessageBufferHasIdentifier(bytes.data()) ||
      !fb::VerifyMessageBuffer(verifier)) {
    *reason = "not a collection message (" + std::to_string(bytes.size()) +
              " bytes that fail the flatbuffers verifier)";
    return false;
  }
  const fb::Message& m = *fb::GetMessage(bytes.data());
  if (m.format() != kCollectionFormat) {
    *reason = "a message of format " + std::to_string(m.format()) + ", this build reads " +
              std::to_string(kCollectionFormat);
    return false;
  }
  if (m.config_fingerprint() != limits.fingerprint) {
    *reason = "a message from a run of another configuration (fingerprint " +
              std::to_string(m.config_fingerprint()) + ")";
    return false;
  }
  out->rank = m.rank();
  if (const fb::Episode* e = m.payload_as_Episode()) {
    out->kind = DecodedMessage::Kind::kEpisode;
    return ReadEpisode(*e, limits.k, out, reason);
  }
  if (const fb::Weights* w = m.payload_as_Weights()) {
    const auto policy = AsSpan(w->policy());
    if (policy.size() != limits.policy_size || !AllFinite(policy)) {
      *reason = "a snapshot of " + std::to_string(policy.size()) + " parameters (the network has " +
                std::to_string(limits.policy_size) + ") or with a non-finite one";
      return false;
    }
    out->kind = DecodedMessage::Kind::kWeights;
    out->weights.version = w->version();
    out->weights.collection_seed = w->collection_seed();
    out->weights.policy.assign(policy.begin(), policy.end());
    return true;
  }
  *reason = "a message with no payload";
  return false;
}

}  // namespace ariadne::trainer
