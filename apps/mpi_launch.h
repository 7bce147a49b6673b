#pragma once
// How sppnet starts its own ranks (`bench train --ranks`) and how the tests start theirs: `mpirun -np N` with
// the settings a shared machine or a container needs. Open MPI reads them from the environment (MPICH ignores
// them): root may run ranks (CI runs as root), more ranks than cores are allowed, ranks are not pinned to cores
// (two ranks pinned to one core would halve each), and shared memory without the single-copy mechanism that
// containers often forbid.
#include <string>

namespace sppnet::apps {

inline std::string mpirun_command(const std::string& mpirun, int ranks) {
  return "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 "
         "OMPI_MCA_hwloc_base_binding_policy=none OMPI_MCA_btl_vader_single_copy_mechanism=none '" +
         mpirun + "' -np " + std::to_string(ranks);
}

}  // namespace sppnet::apps
