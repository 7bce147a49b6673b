#pragma once
// The ranks of a data-parallel run, behind one small interface so the trainer and the synthesizer never ask which
// transport carries them: a single process (every collective is the identity), or MPI ranks started by `mpirun`
// (net/distributed/mpi_communicator.h, built only where MPI was found: SPPNET_MPI in CMakeLists.txt).
// Every collective must be called by every rank, in the same order, with the same sizes.
#include <cstddef>
#include <span>

namespace sppnet::net::distributed {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // values = the element-wise sum of every rank's values (the same result, bit for bit, on every rank).
  virtual void allreduce_sum(std::span<float> values) = 0;
  virtual void allreduce_sum(std::span<double> values) = 0;
  // all[r · mine.size() + i] = rank r's mine[i]; all.size() must be size() · mine.size().
  virtual void allgather(std::span<const float> mine, std::span<float> all) = 0;
  // bytes = root's bytes on every rank.
  virtual void broadcast(std::span<std::byte> bytes, int root) = 0;
  virtual void barrier() = 0;
  // Ends every rank with `status` (a rank that failed alone would leave the others waiting in a collective).
  [[noreturn]] virtual void abort(int status) = 0;
};

class SingleProcess final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void allreduce_sum(std::span<float>) override {}
  void allreduce_sum(std::span<double>) override {}
  void allgather(std::span<const float> mine, std::span<float> all) override;
  void broadcast(std::span<std::byte>, int) override {}
  void barrier() override {}
  [[noreturn]] void abort(int status) override;
};

// The share [first, first + count) of `total` items that `rank` of `size` takes: contiguous, in rank order, sizes
// differing by at most one (the first total % size ranks take one more).
struct Share {
  std::size_t first = 0, count = 0;
};
Share share_of(std::size_t total, int rank, int size);

// The ranks this process was started with: MPI's world when the binary was built with MPI and launched by mpirun
// (or another MPI launcher), else a single process. Started on first use. Defined by the binary's world library
// (sppnet_world_mpi or sppnet_world_single, net/CMakeLists.txt), so the lean sppnet-bench never links MPI.
Communicator& world();
// Whether this binary can join MPI ranks at all (built with MPI).
bool mpi_built();
// Whether an MPI launcher started this process (mpirun's environment: Open MPI, MPICH's Hydra, PMIx).
bool launched_by_mpirun();
// Called with the exit status on the way out: a failure on one of several ranks aborts them all.
void end_world(int status);

}  // namespace sppnet::net::distributed
