// Pose conventions, projection, pose errors, NVM's radial model and the FormatError message.
#include <cmath>

#include <gtest/gtest.h>

#include "synth/core/conventions.h"
#include "synth/core/format_error.h"
#include "synth/core/scene.h"

namespace sppnet::synth {
namespace {

Pose example_pose() {
  return Pose::from_qc(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -0.5).normalized())),
                       Eigen::Vector3d(1.5, -2.0, 3.25));
}

TEST(Conventions, TranslationIsMinusRotatedCentre) {
  const Pose p = example_pose();
  EXPECT_TRUE(p.translation().isApprox(-(p.rotation() * p.c)));
  // The centre maps to the camera origin.
  EXPECT_LT(p.to_camera(p.c).norm(), 1e-12);
  const Eigen::Vector3d X(0.3, 0.1, 9);
  EXPECT_TRUE(p.to_camera(X).isApprox(p.rotation() * X + p.translation()));
}

TEST(Conventions, FromQtRecoversCentre) {
  const Pose p = example_pose();
  const Pose back = Pose::from_qt(p.q, p.translation());
  EXPECT_LT(position_error(p, back), 1e-12);
  EXPECT_LT(rotation_error_deg(p, back), 1e-9);
}

TEST(Conventions, CameraToWorldRoundTrip) {
  const Pose p = example_pose();
  const Eigen::Matrix4d T = p.camera_to_world();
  // Camera→world maps the camera origin to the centre and the optical axis to R's third row.
  EXPECT_TRUE((T * Eigen::Vector4d(0, 0, 0, 1)).head<3>().isApprox(p.c));
  const Eigen::Vector3d axis = T.block<3, 1>(0, 2);
  EXPECT_TRUE(axis.isApprox(p.rotation().row(2).transpose()));
  const Pose back = Pose::from_camera_to_world(T);
  EXPECT_LT(position_error(p, back), 1e-12);
  EXPECT_LT(rotation_error_deg(p, back), 1e-6);
}

TEST(Conventions, RotationErrorIsSignFreeAndInDegrees) {
  const Pose a = example_pose();
  Pose b = a;
  b.q.coeffs() = -b.q.coeffs();
  EXPECT_NEAR(rotation_error_deg(a, b), 0.0, 1e-6);
  Pose c = a;
  c.q = a.q * Eigen::Quaterniond(Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(rotation_error_deg(a, c), 10.0, 1e-9);
  c.c += Eigen::Vector3d(3, 4, 0);
  EXPECT_NEAR(position_error(a, c), 5.0, 1e-12);
}

TEST(Conventions, ProjectPinholeAndRadial) {
  Intrinsics K{640, 480, 500, 510, 320, 240, 0, 0};
  const Pose id;  // identity: camera at origin looking down +z
  const auto px = project(K, id, Eigen::Vector3d(0.2, -0.1, 2.0));
  ASSERT_TRUE(px);
  EXPECT_NEAR(px->x(), 320 + 500 * 0.1, 1e-12);
  EXPECT_NEAR(px->y(), 240 - 510 * 0.05, 1e-12);
  EXPECT_FALSE(project(K, id, Eigen::Vector3d(0, 0, -1)));
  K.k1 = 0.1;
  K.k2 = 0.01;
  const double s = 0.1 * 0.1 + 0.05 * 0.05, f = 1 + 0.1 * s + 0.01 * s * s;
  const auto pd = project(K, id, Eigen::Vector3d(0.2, -0.1, 2.0));
  EXPECT_NEAR(pd->x(), 320 + 500 * 0.1 * f, 1e-12);
}

TEST(Conventions, NvmRadialMatchesOurDistortion) {
  // A point distorted by our (k1, k2) from NVM's r must undistort back under NVM's own formula, which acts on
  // normalised coordinates: the same r means the same lens whatever the focal length.
  for (double focal : {500.0, 1600.0}) {
    const double r = -0.05;  // dimensionless, a typical wide-angle magnitude
    const auto [k1, k2] = nvm_radial_to_k1k2(r);
    EXPECT_EQ(k1, 0.05);
    EXPECT_DOUBLE_EQ(k2, 3 * 0.05 * 0.05);
    Intrinsics K{1920, 1080, focal, focal, 960, 540, k1, k2};
    const Pose id;
    for (double x : {-0.5, -0.2, 0.1, 0.45}) {
      const Eigen::Vector3d X(x, 0.6 * x, 1.0);
      const Eigen::Vector2d normalised = (*project(K, id, X) - Eigen::Vector2d(K.cx, K.cy)) / focal;
      const Eigen::Vector2d undistorted = nvm_undistort(normalised, r);
      // The series stops at k2: the remainder, about 12·|r|³·|u|⁶ relative, is 3.4e-5 at |u| = 0.58.
      EXPECT_LT((undistorted - X.head<2>()).norm(), 5e-5) << "x = " << x << ", focal " << focal;
    }
  }
}

TEST(Conventions, NvmMeasurementIsRelativeToCentre) {
  const Eigen::Vector2d origin(960, 540);
  EXPECT_TRUE(nvm_measurement_to_pixel(-960, -540, origin).isApprox(Eigen::Vector2d(0, 0)));
  EXPECT_TRUE(pixel_to_nvm_measurement(nvm_measurement_to_pixel(12.5, -3, origin), origin)
                  .isApprox(Eigen::Vector2d(12.5, -3)));
}

TEST(FormatError, MessageNamesFileLineExpectedFound) {
  const FormatError e =
      FormatError::at_line("reconstruction.nvm", 12, "3 numbers for the camera centre", "\"1.0 abc\"");
  EXPECT_STREQ(e.what(), "reconstruction.nvm:12: expected 3 numbers for the camera centre, found \"1.0 abc\"");
  const FormatError r = FormatError::at_record("images.bin", "image 2 of 3", "a unit quaternion", "norm 0");
  EXPECT_STREQ(r.what(), "images.bin: image 2 of 3: expected a unit quaternion, found norm 0");
  EXPECT_EQ(r.file(), "images.bin");
  EXPECT_EQ(r.location(), "image 2 of 3");
}

TEST(FormatError, QuoteEscapesControlBytes) {
  EXPECT_EQ(quote_found(std::string_view("a\0b\n", 4)), "\"a\\x00b\\x0a\"");
  EXPECT_EQ(quote_found(std::string(100, 'x')).size(), 60u + 2u + 3u);
}

}  // namespace
}  // namespace sppnet::synth
