#pragma once
// The ranks of MPI_COMM_WORLD (Open MPI from Debian; any MPI-3 library). Built only where CMake found MPI.
#include "net/distributed/communicator.h"

namespace sppnet::net::distributed {

class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator();   // MPI_Init unless already initialised
  ~MpiCommunicator() override;  // MPI_Finalize
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  int local_rank() const { return local_rank_; }  // place among the ranks on this machine (shared memory)
  void allreduce_sum(std::span<float> values) override;
  void allreduce_sum(std::span<double> values) override;
  void allgather(std::span<const float> mine, std::span<float> all) override;
  void broadcast(std::span<std::byte> bytes, int root) override;
  void barrier() override;
  [[noreturn]] void abort(int status) override;

 private:
  int rank_ = 0, size_ = 1, local_rank_ = 0;
};


}  // namespace sppnet::net::distributed
