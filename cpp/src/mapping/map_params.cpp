#include "pretouch/mapping/map_params.hpp"

#include <cmath>
#include <string>

#include "pretouch/common/check.hpp"

namespace pretouch::mapping {
namespace {

void require_open(const char* name, double p, double lo, double hi) {
  if (!(p > lo && p < hi)) {
    const std::string rule = "in (" + std::to_string(lo).substr(0, 3) + ", " + std::to_string(hi).substr(0, 3) + ")";
    fail_argument(name, rule.c_str(), p);
  }
}

}  // namespace

MapParams MapParams::preset(const std::string& name) {
  MapParams p;
  if (name == "thesis") return p;
  if (name == "deployed") {
    // docs/reference.md section 3: the launch file's values and octomap_server's clamping.
    p.kinect_hit = 0.9;
    p.kinect_miss = 0.2;
    p.pretouch_hit = 0.9;
    p.pretouch_miss = 0.4;
    p.pretouch_miss_every = 11;
    p.pretouch_spread = PretouchSpread::kDeployedRays;
    p.lambda_occ = 2.0;
    p.lambda_trans = 4.0;
    p.prior_formula = PriorFormula::kAddLogOdds;
    p.clamping_min = 0.12;
    p.clamping_max = 0.97;
    p.threshold_inclusive = true;
    return p;
  }
  fail_argument("name", "one of 'thesis', 'deployed'", "'" + name + "'");
}

std::vector<std::string> MapParams::preset_names() { return {"thesis", "deployed"}; }

void MapParams::validate() const {
  require_positive("resolution", resolution);
  require_open("kinect_hit", kinect_hit, 0.5, 1.0);
  require_open("kinect_miss", kinect_miss, 0.0, 0.5);
  require_open("pretouch_hit", pretouch_hit, 0.5, 1.0);
  require_open("pretouch_miss", pretouch_miss, 0.0, 0.5);
  require_positive("pretouch_range", pretouch_range);
  if (pretouch_miss_every < 1) fail_argument("pretouch_miss_every", ">= 1", pretouch_miss_every);
  if (pretouch_spread != PretouchSpread::kNone && pretouch_spread != PretouchSpread::kDeployedRays)
    fail_argument("pretouch_spread", "'none' or 'deployed_rays'", static_cast<int>(pretouch_spread));
  require_positive("pretouch_spread_length", pretouch_spread_length);
  require_positive("pretouch_spread_lambda_hit", pretouch_spread_lambda_hit);
  require_positive("pretouch_spread_lambda_miss", pretouch_spread_lambda_miss);
  require_positive("lambda_occ", lambda_occ);
  require_positive("lambda_trans", lambda_trans);
  require_positive("occlusion_max_length", occlusion_max_length);
  require_positive("transparency_max_length", transparency_max_length);
  require_open("clamping_min", clamping_min, 0.0, 0.5);
  require_open("clamping_max", clamping_max, 0.5, 1.0);
  if (!(occupancy_threshold >= 0.0 && occupancy_threshold < 1.0))
    fail_argument("occupancy_threshold", "in [0, 1)", occupancy_threshold);
  if (early_stop < 0) fail_argument("early_stop", ">= 0 (0: every ray in full)", early_stop);
  if (threads < 1 || threads > 64) fail_argument("threads", "in [1, 64]", threads);
  if (std::isnan(max_range)) fail_argument("max_range", "a number (< 0 for unlimited)", max_range);
  if (prior_formula != PriorFormula::kSet && prior_formula != PriorFormula::kAddLogOdds)
    fail_argument("prior_formula", "'set' or 'add_log_odds'", static_cast<int>(prior_formula));
  if (insert_method != InsertMethod::kFast && insert_method != InsertMethod::kOctomap)
    fail_argument("insert_method", "'fast' or 'octomap'", static_cast<int>(insert_method));
}

}  // namespace pretouch::mapping
