// The world of a binary built without MPI: always one process, and refused under mpirun (each rank would work
// alone, e.g. train the whole model and overwrite the others' checkpoints).
#include <stdexcept>

#include "net/distributed/communicator.h"

namespace sppnet::net::distributed {

Communicator& world() {
  if (launched_by_mpirun())
    throw std::invalid_argument("this binary was built without MPI (SPPNET_MPI=OFF, or CMake found none): under "
                                "mpirun every rank would run alone; build with libopenmpi-dev installed");
  static SingleProcess single;
  return single;
}

bool mpi_built() { return false; }

void end_world(int) {}

}  // namespace sppnet::net::distributed
