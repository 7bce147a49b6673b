// The view sources a trainer draws from: the real views repeated (train --real-share) give each source view in
// turn, and the repeat count makes about the asked share of an epoch.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "net/view_source.h"

namespace sppnet::test {
namespace {

std::vector<synth::View> three_views() {
  std::vector<synth::View> v(3);
  for (int i = 0; i < 3; ++i) v[size_t(i)].pose.c = Eigen::Vector3d(i, 10 * i, 100 * i);
  return v;
}

TEST(ViewSources, RepeatedViewsGiveEachSourceViewInTurn) {
  const std::vector<synth::View> v = three_views();
  const net::InMemoryViews real(v);
  const net::RepeatedViews repeated(real, 4);
  ASSERT_EQ(repeated.size(), 12u);
  synth::View scratch;
  for (size_t i = 0; i < repeated.size(); ++i) {
    EXPECT_EQ(repeated.pose(i).c, v[i % 3].pose.c) << i;
    EXPECT_EQ(&repeated.view(i, scratch), &v[i % 3]) << i;
    EXPECT_EQ(&repeated.view_geometry(i, scratch), &v[i % 3]) << i;
  }
  // Followed by other views, as train joins the synthetic ones.
  const std::vector<synth::View> more = three_views();
  const net::InMemoryViews other(more);
  const net::ConcatenatedViews both(repeated, other);
  ASSERT_EQ(both.size(), 15u);
  EXPECT_EQ(&both.view(11, scratch), &v[2]);
  EXPECT_EQ(&both.view(12, scratch), &more[0]);
}

TEST(ViewSources, TheRealRepeatsMakeAboutTheAskedShare) {
  EXPECT_EQ(net::real_repeats_for_share(0, 100, 4822), 1u);  // the paper: each view once
  EXPECT_EQ(net::real_repeats_for_share(0.2, 100, 4822), 12u);  // 1 200 of 6 022: 19.9 %
  EXPECT_EQ(net::real_repeats_for_share(0.9, 10, 100), 90u);
  EXPECT_EQ(net::real_repeats_for_share(0.2, 100, 0), 1u);    // nothing to outweigh
  EXPECT_EQ(net::real_repeats_for_share(0.1, 100, 50), 1u);   // already more than the share: never fewer than once
  for (double bad : {1.0, -0.1, 1.5, std::nan("")})
    EXPECT_THROW(net::real_repeats_for_share(bad, 100, 4822), std::invalid_argument) << bad;
}

}  // namespace
}  // namespace sppnet::test
