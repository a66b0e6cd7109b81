#pragma once
/// \file map_params.hpp
/// Parameters of the chapter-5 probabilistic map: the octree, the Kinect and pretouch
/// inverse sensor models and the occlusion / transparency priors. The defaults are the
/// thesis text's (section 5.5, docs/reference.md section 3); preset("deployed") gives the
/// values of the code that ran on the PR2. This struct is the one home of every default:
/// the bindings and Python read a default-built MapParams.

#include <string>
#include <vector>

namespace pretouch::mapping {

/// How a prior p = p0 exp(-lambda x) reaches a cell.
enum class PriorFormula {
  /// Thesis text, eqs. (5.1)-(5.2): x is the Euclidean distance [m] from the source cell's
  /// centre; the largest prior over all rays is set on cells the Kinect left unknown.
  kSet,
  /// Deployed code: x = n * resolution, n the voxel steps along the ray; ln(p / (1 - p)) is
  /// added to every cell the ray reaches, once per ray (rays accumulate), then clamped.
  kAddLogOdds,
};

/// How a depth frame goes into the tree.
enum class InsertMethod {
  /// Bitmap ray casting over the frame's bounding box and one pruned, hierarchical write
  /// into the octree (the camera-rate path).
  kFast,
  /// OctoMap's own OcTree::insertPointCloud (exact reference, about 60x slower).
  kOctomap,
};

/// How a pretouch reading's end cell is spread to its neighbours.
enum class PretouchSpread {
  /// Thesis text (5.4.3): only the cells on the pipe axis within the sensing range.
  kNone,
  /// Deployed code: after the end cell's update, 50 rays of pretouch_spread_length leave the
  /// reading's end point (alpha = 0, 0.6, ..., 5.4 rad about z; polar angle beta = 0, 0.6,
  /// ..., 2.4 rad from +z); the n-th cell after the end cell along a ray gets
  /// ln(p / (1 - p)) with p = p_hit exp(-lambda_hit n res) (or p_miss, lambda_miss), rays
  /// accumulating (docs/reference.md section 3).
  kDeployedRays,
};

struct MapParams {
  double resolution = 0.005;           ///< leaf edge [m] (thesis 5.5: 5 mm)
  double kinect_hit = 0.7;             ///< p(occupied | beam ends in cell), in (0.5, 1)
  double kinect_miss = 0.4;            ///< p(occupied | beam passes cell), in (0, 0.5)
  double pretouch_hit = 0.95;          ///< pretouch detection cell, in (0.5, 1)
  double pretouch_miss = 0.48;         ///< cells the probe sees empty, in (0, 0.5)
  double pretouch_range = 0.004;       ///< sensing range along the pipe axis [m] (4 mm)
  int pretouch_miss_every = 1;         ///< miss update on every n-th non-detecting reading, >= 1
  PretouchSpread pretouch_spread = PretouchSpread::kNone;  ///< thesis: no spreading; deployed: rays
  double pretouch_spread_length = 0.015;       ///< length of each spreading ray [m] (deployed 15 mm), > 0
  double pretouch_spread_lambda_hit = 20.0;    ///< decay of a detection's spread [1/m] (deployed 20), > 0
  double pretouch_spread_lambda_miss = 40.0;   ///< decay of a miss's spread [1/m] (deployed 40), > 0
  double lambda_occ = 4.0;             ///< occlusion prior decay, eq. (5.1) [1/m], > 0
  double lambda_trans = 4.0;           ///< transparency prior decay, eq. (5.2) [1/m], > 0
  double occlusion_max_length = 1.0;   ///< occlusion ray cap behind a point when it never meets the table [m]
  double transparency_max_length = 0.20;  ///< up/down ray length from an occupied cell [m] (deployed 0.20)
  PriorFormula prior_formula = PriorFormula::kSet;
  double clamping_min = 0.1192;        ///< OctoMap 1.9.7 default lower clamp (probability), in (0, 0.5)
  double clamping_max = 0.971;         ///< OctoMap 1.9.7 default upper clamp, in (0.5, 1)
  double occupancy_threshold = 0.5;    ///< a cell is occupied above this probability
  bool threshold_inclusive = false;    ///< thesis "p > 0.5"; deployed ">= 0.5"
  InsertMethod insert_method = InsertMethod::kFast;
  /// Fast path: a ray that is not on the outline of an organized frame stops after this many
  /// consecutive cells already free (walking from its end toward the camera); 0 casts
  /// every ray in full, which reproduces insertPointCloud's cells exactly. >= 0.
  int early_stop = 24;
  /// Fast path: threads that share the frame's ray marching (the tree write stays on the
  /// calling thread); 1 runs it on the calling thread alone. In [1, 64]. Default 1: with
  /// early stopping, more threads may leave a few cells free or unknown differently from
  /// run to run (>= 99.9 % agree), and a map must be the same for the same inputs.
  int threads = 1;
  double max_range = -1.0;             ///< Kinect beams longer than this are cut, no hit [m]; < 0: unlimited

  /// "thesis" (the defaults) or "deployed" (docs/reference.md section 3); InputError otherwise.
  static MapParams preset(const std::string& name);
  /// Names accepted by preset().
  static std::vector<std::string> preset_names();
  /// Throws InputError naming the first field that breaks its rule.
  void validate() const;
};

}  // namespace pretouch::mapping
