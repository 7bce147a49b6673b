#pragma once
// How `sppnet eval` reports a row (a model or the PnP baseline): its JSON record and the table printed on stdout.
// The record's fields are listed in apps/eval.h (run_eval).
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/evaluation/error_series.h"
#include "apps/evaluation/pnp_baseline.h"

namespace sppnet::apps {

// The statistics every row shares: name, views, medians and means (null when infinite), accuracy at the usual
// thresholds, the position error along the true camera's axes, seconds and views per second.
nlohmann::json metrics_json(const ErrorSeries& s, double seconds);

// The baseline's row: metrics_json and what only the baseline has (localized, failures, matches and inliers per
// view, the map index, the matching and RANSAC settings).
nlohmann::json baseline_json(const ErrorSeries& s, const std::vector<PnpLocalization>& results, double seconds,
                             std::size_t map_descriptors, double index_seconds, const PnpOptions& options);

struct TableRow {
  const ErrorSeries& series;
  const nlohmann::json& json;  // its record
};

// The table of every row, then the models' files, the baseline's summary and the plot's path (from `doc`, the
// document run_eval returns).
void print_eval_table(const std::vector<TableRow>& rows, const nlohmann::json& doc);

// The same table as Markdown, from the document run_eval returns (models, then the baseline): what `fit` writes
// to WS/reports/table.md. A median or mean that is null (a baseline that localized too few views) reads "∞".
std::string eval_table_markdown(const nlohmann::json& doc);

}  // namespace sppnet::apps
