#pragma once
// Private to src/mapping: the camera-rate Kinect update and the tree access it needs.
//
// OctoMap's insertPointCloud spends its ~3 s per 640x480 frame hashing ~60 M ray keys into
// unordered sets and then descending the tree once per distinct cell (~2 M free cells).
// This does the same update with two changes of data structure, not of model:
//  1. the free and occupied key sets are bitmaps over the frame's key bounding box, laid out
//     in 4x4x4 bricks with Morton order inside each 64-bit word, so that a 2x2x2 octant is
//     one byte and a 4x4x4 one a word. Ray keys: OctoMap's computeRayKeys DDA, a walk
//     moving one cell address by per-axis step tables; the outline rays of an organized
//     frame in full (computeRayKeys' arithmetic), every other ray from its end point back
//     toward the camera (the same DDA in fixed point) until it meets a run of cells already
//     marked (near the camera a frame's rays are far denser than the cells, so each ray
//     adds only its last cells);
//  2. one recursive pass writes them into the octree: a cube whose cells all get a miss and
//     whose node is a leaf (or absent) is updated as one node, which is what OctoMap's
//     update-then-prune produces cell by cell; elsewhere it descends, and prunes on the way
//     back up exactly as OccupancyOcTreeBase::updateNodeRecurs does.

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace pretouch::mapping::detail {

/// Creates the root of an empty tree (OctoMap keeps it protected; updateNodeRecurs does the
/// same: new node, tree_size + 1).
octomap::OcTreeNode* ensure_root(octomap::OcTree& tree, bool* created = nullptr);

/// OctoMap's computeRayKeys from `origin` to `end` (the end cell excluded), calling
/// visit(key) -> bool for each key in ray order; false stops the walk. Both points must be
/// inside the key range.
template <typename Visit>
void for_each_ray_key(const octomap::OcTree& tree, const octomap::point3d& origin,
                      const octomap::point3d& end, Visit&& visit);

/// An organized frame's layout, for the valid points given to fast_insert (in order).
struct Organized {
  std::vector<std::uint8_t> outline;  ///< per point, 1: next to a no-return, the border or a depth step
};

struct FastScanCounts {
  std::size_t rays = 0, free_cells = 0, occupied_cells = 0;
  bool done = false;  ///< false: the key box was too large; nothing was changed
};

/// Integrates `n` endpoints (x, y, z floats, finite, inside the key range) from `origin`.
/// Points farther than max_range (>= 0) are cut there and give no hit. With early_stop > 0
/// and an organized `image`, outline rays are cast in full and the other rays walk from
/// their end until early_stop cells in a row were already free; otherwise every ray in
/// full (OctoMap's keys exactly). `threads` (>= 1) share the ray marching, each on its own
/// contiguous share of the rays, marking the shared bitmaps with relaxed atomic fetch_or;
/// 1 marks them on the calling thread with plain stores. With early_stop = 0 the marked set
/// is a union, so the result does not depend on `threads`; with early stopping it may
/// differ slightly (see docs/decisions.md, probabilistic map).
FastScanCounts fast_insert(octomap::OcTree& tree, const float* xyz, std::size_t n,
                           const octomap::point3d& origin, double max_range, int early_stop,
                           const Organized& image, int threads = 1);

// ------------------------------------------------------------------ implementation

template <typename Visit>
void for_each_ray_key(const octomap::OcTree& tree, const octomap::point3d& origin,
                      const octomap::point3d& end, Visit&& visit) {
  // Mirrors OcTreeBaseImpl::computeRayKeys (OctoMap 1.9.7) operation for operation, the
  // float / double mix included, so that the exact mode reproduces its keys.
  const octomap::OcTreeKey key_origin = tree.coordToKey(origin);
  const octomap::OcTreeKey key_end = tree.coordToKey(end);
  if (key_origin == key_end) return;
  if (!visit(key_origin)) return;
  octomap::point3d direction = end - origin;
  const float length = static_cast<float>(direction.norm());
  direction /= length;
  int step[3];
  double t_max[3], t_delta[3];
  octomap::OcTreeKey current = key_origin;
  const double res = tree.getResolution();
  for (unsigned i = 0; i < 3; ++i) {
    step[i] = direction(i) > 0.0 ? 1 : (direction(i) < 0.0 ? -1 : 0);
    if (step[i] != 0) {
      double border = tree.keyToCoord(current[i]);
      border += static_cast<float>(step[i] * res * 0.5);
      t_max[i] = (border - origin(i)) / direction(i);
      t_delta[i] = res / std::fabs(direction(i));
    } else {
      t_max[i] = std::numeric_limits<double>::max();
      t_delta[i] = std::numeric_limits<double>::max();
    }
  }
  while (true) {
    unsigned dim;
    if (t_max[0] < t_max[1]) dim = t_max[0] < t_max[2] ? 0 : 2;
    else dim = t_max[1] < t_max[2] ? 1 : 2;
    current[dim] = static_cast<octomap::key_type>(current[dim] + step[dim]);
    t_max[dim] += t_delta[dim];
    if (current == key_end) return;
    const double travelled = std::min(std::min(t_max[0], t_max[1]), t_max[2]);
    if (travelled > length) return;
    if (!visit(current)) return;
  }
}

}  // namespace pretouch::mapping::detail
