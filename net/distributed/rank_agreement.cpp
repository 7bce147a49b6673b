#include "net/distributed/rank_agreement.h"

#include <cstdint>
#include <cstring>
#include <span>

#include "synth/core/fingerprint.h"

namespace sppnet::net::distributed {

void require_same_settings(Communicator& ranks, const std::string& verb, const std::string& description) {
  if (ranks.size() == 1) return;
  const uint64_t mine = synth::fnv1a(description);
  uint64_t root = mine;
  ranks.broadcast(std::as_writable_bytes(std::span<uint64_t>(&root, 1)), 0);
  double differing = root == mine ? 0.0 : 1.0;
  ranks.allreduce_sum(std::span<double>(&differing, 1));
  if (differing == 0) return;
  if (ranks.rank() != 0) throw DisagreementReported(verb + ": settings differ from rank 0's");
  throw std::invalid_argument(verb + ": expected the same settings on every MPI rank, found " +
                              std::to_string(int(differing)) + " of " + std::to_string(ranks.size()) +
                              " ranks with others than rank 0's (" + description + ")");
}

}  // namespace sppnet::net::distributed
