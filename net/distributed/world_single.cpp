// The world of a binary built without MPI: always one process.
#include "net/distributed/communicator.h"

namespace sppnet::net::distributed {

Communicator& world() {
  static SingleProcess single;
  return single;
}

bool mpi_built() { return false; }

void end_world(int) {}

}  // namespace sppnet::net::distributed
