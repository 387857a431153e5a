// The learner's end of MPI collection fed bad messages, under
// `mpirun -np 2`: rank 1 sends garbage, a truncated episode, an oversized
// one, one of another configuration, one claiming another rank and a
// snapshot where an episode belongs, then one good episode. The learner must
// drop the six with their reasons, keep the good one and shut down cleanly.
// Exit status 0 when all held (a plain test program: GoogleTest's output
// from two ranks would interleave).
#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "trainer/mpi_collection.h"

namespace {

using namespace ariadne::trainer;

EpisodeRecord OneStepEpisode(int k) {
  EpisodeRecord e;
  e.map = "test";
  for (int t = 0; t < 2; ++t) {
    GraphRecord g;
    g.node_count = 2;
    g.features.assign(2 * ariadne::kNodeFeatureDim, 0.0f);
    g.neighbors.assign(size_t(2) * k, 0);
    g.neighbors[1] = 1;
    g.neighbors[size_t(k)] = 1;
    g.counts = {2, 1};
    e.states.push_back(g);
  }
  StepRecord s;
  s.action = 1;
  e.steps.push_back(s);
  e.length = 10.0;
  return e;
}

int Fail(const char* what) {
  std::fprintf(stderr, "mpi_receiver_test: %s\n", what);
  return 1;
}

int Learner(const MpiWorld& world, const MessageLimits& limits) {
  auto link = MakeMpiLearnerLink(world, limits);
  std::deque<RemoteEpisode> arrived;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (arrived.empty() && std::chrono::steady_clock::now() < deadline) {
    link->Poll(4, &arrived);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  link->Shutdown();
  if (arrived.size() != 1) return Fail("the good episode did not arrive alone");
  if (arrived[0].rank != 1 || arrived[0].episode.length != 10.0) {
    return Fail("the good episode arrived changed");
  }
  if (link->stats().dropped != 6) {
    std::fprintf(stderr, "mpi_receiver_test: %lld dropped, not 6\n",
                 (long long)link->stats().dropped);
    return 1;
  }
  std::printf("mpi_receiver_test: 6 bad messages dropped, the good episode kept\n");
  return 0;
}

void SendRaw(const std::vector<uint8_t>& bytes) {
  MPI_Send(bytes.data(), int(bytes.size()), MPI_BYTE, 0, kEpisodeTag, MPI_COMM_WORLD);
}

int Collector(const MpiWorld& world, const MessageLimits& limits) {
  const EpisodeRecord good = OneStepEpisode(limits.k);
  const std::vector<uint8_t> bytes = EncodeEpisode(good, 1.0, limits.fingerprint, 1);
  SendRaw({1, 2, 3, 4, 5, 6, 7, 8, 9});
  SendRaw(std::vector<uint8_t>(bytes.begin(), bytes.begin() + std::ptrdiff_t(bytes.size() / 2)));
  SendRaw(std::vector<uint8_t>(limits.max_bytes + 1, 0));
  SendRaw(EncodeEpisode(good, 1.0, limits.fingerprint + 1, 1));
  SendRaw(EncodeEpisode(good, 1.0, limits.fingerprint, 5));
  SendRaw(EncodeWeights(1, 0, std::vector<float>(limits.policy_size, 0.0f), limits.fingerprint, 1));
  auto link = MakeMpiCollectorLink(world, limits);
  link->Send(good, 1.0);
  link->Finish();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  MpiWorld world;
  std::string error;
  if (!StartMpiIfLaunched(&argc, &argv, &world, &error) || world.size != 2) {
    std::fprintf(stderr, "mpi_receiver_test: run under mpirun -np 2 (%s)\n", error.c_str());
    return 2;
  }
  TrainConfig config;
  TrainConfigByName("smoke", &config);
  MessageLimits limits = MessageLimitsFor(config);
  limits.max_bytes = 1 << 16;
  const int status = world.rank == 0 ? Learner(world, limits) : Collector(world, limits);
  EndMpi(world, true);
  return status;
}
