#include "apps/report/eval_frames_csv.h"

#include "apps/report/text_report.h"

namespace sppnet::apps {
namespace {

std::string pose_fields(const synth::Pose& p) {
  std::string s;
  for (int i = 0; i < 3; ++i) s += "," + exact(p.c[i]);
  for (double v : {p.q.w(), p.q.x(), p.q.y(), p.q.z()}) s += "," + exact(v);
  return s;
}

// ",x,y,z" of an error in the camera's axes; empty fields when not localized.
std::string camera_error_fields(const Eigen::Vector3d& e) {
  if (!e.allFinite()) return ",,,";
  return "," + exact(e.x()) + "," + exact(e.y()) + "," + exact(e.z());
}

}  // namespace

// One line per view: its name, true and predicted pose, both errors, the grid cells its keypoints filled and the
// position error in the true camera's axes.
std::string model_frames_csv(const std::vector<synth::View>& views, const std::vector<net::Prediction>& predictions,
                             const FrameErrors& s) {
  std::string out =
      "name,true_x,true_y,true_z,pred_x,pred_y,pred_z,true_qw,true_qx,true_qy,true_qz,pred_qw,pred_qx,pred_qy,pred_qz,"
      "position_error_m,rotation_error_deg,filled_cells,error_camera_x_m,error_camera_y_m,error_camera_z_m\n";
  for (size_t i = 0; i < views.size(); ++i) {
    const synth::Pose &t = views[i].pose, &p = predictions[i].pose;
    out += csv_field(views[i].name);
    for (int k = 0; k < 3; ++k) out += "," + exact(t.c[k]);
    for (int k = 0; k < 3; ++k) out += "," + exact(p.c[k]);
    for (const Eigen::Quaterniond* q : {&t.q, &p.q}) {
      for (double v : {q->w(), q->x(), q->y(), q->z()}) out += "," + exact(v);
    }
    out += "," + exact(s.position_m[i]) + "," + exact(s.rotation_deg[i]) + "," +
           std::to_string(predictions[i].filled_cells) + camera_error_fields(s.camera_m[i]) + "\n";
  }
  return out;
}

// The baseline's lines: true pose, estimated pose (empty when not localized), errors (inf when not localized),
// whether it was localized, and its matches and RANSAC inliers.
std::string baseline_frames_csv(const std::vector<synth::View>& views, const std::vector<PnpLocalization>& results,
                                const FrameErrors& s) {
  std::string out =
      "name,true_x,true_y,true_z,true_qw,true_qx,true_qy,true_qz,est_x,est_y,est_z,est_qw,est_qx,est_qy,est_qz,"
      "position_error_m,rotation_error_deg,localized,matches,inliers,error_camera_x_m,error_camera_y_m,"
      "error_camera_z_m\n";
  for (size_t i = 0; i < views.size(); ++i) {
    out += csv_field(views[i].name) + pose_fields(views[i].pose);
    out += results[i].localized ? pose_fields(results[i].pose) : std::string(7, ',');
    out += "," + exact(s.position_m[i]) + "," + exact(s.rotation_deg[i]) + "," +
           std::to_string(int(results[i].localized)) + "," + std::to_string(results[i].matches) + "," +
           std::to_string(results[i].inliers) + camera_error_fields(s.camera_m[i]) + "\n";
  }
  return out;
}

}  // namespace sppnet::apps
