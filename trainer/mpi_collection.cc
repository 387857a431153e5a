#include "trainer/mpi_collection.h"

#include <cstdio>
#include <cstdlib>

#ifdef ARIADNE_HAVE_MPI
#include <mpi.h>
#endif

namespace ariadne::trainer {
namespace {

// What the launchers set in each rank's environment: OpenMPI's mpirun, then
// srun with PMI-2 or PMIx.
bool Launched() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    if (const char* value = std::getenv(name)) return std::atoi(value) > 1;
  }
  return std::getenv("PMIX_RANK") != nullptr;
}

}  // namespace

#ifndef ARIADNE_HAVE_MPI

bool MpiBuilt() { return false; }

bool StartMpiIfLaunched(int*, char***, MpiWorld* world, std::string* error) {
  *world = MpiWorld();
  if (Launched()) {
    *error =
        "launched as one of several ranks, but this build has no MPI (install "
        "libopenmpi-dev and configure again)";
    return false;
  }
  return true;
}

void EndMpi(const MpiWorld&, bool) {}

std::unique_ptr<LearnerLink> MakeMpiLearnerLink(const MpiWorld&, const MessageLimits&) {
  return nullptr;
}

std::unique_ptr<CollectorLink> MakeMpiCollectorLink(const MpiWorld&, const MessageLimits&) {
  return nullptr;
}

#else

namespace {

// A message of `status`'s size, received whole; one above `max_bytes` is
// received into too small a buffer, which MPI truncates (and so consumes).
bool ReceiveMatched(MPI_Message* message, const MPI_Status& status, size_t max_bytes,
                    std::vector<uint8_t>* bytes, size_t* size) {
  int count = 0;
  MPI_Get_count(&status, MPI_BYTE, &count);
  *size = size_t(count);
  if (size_t(count) > max_bytes) {
    uint8_t scrap[1];
    MPI_Mrecv(scrap, 1, MPI_BYTE, message, MPI_STATUS_IGNORE);
    return false;
  }
  bytes->resize(size_t(count));
  MPI_Mrecv(bytes->data(), count, MPI_BYTE, message, MPI_STATUS_IGNORE);
  return true;
}

class MpiLearnerLink final : public LearnerLink {
 public:
  MpiLearnerLink(const MpiWorld& world, const MessageLimits& limits)
      : world_(world),
        limits_(limits),
        sends_(size_t(world.size), MPI_REQUEST_NULL),
        buffers_(size_t(world.size)) {
    stats_.episodes.assign(size_t(world.size), 0);
    stats_.decisions.assign(size_t(world.size), 0);
  }
  ~MpiLearnerLink() override { Shutdown(); }

  int collectors() const override { return world_.size - 1; }

  void Publish(uint64_t version, uint64_t collection_seed, std::span<const float> policy) override {
    std::shared_ptr<const std::vector<uint8_t> > bytes;
    for (int r = 1; r < world_.size; ++r) {
      int done = 1;
      MPI_Test(&sends_[r], &done, MPI_STATUS_IGNORE);
      if (!done) continue;
      if (bytes == nullptr) {
        bytes = std::make_shared<const std::vector<uint8_t> >(
            EncodeWeights(version, collection_seed, policy, limits_.fingerprint, 0));
        stats_.snapshot_bytes = int64_t(bytes->size());
      }
      buffers_[r] = bytes;  // Kept alive until the send completes.
      MPI_Isend(bytes->data(), int(bytes->size()), MPI_BYTE, r, kWeightsTag, MPI_COMM_WORLD,
                &sends_[r]);
      ++stats_.snapshots_sent;
    }
  }

  void Poll(size_t capacity, std::deque<RemoteEpisode>* out) override {
    while (out->size() < capacity) {
      int found = 0;
      MPI_Message message;
      MPI_Status status;
      MPI_Improbe(MPI_ANY_SOURCE, kEpisodeTag, MPI_COMM_WORLD, &found, &message, &status);
      if (!found) return;
      size_t size = 0;
      std::string reason;
      DecodedMessage decoded;
      if (!ReceiveMatched(&message, status, limits_.max_bytes, &bytes_, &size)) {
        reason = "a message of " + std::to_string(size) + " bytes, above the limit of " +
                 std::to_string(limits_.max_bytes);
      } else if (DecodeMessage(bytes_, limits_, &decoded, &reason) &&
                 (decoded.kind != DecodedMessage::Kind::kEpisode ||
                  decoded.rank != status.MPI_SOURCE)) {
        reason = "a message that is not an episode of its sender's rank";
      }
      if (!reason.empty()) {
        ++stats_.dropped;
        std::fprintf(stderr, "ariadne-train: dropped a message from rank %d: %s\n",
                     status.MPI_SOURCE, reason.c_str());
        continue;
      }
      stats_.episodes[size_t(decoded.rank)] += 1;
      stats_.decisions[size_t(decoded.rank)] += int64_t(decoded.episode.steps.size());
      stats_.episode_bytes += int64_t(size);
      out->push_back({std::move(decoded.episode), decoded.collect_seconds, decoded.rank});
    }
  }

  const RemoteStats& stats() const override { return stats_; }

  // Stop to every collector; then their last episodes are drained (MPI keeps
  // the order of one sender's messages, so each one's goodbye comes last).
  void Shutdown() override {
    if (shut_down_) return;
    shut_down_ = true;
    int stop = 0;
    for (int r = 1; r < world_.size; ++r) {
      MPI_Send(&stop, 1, MPI_INT, r, kStopTag, MPI_COMM_WORLD);
    }
    for (int byes = 0; byes < world_.size - 1;) {
      MPI_Message message;
      MPI_Status status;
      MPI_Mprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &message, &status);
      size_t size = 0;
      ReceiveMatched(&message, status, limits_.max_bytes, &bytes_, &size);
      if (status.MPI_TAG == kByeTag) ++byes;
    }
    MPI_Waitall(int(sends_.size()), sends_.data(), MPI_STATUSES_IGNORE);
  }

 private:
  MpiWorld world_;
  MessageLimits limits_;
  std::vector<MPI_Request> sends_;  // Per collector, its snapshot in flight.
  std::vector<std::shared_ptr<const std::vector<uint8_t> > > buffers_;
  std::vector<uint8_t> bytes_;
  RemoteStats stats_;
  bool shut_down_ = false;
};

class MpiCollectorLink final : public CollectorLink {
 public:
  MpiCollectorLink(const MpiWorld& world, const MessageLimits& limits)
      : world_(world), limits_(limits) {}

  int rank() const override { return world_.rank; }
  bool stopped() const override { return stopped_; }

  bool Weights(bool wait, WeightsSnapshot* out) override {
    bool took = false;
    while (!stopped_) {
      int found = 0;
      MPI_Message message;
      MPI_Status status;
      if (wait && !took) {
        MPI_Mprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &message, &status);
        found = 1;
      } else {
        MPI_Improbe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &found, &message, &status);
      }
      if (!found) break;
      size_t size = 0;
      const bool whole = ReceiveMatched(&message, status, limits_.max_bytes, &bytes_, &size);
      if (status.MPI_TAG == kStopTag) {
        stopped_ = true;
        break;
      }
      DecodedMessage decoded;
      std::string reason = whole ? "" : "a message above the size limit";
      if (whole && DecodeMessage(bytes_, limits_, &decoded, &reason) &&
          decoded.kind != DecodedMessage::Kind::kWeights) {
        reason = "a message that is not a snapshot";
      }
      if (!reason.empty()) {
        std::fprintf(stderr, "ariadne-train: rank %d dropped a message from the learner: %s\n",
                     world_.rank, reason.c_str());
        continue;
      }
      *out = std::move(decoded.weights);
      took = true;
    }
    return took;
  }

  void Send(const EpisodeRecord& episode, double collect_seconds) override {
    MPI_Wait(&send_, MPI_STATUS_IGNORE);
    buffer_ = EncodeEpisode(episode, collect_seconds, limits_.fingerprint, world_.rank);
    MPI_Isend(buffer_.data(), int(buffer_.size()), MPI_BYTE, 0, kEpisodeTag, MPI_COMM_WORLD,
              &send_);
  }

  // Everything the learner sent before its stop is taken, then the last
  // episode goes out, then the goodbye.
  void Finish() override {
    WeightsSnapshot scrap;
    while (!stopped_) Weights(true, &scrap);
    MPI_Wait(&send_, MPI_STATUS_IGNORE);
    int bye = 0;
    MPI_Send(&bye, 1, MPI_INT, 0, kByeTag, MPI_COMM_WORLD);
  }

 private:
  MpiWorld world_;
  MessageLimits limits_;
  MPI_Request send_ = MPI_REQUEST_NULL;
  std::vector<uint8_t> buffer_, bytes_;
  bool stopped_ = false;
};

}  // namespace

bool MpiBuilt() { return true; }

bool StartMpiIfLaunched(int* argc, char*** argv, MpiWorld* world, std::string* error) {
  *world = MpiWorld();
  if (!Launched()) return true;
  int provided = 0;
  // Only the thread that runs the trainer's loop calls MPI.
  if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    *error = "MPI_Init_thread failed";
    return false;
  }
  // A receive into too small a buffer (an oversized message) returns an error, not an abort.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_rank(MPI_COMM_WORLD, &world->rank);
  MPI_Comm_size(MPI_COMM_WORLD, &world->size);
  world->initialised = true;
  return true;
}

void EndMpi(const MpiWorld& world, bool ok) {
  if (!world.initialised) return;
  if (ok) {
    MPI_Finalize();
  } else {
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
}

std::unique_ptr<LearnerLink> MakeMpiLearnerLink(const MpiWorld& world,
                                                const MessageLimits& limits) {
  return std::make_unique<MpiLearnerLink>(world, limits);
}

std::unique_ptr<CollectorLink> MakeMpiCollectorLink(const MpiWorld& world,
                                                    const MessageLimits& limits) {
  return std::make_unique<MpiCollectorLink>(world, limits);
}

#endif

}  // namespace ariadne::trainer
