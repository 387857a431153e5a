#include "trainer/critic_probe.h"

#include <cmath>

#include "ariadne/baselines/planner_registry.h"
#include "trainer/episode_collector.h"
#include "trainer/rollout_labeler.h"

namespace ariadne::trainer {

bool CollectCriticProbe(const std::vector<std::shared_ptr<const sim::GroundTruth>>& maps,
                        const std::string& actor_name, const std::string& base_name,
                        double label_fraction, const sim::EpisodeConfig& episode, bool privileged,
                        bool ground_truth_critic, uint64_t seed, ReplayBuffer* out,
                        std::string* error) {
  for (size_t m = 0; m < maps.size(); ++m) {
    CollectOptions collect;
    collect.episode = sim::EpisodeConfigForMap(*maps[m], episode);
    collect.label_fraction = label_fraction;
    collect.privileged = privileged;
    collect.ground_truth_critic = ground_truth_critic;
    const ObservationConfig& obs = collect.episode.observation;
    auto actor = baselines::MakePlanner(actor_name, nullptr, obs.max_nodes, obs.k, seed + m, error);
    auto base = baselines::MakePlanner(base_name, nullptr, obs.max_nodes, obs.k, seed + m, error);
    if (actor == nullptr || base == nullptr) return false;
    RolloutLabeler labeler(base.get(), obs.k);
    EpisodeRecord record;
    if (!CollectEpisode(*maps[m], *actor, collect, &labeler, seed + m, &record, error)) {
      *error = "critic probe: " + *error;
      return false;
    }
    if (out->size() + int(record.steps.size()) > out->capacity()) {
      *error = "critic probe: more than " + std::to_string(out->capacity()) + " decisions";
      return false;
    }
    out->Add(record);
  }
  return true;
}

CriticProbeStats MeasureCritic(const ReplayBuffer& probe, DiscreteSac& sac) {
  TransitionBatch batch;
  probe.All(&batch);
  std::vector<float> q;
  std::vector<uint8_t> mask;
  sac.CriticValues(batch, &q, &mask);
  const int k = sac.network().k;
  CriticProbeStats stats;
  double squares = 0.0, bias = 0.0, agreed = 0.0, spread = 0.0, chance = 0.0;
  int64_t labels = 0;
  for (int b = 0; b < batch.state.graphs(); ++b) {
    const float* g = batch.critic_target.data() + size_t(b) * k;
    const float* v = q.data() + size_t(b) * k;
    const uint8_t* masked = mask.data() + size_t(b) * k;
    double mean_g = 0.0, mean_q = 0.0;
    int n = 0, best_q = -1;
    float best_g = -INFINITY;
    for (int a = 0; a < k; ++a) {
      if (masked[a] || std::isnan(g[a])) continue;
      mean_g += g[a];
      mean_q += v[a];
      ++n;
      if (best_q < 0 || v[a] > v[best_q]) best_q = a;
      best_g = std::max(best_g, g[a]);
    }
    if (n < 2) continue;
    mean_g /= n;
    mean_q /= n;
    int best = 0;
    for (int a = 0; a < k; ++a) {
      if (masked[a] || std::isnan(g[a])) continue;
      const double e = (v[a] - mean_q) - (g[a] - mean_g);
      squares += e * e;
      spread += (g[a] - mean_g) * (g[a] - mean_g);
      bias += double(v[a]) - g[a];
      best += g[a] >= best_g ? 1 : 0;
      ++labels;
    }
    agreed += g[best_q] >= best_g ? 1.0 : 0.0;
    chance += double(best) / n;
    ++stats.states;
  }
  if (stats.states > 0) {
    stats.centered_rmse = std::sqrt(squares / double(labels));
    stats.value_bias = bias / double(labels);
    stats.best_agreement = agreed / stats.states;
    stats.label_spread = std::sqrt(spread / double(labels));
    stats.chance_agreement = chance / stats.states;
  }
  return stats;
}

}  // namespace ariadne::trainer
