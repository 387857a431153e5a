// Collection over MPI (OpenMPI's mpirun, or srun under Slurm): rank 0 learns,
// every other rank collects. The links of trainer/remote_collection.h over
// MPI_COMM_WORLD, with the messages of trainer/collection_messages.h: the
// learner sends snapshots without waiting (to each collector whose previous
// one has gone out) and takes episodes with non-blocking probes into a
// bounded queue; a collector waits only for its previous episode to go out,
// or for fresh weights once its own are too old. Built without MPI, a run
// launched with several ranks is refused.
#ifndef ARIADNE_TRAINER_MPI_COLLECTION_H_
#define ARIADNE_TRAINER_MPI_COLLECTION_H_

#include <memory>
#include <string>

#include "trainer/collection_messages.h"
#include "trainer/remote_collection.h"

namespace ariadne::trainer {

struct MpiWorld {
  int rank = 0;
  int size = 1;
  bool initialised = false;  // MPI_Init ran: EndMpi() must end it.
};

// The message tags on MPI_COMM_WORLD.
enum MpiTag : int { kEpisodeTag = 1, kWeightsTag = 2, kStopTag = 3, kByeTag = 4 };

// True when this build has MPI.
bool MpiBuilt();
// Initialises MPI when a launcher started this process as one of several
// ranks (its environment says so); else a world of one and no MPI at all, so
// that a plain run is exactly a run without MPI. False with a message when
// launched with several ranks by a build without MPI.
bool StartMpiIfLaunched(int* argc, char*** argv, MpiWorld* world, std::string* error);
// MPI_Finalize after a run that went well; MPI_Abort, which ends every rank,
// after one that did not. Nothing when MPI was not started.
void EndMpi(const MpiWorld& world, bool ok);

std::unique_ptr<LearnerLink> MakeMpiLearnerLink(const MpiWorld& world, const MessageLimits& limits);
std::unique_ptr<CollectorLink> MakeMpiCollectorLink(const MpiWorld& world,
                                                    const MessageLimits& limits);

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_MPI_COLLECTION_H_
