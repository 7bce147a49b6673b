#include "net/distributed/communicator.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace sppnet::net::distributed {

void SingleProcess::allgather(std::span<const float> mine, std::span<float> all) {
  if (all.size() != mine.size()) throw std::invalid_argument("allgather: one rank needs as many floats out as in");
  std::copy(mine.begin(), mine.end(), all.begin());
}

void SingleProcess::abort(int status) { std::exit(status); }

bool launched_by_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

Share share_of(std::size_t total, int rank, int size) {
  if (size < 1 || rank < 0 || rank >= size) throw std::invalid_argument("share_of: rank outside 0..size-1");
  const std::size_t n = std::size_t(size), r = std::size_t(rank), base = total / n, extra = total % n;
  return {r * base + std::min(r, extra), base + (r < extra ? 1 : 0)};
}

}  // namespace sppnet::net::distributed
