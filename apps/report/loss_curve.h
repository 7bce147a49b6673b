#pragma once
// The loss curve `sppnet train` draws beside its log (MODEL.train.svg): two panels over optimizer steps, the total
// loss (which the learnt log-variances s_t, s_q can take below 0) and its position and rotation terms, each curve
// one <polyline> of exactly the log's lines. Read back from the CSV, so a resumed run draws its whole history.
#include <string>
#include <string_view>
#include <vector>

namespace sppnet::apps {

struct LossPoint {
  double step = 0, loss = 0, t_term = 0, q_term = 0;
};

// The lines of a training log (header "step,epoch,loss,t_term,q_term,…"); std::invalid_argument naming the file
// and line for a missing column or a malformed number.
std::vector<LossPoint> read_loss_log(const std::string& csv_path);

// One standalone SVG document headed by `caption`.
std::string loss_curve_svg(const std::vector<LossPoint>& points, std::string_view caption);

}  // namespace sppnet::apps
