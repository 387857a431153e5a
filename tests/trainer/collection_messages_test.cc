// The learner-collector messages: what goes in comes out, and every kind of
// bad message is refused with its reason before anything reads it.
#include "trainer/collection_messages.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "trainer/privileged_features.h"

namespace ariadne::trainer {
namespace {

TrainConfig SmokeConfig() {
  TrainConfig config;
  EXPECT_TRUE(TrainConfigByName("smoke", &config));
  return config;
}

// A small graph: a chain of `n` nodes, each listing itself and its successor.
GraphRecord Chain(int n, int k, bool privileged) {
  GraphRecord g;
  g.node_count = n;
  g.current = n / 2;
  for (int i = 0; i < n * kNodeFeatureDim; ++i) g.features.push_back(0.25f * float(i % 7));
  g.neighbors.assign(size_t(n) * k, 0);
  for (int i = 0; i < n; ++i) {
    g.neighbors[size_t(i) * k] = int16_t(i);
    g.neighbors[size_t(i) * k + 1] = int16_t((i + 1) % n);
    g.counts.push_back(2);
  }
  if (privileged) g.privileged.assign(size_t(n) * kPrivilegedFeatureDim, 0.5f);
  return g;
}

EpisodeRecord SomeEpisode(int k) {
  EpisodeRecord e;
  e.map = "complex_1280x960_7.png";
  for (int t = 0; t < 4; ++t) {
    e.states.push_back(Chain(5 + t, k, t % 2 == 0));
    e.critic_states.push_back(Chain(9, k, false));
  }
  for (int t = 0; t < 3; ++t) {
    StepRecord s;
    s.action = 1;
    s.reward = -0.5f * float(t);
    s.done = t == 2;
    if (t == 1) s.critic_target.assign(size_t(k), NAN);
    if (t == 1) s.critic_target[1] = -3.0f;
    if (t == 2) s.policy_target.assign(size_t(k), 0.0f);
    e.steps.push_back(s);
  }
  e.length = 321.5;
  e.episode_return = -4.25;
  e.done = true;
  e.weights_version = 17;
  return e;
}

void ExpectSameGraph(const GraphRecord& a, const GraphRecord& b) {
  EXPECT_EQ(a.node_count, b.node_count);
  EXPECT_EQ(a.current, b.current);
  EXPECT_EQ(a.features, b.features);
  EXPECT_EQ(a.neighbors, b.neighbors);
  EXPECT_EQ(a.counts, b.counts);
  EXPECT_EQ(a.privileged, b.privileged);
}

class CollectionMessagesTest : public ::testing::Test {
 protected:
  CollectionMessagesTest() : config_(SmokeConfig()), limits_(MessageLimitsFor(config_)) {}
  std::vector<uint8_t> Episode(const EpisodeRecord& e) const {
    return EncodeEpisode(e, 2.5, limits_.fingerprint, 3);
  }
  // The reason `bytes` is refused; empty when accepted.
  std::string Refusal(const std::vector<uint8_t>& bytes) const {
    DecodedMessage decoded;
    std::string reason;
    return DecodeMessage(bytes, limits_, &decoded, &reason) ? std::string() : reason;
  }
  TrainConfig config_;
  MessageLimits limits_;
};

TEST_F(CollectionMessagesTest, AnEpisodeComesBackAsItWent) {
  const EpisodeRecord e = SomeEpisode(limits_.k);
  DecodedMessage decoded;
  std::string reason;
  ASSERT_TRUE(DecodeMessage(Episode(e), limits_, &decoded, &reason)) << reason;
  ASSERT_EQ(decoded.kind, DecodedMessage::Kind::kEpisode);
  EXPECT_EQ(decoded.rank, 3);
  EXPECT_EQ(decoded.collect_seconds, 2.5);
  const EpisodeRecord& d = decoded.episode;
  EXPECT_EQ(d.map, e.map);
  EXPECT_EQ(d.length, e.length);
  EXPECT_EQ(d.episode_return, e.episode_return);
  EXPECT_EQ(d.done, e.done);
  EXPECT_EQ(d.weights_version, e.weights_version);
  ASSERT_EQ(d.states.size(), e.states.size());
  ASSERT_EQ(d.critic_states.size(), e.critic_states.size());
  for (size_t i = 0; i < e.states.size(); ++i) ExpectSameGraph(d.states[i], e.states[i]);
  for (size_t i = 0; i < e.states.size(); ++i) {
    ExpectSameGraph(d.critic_states[i], e.critic_states[i]);
  }
  ASSERT_EQ(d.steps.size(), e.steps.size());
  for (size_t t = 0; t < e.steps.size(); ++t) {
    EXPECT_EQ(d.steps[t].action, e.steps[t].action);
    EXPECT_EQ(d.steps[t].reward, e.steps[t].reward);
    EXPECT_EQ(d.steps[t].done, e.steps[t].done);
    ASSERT_EQ(d.steps[t].critic_target.size(), e.steps[t].critic_target.size());
    for (size_t a = 0; a < e.steps[t].critic_target.size(); ++a) {
      const float x = d.steps[t].critic_target[a], y = e.steps[t].critic_target[a];
      EXPECT_TRUE(x == y || (std::isnan(x) && std::isnan(y)));
    }
    EXPECT_EQ(d.steps[t].policy_target, e.steps[t].policy_target);
  }
}

TEST_F(CollectionMessagesTest, ASnapshotComesBackAsItWentAndMustFitTheNetwork) {
  std::vector<float> policy(limits_.policy_size);
  for (size_t i = 0; i < policy.size(); ++i) policy[i] = 0.001f * float(i);
  DecodedMessage decoded;
  std::string reason;
  ASSERT_TRUE(DecodeMessage(EncodeWeights(42, 7, policy, limits_.fingerprint, 0), limits_, &decoded,
                            &reason))
      << reason;
  EXPECT_EQ(decoded.kind, DecodedMessage::Kind::kWeights);
  EXPECT_EQ(decoded.weights.version, 42u);
  EXPECT_EQ(decoded.weights.collection_seed, 7u);
  EXPECT_EQ(decoded.weights.policy, policy);
  policy.pop_back();
  EXPECT_NE(Refusal(EncodeWeights(43, 7, policy, limits_.fingerprint, 0)).find("parameters"),
            std::string::npos);
  policy.push_back(INFINITY);
  EXPECT_NE(Refusal(EncodeWeights(43, 7, policy, limits_.fingerprint, 0)).find("non-finite"),
            std::string::npos);
}

TEST_F(CollectionMessagesTest, AMessageOfAnotherRunOrFormatOrTooLargeIsRefused) {
  TrainConfig other = config_;
  other.sac.batch_size += 1;
  const EpisodeRecord e = SomeEpisode(limits_.k);
  EXPECT_NE(CollectionFingerprint(other), limits_.fingerprint);
  const std::string foreign = Refusal(EncodeEpisode(e, 1.0, CollectionFingerprint(other), 1));
  EXPECT_NE(foreign.find("another configuration"), std::string::npos) << foreign;
  MessageLimits small = limits_;
  small.max_bytes = 100;
  DecodedMessage decoded;
  std::string reason;
  EXPECT_FALSE(DecodeMessage(Episode(e), small, &decoded, &reason));
  EXPECT_NE(reason.find("above the limit of 100"), std::string::npos) << reason;
}

TEST_F(CollectionMessagesTest, EveryTruncationAndBitFlipIsRefusedOrValid) {
  const std::vector<uint8_t> bytes = Episode(SomeEpisode(limits_.k));
  for (size_t size = 0; size < bytes.size(); ++size) {
    const std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(size));
    EXPECT_FALSE(Refusal(cut).empty()) << "accepted the first " << size << " bytes";
  }
  // Flipped bits are refused or, where they land in a value, decode to a
  // message that meets every invariant; under the sanitizers neither reads
  // outside the buffer.
  std::mt19937_64 rng(5);
  int refused = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<uint8_t> flipped = bytes;
    flipped[rng() % flipped.size()] ^= uint8_t(1u << (rng() % 8));
    DecodedMessage decoded;
    std::string reason;
    if (!DecodeMessage(flipped, limits_, &decoded, &reason)) {
      EXPECT_FALSE(reason.empty());
      ++refused;
      continue;
    }
    for (const GraphRecord& g : decoded.episode.states) {
      for (int i = 0; i < g.node_count; ++i) {
        for (int j = 0; j < g.counts[size_t(i)]; ++j) {
          EXPECT_LT(g.neighbors[size_t(i) * limits_.k + j], g.node_count);
        }
      }
    }
  }
  EXPECT_GT(refused, 0);
}

TEST_F(CollectionMessagesTest, AnEpisodeBreakingAnInvariantIsRefusedWithItsReason) {
  const int k = limits_.k;
  struct Case {
    const char* what;
    void (*spoil)(EpisodeRecord*, int k);
    const char* reason;
  };
  const Case cases[] = {
      {"a neighbour past the graph",
       [](EpisodeRecord* e, int k) { e->states[1].neighbors[size_t(k) + 1] = 99; },
       "names neighbour 99"},
      {"a negative neighbour",
       [](EpisodeRecord* e, int k) { e->states[0].neighbors[size_t(k)] = -1; },
       "names neighbour -1"},
      {"a list longer than k",
       [](EpisodeRecord* e, int k) { e->states[0].counts[0] = uint8_t(k + 1); }, "neighbours"},
      {"an empty list", [](EpisodeRecord* e, int) { e->states[0].counts[2] = 0; }, "neighbours"},
      {"the current node outside", [](EpisodeRecord* e, int) { e->states[2].current = 7; },
       "current node 7"},
      {"features of another size", [](EpisodeRecord* e, int) { e->states[0].features.pop_back(); },
       "other sizes"},
      {"a NaN feature", [](EpisodeRecord* e, int) { e->states[0].features[3] = NAN; },
       "non-finite feature"},
      {"one state too few", [](EpisodeRecord* e, int) { e->states.pop_back(); }, "states"},
      {"critic states of another count", [](EpisodeRecord* e, int) { e->critic_states.pop_back(); },
       "critic states"},
      {"action 0 (the mask)", [](EpisodeRecord* e, int) { e->steps[0].action = 0; }, "action 0"},
      {"an action past k", [](EpisodeRecord* e, int k) { e->steps[0].action = k; }, "action"},
      {"an infinite reward", [](EpisodeRecord* e, int) { e->steps[1].reward = INFINITY; },
       "non-finite reward"},
      {"targets of another size",
       [](EpisodeRecord* e, int) { e->steps[2].policy_target.push_back(0.0f); }, "other size"},
      {"a negative length", [](EpisodeRecord* e, int) { e->length = -1.0; }, "negative length"},
  };
  for (const Case& c : cases) {
    EpisodeRecord e = SomeEpisode(k);
    c.spoil(&e, k);
    const std::string reason = Refusal(Episode(e));
    EXPECT_NE(reason.find(c.reason), std::string::npos) << c.what << ": '" << reason << "'";
  }
}

TEST_F(CollectionMessagesTest, UnusedNeighbourSlotsArriveZeroed) {
  EpisodeRecord e = SomeEpisode(limits_.k);
  e.states[0].neighbors[2] = 12345;  // Past node 0's two entries: stale, unread.
  DecodedMessage decoded;
  std::string reason;
  ASSERT_TRUE(DecodeMessage(Episode(e), limits_, &decoded, &reason)) << reason;
  EXPECT_EQ(decoded.episode.states[0].neighbors[2], 0);
}

}  // namespace
}  // namespace ariadne::trainer
