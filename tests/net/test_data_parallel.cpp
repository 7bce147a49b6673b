// Data-parallel training over MPI: two ranks, each holding half of every global batch (in parts, with empty
// cells and dropout), give the losses, gradients and parameters one process gets on the whole batch, within float
// summation order, and every rank ends with the same parameters and running statistics bit for bit.
// DataParallel.TwoRanksTrainAsOneProcess starts this binary under `mpirun -np 2` (skipped, saying why, where MPI
// was not built or mpirun is missing); the ranks run DataParallelRank.*, which skips outside mpirun.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>

#include "apps/mpi_launch.h"
#include "net/distributed/communicator.h"
#include "net/network.h"
#include "tests/support/random.h"
#include "tests/support/random_batch.h"
#include "tests/support/vulkan_test.h"

namespace sppnet::test {
namespace {

using DataParallelRank = VulkanTest;

net::NetworkOptions tiny(uint32_t batch) {
  net::NetworkOptions o;
  o.config.grid = 16;
  o.config.parameter_multiplier = 1.0 / 16;
  o.batch = batch;
  o.seed = 9;
  o.dropout = 0.3f;
  o.max_part_views = 2;  // a share in parts, as a large batch is split
  return o;
}

double rel_diff(const std::vector<float>& a, const std::vector<float>& b) {
  double num = 0, den = 1e-30;
  for (size_t i = 0; i < a.size(); ++i) num = std::max(num, double(std::fabs(a[i] - b[i]))), den = std::max(den, double(std::fabs(b[i])));
  return num / den;
}

TEST_F(DataParallelRank, MatchesOneProcessOnTheGlobalBatch) {
  net::distributed::Communicator& ranks = net::distributed::world();
  if (ranks.size() < 2) GTEST_SKIP() << "runs as a rank of DataParallel.TwoRanksTrainAsOneProcess (under mpirun)";
  const uint32_t global = 7, steps = 4;  // an odd batch: shares of 4 and 3 views
  const auto share = net::distributed::share_of(global, ranks.rank(), ranks.size());
  net::NetworkOptions whole_options = tiny(global), mine = tiny(uint32_t(share.count));
  mine.ranks = &ranks, mine.global_batch = global, mine.first_view = uint32_t(share.first);
  net::Network whole(ctx, whole_options), part(ctx, mine);
  const size_t row_floats = size_t(16 * 16) * net::Network::kInputStride;
  for (uint32_t s = 1; s <= steps; ++s) {
    const Batch b = random_batch(global, 16, 100 + s);
    whole.upload_batch(b.cells.data(), b.t.data(), b.q.data());
    part.upload_batch(b.cells.data() + share.first * row_floats, b.t.data() + share.first * 3,
                      b.q.data() + share.first * 4);
    for (net::Network* n : {&whole, &part}) {
      n->set_step(s, 3e-3f);
      n->recording(net::Network::Pass::TrainStep).run();
    }
    EXPECT_GT(part.recording(net::Network::Pass::TrainStep).cuts(), 20u);  // a cut per batch norm, twice, and one
    const net::LossValues a = whole.download_loss(), b2 = part.download_loss();
    EXPECT_NEAR(b2.loss, a.loss, 1e-5 * std::fabs(a.loss)) << "step " << s;
    EXPECT_NEAR(b2.t_term, a.t_term, 1e-5 * a.t_term) << "step " << s;
    EXPECT_NEAR(b2.q_term, a.q_term, 1e-5 * a.q_term) << "step " << s;
    EXPECT_LT(rel_diff(part.download_gradients(), whole.download_gradients()), 1e-4) << "step " << s;
  }
  // Adam steps by about lr·sign(g) where a gradient is near zero, so summation-order noise there moves a
  // parameter by up to 2·lr a step: the bound is that, not float rounding (the losses above are the tight check).
  const net::NetworkState sw = whole.download_state(), sp = part.download_state();
  const double adam_bound = steps * 2 * 3e-3;
  EXPECT_LT(rel_diff(sp.params, sw.params), adam_bound);
  EXPECT_LT(rel_diff(sp.running_mean, sw.running_mean), adam_bound);
  EXPECT_LT(rel_diff(sp.running_var, sw.running_var), adam_bound);
  EXPECT_EQ(part.recording(net::Network::Pass::Infer).cuts(), 0u);  // inference is each rank's own
  // Every rank holds rank 0's parameters and running statistics exactly.
  for (std::vector<float> v : {sp.params, sp.adam_v, sp.running_mean, sp.running_var}) {
    std::vector<float> root = v;
    ranks.broadcast(std::as_writable_bytes(std::span<float>(root)), 0);
    EXPECT_EQ(v, root);
  }
  EXPECT_GE(part.take_exchange_seconds(), 0.0);
}

TEST(DataParallel, TwoRanksTrainAsOneProcess) {
  const std::string mpirun = SPPNET_MPIRUN;
  if (mpirun.empty()) GTEST_SKIP() << "MPI not built (SPPNET_MPI=OFF, or no MPI found by CMake)";
  if (!std::filesystem::exists(mpirun)) GTEST_SKIP() << "mpirun not found at " << mpirun;
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::string cmd =
      apps::mpirun_command(mpirun, 2) + " '" + self + "' --gtest_color=no --gtest_filter=DataParallelRank.* 2>&1";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_TRUE(p);
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = pclose(p);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  size_t passed = 0;
  for (size_t at = out.find("[       OK ] DataParallelRank."); at != std::string::npos;
       at = out.find("[       OK ] DataParallelRank.", at + 1))
    ++passed;
  EXPECT_EQ(passed, 2u) << "both ranks ran the comparison:\n" << out;
  EXPECT_EQ(out.find("SKIPPED"), std::string::npos) << out;
}

}  // namespace
}  // namespace sppnet::test
