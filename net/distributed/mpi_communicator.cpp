#include "net/distributed/mpi_communicator.h"

#include <mpi.h>

#include <climits>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace sppnet::net::distributed {
namespace {

void check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, text, &len);
  throw std::runtime_error(std::string(what) + " failed: " + std::string(text, size_t(len)));
}

int count_of(std::size_t n, const char* what) {
  if (n > std::size_t(INT_MAX)) throw std::length_error(std::string(what) + ": more than INT_MAX elements at once");
  return int(n);
}

}  // namespace

MpiCommunicator::MpiCommunicator() {
  int started = 0;
  check(MPI_Initialized(&started), "MPI_Initialized");
  if (!started) check(MPI_Init(nullptr, nullptr), "MPI_Init");
  check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "MPI_Comm_rank");
  check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "MPI_Comm_size");
  MPI_Comm node;
  check(MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &node), "MPI_Comm_split_type");
  check(MPI_Comm_rank(node, &local_rank_), "MPI_Comm_rank");
  MPI_Comm_free(&node);
}

MpiCommunicator::~MpiCommunicator() {
  int finished = 0;
  MPI_Finalized(&finished);
  if (!finished) MPI_Finalize();
}

void MpiCommunicator::allreduce_sum(std::span<float> v) {
  check(MPI_Allreduce(MPI_IN_PLACE, v.data(), count_of(v.size(), "allreduce"), MPI_FLOAT, MPI_SUM, MPI_COMM_WORLD),
        "MPI_Allreduce");
}

void MpiCommunicator::allreduce_sum(std::span<double> v) {
  check(MPI_Allreduce(MPI_IN_PLACE, v.data(), count_of(v.size(), "allreduce"), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD),
        "MPI_Allreduce");
}

void MpiCommunicator::allgather(std::span<const float> mine, std::span<float> all) {
  if (all.size() != mine.size() * std::size_t(size_))
    throw std::invalid_argument("allgather: expected size() times as many floats out as in");
  const int n = count_of(mine.size(), "allgather");
  check(MPI_Allgather(mine.data(), n, MPI_FLOAT, all.data(), n, MPI_FLOAT, MPI_COMM_WORLD), "MPI_Allgather");
}

void MpiCommunicator::broadcast(std::span<std::byte> bytes, int root) {
  check(MPI_Bcast(bytes.data(), count_of(bytes.size(), "broadcast"), MPI_BYTE, root, MPI_COMM_WORLD), "MPI_Bcast");
}

void MpiCommunicator::barrier() { check(MPI_Barrier(MPI_COMM_WORLD), "MPI_Barrier"); }

void MpiCommunicator::abort(int status) {
  MPI_Abort(MPI_COMM_WORLD, status);
  std::exit(status);  // MPI_Abort does not return; this keeps [[noreturn]] honest if it ever does
}

}  // namespace sppnet::net::distributed
