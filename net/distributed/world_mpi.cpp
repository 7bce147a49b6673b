// The world of a binary built with MPI: MPI's ranks when mpirun started the process, else one process (no
// MPI_Init outside mpirun: a singleton start would spawn a daemon for nothing).
#include <cstdlib>
#include <memory>
#include <string>

#include "net/distributed/mpi_communicator.h"

namespace sppnet::net::distributed {
namespace {
std::unique_ptr<Communicator>& the_world() {
  static std::unique_ptr<Communicator> w;  // finalised at exit
  return w;
}
}  // namespace

Communicator& world() {
  auto& w = the_world();
  if (!w) {
    if (launched_by_mpirun()) {
      auto mpi = std::make_unique<MpiCommunicator>();
      // Each rank's default Vulkan device: its place among the ranks of its machine (runtime/context.cpp).
      setenv("SPPNET_DEVICE_SLOT", std::to_string(mpi->local_rank()).c_str(), /*overwrite=*/0);
      w = std::move(mpi);
    } else
      w = std::make_unique<SingleProcess>();
  }
  return *w;
}

bool mpi_built() { return true; }

void end_world(int status) {
  auto& w = the_world();
  if (w && w->size() > 1 && status != 0) w->abort(status);
}

}  // namespace sppnet::net::distributed
