#pragma once
// How sppnet starts its own ranks (`bench train --ranks`) and how the tests start theirs: `mpirun -np N` with
// the settings a shared machine or a container needs. Open MPI reads them from the environment (MPICH ignores
// them): root may run ranks (CI runs as root), more ranks than cores are allowed, and ranks are not pinned to
// cores (two ranks pinned to one core would halve each), and a rank waiting in a collective yields its core (it
// spins otherwise, taking the core from the rank still computing: at two ranks on two cores the data-parallel
// step ran 0.6× one process's speed instead of ~0.95×). Shared memory keeps its single-copy mechanism (CMA):
// without it (OMPI_MCA_btl_vader_single_copy_mechanism=none, for containers that forbid it; Open MPI falls back
// with a warning by itself) a 12 MB all-reduce took ~1 s here instead of ~20 ms.
#include <string>

namespace sppnet::apps {

inline std::string mpirun_command(const std::string& mpirun, int ranks) {
  return "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 "
         "OMPI_MCA_hwloc_base_binding_policy=none OMPI_MCA_mpi_yield_when_idle=1 '" +
         mpirun + "' -np " + std::to_string(ranks);
}

}  // namespace sppnet::apps
