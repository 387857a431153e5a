// The learner's and a collector's ends of collection on other processes
// (trainer/mpi_collection.h implements them over MPI). The trainer sees only
// these interfaces: episodes in, snapshots out, and neither end ever waits on
// the other except where a collector's weights are too old to use.
#ifndef ARIADNE_TRAINER_REMOTE_COLLECTION_H_
#define ARIADNE_TRAINER_REMOTE_COLLECTION_H_

#include <cstdint>
#include <deque>
#include <span>
#include <string>
#include <vector>

#include "trainer/episode_record.h"

namespace ariadne::trainer {

// A snapshot of the policy as it travels to the collectors.
struct WeightsSnapshot {
  uint64_t version = 0;
  // The base of every collection worker's seed, the same for the whole run,
  // so that a worker of a collector rank draws what a local one of the same
  // index would (training_run.cc).
  uint64_t collection_seed = 0;
  std::vector<float> policy;
};

struct RemoteEpisode {
  EpisodeRecord episode;
  double collect_seconds = 0.0;  // The episode's wall time on its collector.
  int rank = 0;                  // The collector that sent it.
};

// Counters of the learner's end, over the whole run.
struct RemoteStats {
  std::vector<int64_t> episodes;   // Per rank (index 0: the learner's own workers).
  std::vector<int64_t> decisions;  // Per rank.
  int64_t dropped = 0;             // Messages refused (malformed, foreign, oversized).
  int64_t snapshots_sent = 0;
  int64_t snapshot_bytes = 0;  // Of the last snapshot.
  int64_t episode_bytes = 0;   // All episodes received.
};

class LearnerLink {
 public:
  virtual ~LearnerLink() = default;
  virtual int collectors() const = 0;
  // Sends snapshot `version` to every collector whose previous one has gone out.
  virtual void Publish(uint64_t version, uint64_t collection_seed,
                       std::span<const float> policy) = 0;
  // Moves arrived episodes into `out` while it holds fewer than `capacity`;
  // refused messages are counted and their reasons printed.
  virtual void Poll(size_t capacity, std::deque<RemoteEpisode>* out) = 0;
  virtual const RemoteStats& stats() const = 0;
  // Tells every collector to stop, and waits until each has.
  virtual void Shutdown() = 0;
};

class CollectorLink {
 public:
  virtual ~CollectorLink() = default;
  virtual int rank() const = 0;
  // Takes the newest snapshot that has arrived into `out`; with `wait`,
  // blocks until one has (or the learner says stop). True when it took one.
  virtual bool Weights(bool wait, WeightsSnapshot* out) = 0;
  // Sends an episode once the previous one has gone out.
  virtual void Send(const EpisodeRecord& episode, double collect_seconds) = 0;
  // The learner has said stop.
  virtual bool stopped() const = 0;
  // Says goodbye to the learner; the last call before MPI ends.
  virtual void Finish() = 0;
};

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_REMOTE_COLLECTION_H_
