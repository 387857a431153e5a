#include "trainer/train_config.h"

#include <nlohmann/json.hpp>

namespace ariadne::trainer {

std::string TrainConfig::ToJson() const {
  nlohmann::json levels_json = nlohmann::json::array();
  for (const sim::MapLevel level : levels) levels_json.push_back(sim::MapLevelName(level));
  const nlohmann::json j = {
      {"name", name},
      {"network",
       {{"input_dim", network.input_dim},
        {"embedding_dim", network.embedding_dim},
        {"heads", network.heads},
        {"encoder_layers", network.encoder_layers},
        {"decoder_layers", network.decoder_layers},
        {"feed_forward_dim", network.feed_forward_dim},
        {"k", network.k},
        {"max_nodes", network.max_nodes},
        {"tanh_clip", network.tanh_clip}}},
      {"sac",
       {{"batch_size", sac.batch_size},
        {"policy_learning_rate", sac.policy_learning_rate},
        {"critic_learning_rate", sac.critic_learning_rate},
        {"alpha_learning_rate", sac.alpha_learning_rate},
        {"initial_log_alpha", sac.initial_log_alpha},
        {"target_entropy_scale", sac.target_entropy_scale},
        {"gamma", sac.gamma},
        {"target_update_interval", sac.target_update_interval},
        {"policy_clip_norm", sac.policy_clip_norm},
        {"critic_clip_norm", sac.critic_clip_norm},
        {"clone_learning_rate", sac.clone_learning_rate},
        {"label_imitation_temperature", sac.label_imitation_temperature},
        {"privileged_critic", sac.privileged_critic}}},
      {"replay_capacity", replay_capacity},
      {"warmup_steps", warmup_steps},
      {"updates_per_episode", updates_per_episode},
      {"levels", levels_json},
      {"generated_fraction", generated_fraction},
      {"expert", expert},
      {"clone_episodes", clone_episodes},
      {"clone_iterations", clone_iterations},
      {"label_fraction", label_fraction},
      {"base_planner", base_planner},
      {"label_margin", label_margin},
      {"collect_greedy", collect_greedy},
      {"dagger", dagger},
      {"imitation_only", imitation_only},
      {"eval_interval_episodes", eval_interval_episodes},
      {"eval_maps", eval_maps},
      {"checkpoint_interval_seconds", checkpoint_interval_seconds},
      {"max_episodes", max_episodes}};
  return j.dump();
}

std::vector<std::string> TrainConfigNames() {
  return {"paper",          "fast",       "fast-pc",    "fast-pi", "fast-dagger",
          "fast-dagger-ft", "fast-pi-ft", "fast-pc-ft", "smoke"};
}

bool TrainConfigByName(const std::string& name, TrainConfig* out) {
  TrainConfig c;
  c.name = name;
  if (name == "paper") {
    // Everything as published; the levers off.
  } else if (name == "fast" || name == "fast-pc" || name == "fast-pi" || name == "fast-dagger" ||
             name == "fast-dagger-ft" || name == "fast-pi-ft" || name == "fast-pc-ft") {
    c.network.embedding_dim = 64;
    c.network.heads = 4;  // Head dim 16, the runtime's fast attention path.
    c.network.encoder_layers = 3;
    c.network.feed_forward_dim = 256;
    c.sac.batch_size = 64;
    c.sac.policy_learning_rate = 1e-4;
    c.sac.critic_learning_rate = 1e-4;
    c.sac.clone_learning_rate = 3e-4;
    c.sac.label_imitation_temperature = 0.1;
    c.warmup_steps = 500;
    c.updates_per_episode = 8;
    c.generated_fraction = 0.3;
    c.clone_episodes = 300;
    c.clone_iterations = 1200;
    c.label_fraction = 0.5;
    c.eval_interval_episodes = 25;
    c.eval_maps = 20;
    c.default_hours = 4.0;
    // fast with the privileged critic: the critics also see ground truth.
    c.sac.privileged_critic = name == "fast-pc" || name == "fast-pc-ft";
    if (name == "fast-pi" || name == "fast-dagger" || name == "fast-dagger-ft" ||
        name == "fast-pi-ft") {
      // The policy learns only by imitation: of the expert, then of the soft
      // argmax of rollout labels over utility10 on the states it visits
      // greedily. No critic is trained.
      c.replay_capacity = 30000;
      c.clone_episodes = 500;
      c.clone_iterations = 4000;
      c.label_fraction = 1.0;
      c.collect_greedy = true;
      c.imitation_only = true;
      c.updates_per_episode = 16;
      c.eval_interval_episodes = 20;
    }
    if (name == "fast-dagger" || name == "fast-dagger-ft") {
      // The expert labels the policy's own states: cheap, so the learner
      // sets the pace and takes more iterations per episode.
      c.label_fraction = 0.0;
      c.dagger = true;
      c.updates_per_episode = 32;
      c.eval_interval_episodes = 40;
    }
    if (name == "fast-dagger-ft") {
      // Fine-tuning a fast-dagger model (--init): the expert's episodes
      // fill the replay as in fast-dagger's warm start (DAgger aggregates
      // the expert's states and the policy's) but no cloning step is taken;
      // a tenth of the learning rate, twice the replay, and model selection
      // on every dev map since the gains are small.
      c.clone_iterations = 0;
      c.sac.policy_learning_rate = 1e-5;
      c.replay_capacity = 60000;
      c.warmup_steps = 2000;
      c.eval_maps = 100;
      c.eval_interval_episodes = 50;
    }
    if (name == "fast-pi-ft") {
      // A round of policy iteration on a DAgger model (--init): the model is
      // its own base planner, so each label is one step of improvement over
      // it (rollout_labeler.h), taken where it beats the model's own choice.
      // The expert's episodes stay in the replay as an anchor; no cloning
      // step; fine-tuning's learning rate.
      c.base_planner = "policy";
      // Hard targets: most actions' returns lie within a few pixels of
      // each other, and a soft argmax over them spreads the policy.
      c.label_margin = 0.05;  // 3.2 pixels of trajectory.
      c.sac.label_imitation_temperature = 0.01;
      c.clone_episodes = 300;
      c.clone_iterations = 0;
      c.sac.policy_learning_rate = 2e-5;
      c.updates_per_episode = 32;
      c.warmup_steps = 2000;
      c.eval_maps = 100;
    }
    if (name == "fast-pc-ft") {
      // SAC fine-tuning of a DAgger model (--init) with the privileged
      // critic: the warm start fits the fresh critics to the expert's returns
      // and holds the policy (clone learning rate 0); then SAC at
      // fine-tuning's policy learning rate, the rollout labels over utility10
      // as critic targets only (no label imitation).
      c.sac.clone_learning_rate = 0.0;
      // fast's alpha (0.135) against a policy of entropy 0.35 and critics
      // that barely tell actions apart spread the policy to entropy 2 and
      // the dev length from 1184.3 to 1656.8 in 150 episodes; at a fiftieth
      // of it the entropy stays low, though the dev length still grew (to
      // 1374.5 in 150 episodes, docs/training.md).
      c.sac.initial_log_alpha = -6.0;
      c.sac.policy_learning_rate = 1e-5;
      c.sac.label_imitation_temperature = 0.0;
      c.warmup_steps = 2000;
      c.eval_maps = 100;
      c.eval_interval_episodes = 50;
    }
  } else if (name == "smoke") {
    c.network.embedding_dim = 16;
    c.network.heads = 2;
    c.network.encoder_layers = 1;
    c.network.feed_forward_dim = 32;
    c.sac.batch_size = 16;
    c.sac.policy_learning_rate = 1e-4;
    c.sac.critic_learning_rate = 1e-4;
    c.replay_capacity = 2000;
    c.warmup_steps = 64;
    c.updates_per_episode = 2;
    c.levels = {sim::MapLevel::kEasy, sim::MapLevel::kMedium};
    c.generated_fraction = 0.5;
    c.clone_episodes = 4;
    c.clone_iterations = 20;
    c.label_fraction = 0.05;
    c.sac.privileged_critic = true;
    c.eval_interval_episodes = 10;
    c.eval_maps = 3;
    c.checkpoint_interval_seconds = 20;
    c.default_hours = 4.0 / 60.0;
    c.max_episodes = 24;
  } else {
    return false;
  }
  *out = c;
  return true;
}

}  // namespace ariadne::trainer
