#pragma once
// Ranks that were started with different settings (mpirun's `-np 1 A : -np 1 B`, or a script that builds each
// rank's command line) would wait for each other in collectives of different sizes for ever, or exchange buffers
// that do not fit. Every rank therefore compares a description of what must agree before its first collective.
#include <stdexcept>
#include <string>

#include "net/distributed/communicator.h"

namespace sppnet::net::distributed {

// Thrown on the ranks other than 0 when the ranks disagree: rank 0 reports the disagreement (one error line), the
// others end with the same status in silence.
class DisagreementReported : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Compares `description` (every setting that must be the same on every rank, as text) across the ranks. On a
// disagreement rank 0 throws std::invalid_argument "`verb`: expected the same settings on every MPI rank, found
// N of M ranks with others than rank 0's (…)", the others DisagreementReported. One process: nothing to compare.
void require_same_settings(Communicator& ranks, const std::string& verb, const std::string& description);

}  // namespace sppnet::net::distributed
