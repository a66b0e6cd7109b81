#include "scan_integrator.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <system_error>
#include <thread>

namespace pretouch::mapping::detail {
namespace {

// Protected members of OcTreeBaseImpl, reached through a pointer to member formed in a
// derived class (legal C++; OctoMap offers no public way to create the root).
struct TreeAccess : octomap::OcTree {
  static octomap::OcTreeNode*& root_of(octomap::OcTree& t) { return t.*(&TreeAccess::root); }
  static std::size_t& size_of(octomap::OcTree& t) { return t.*(&TreeAccess::tree_size); }
  static bool& size_changed_of(octomap::OcTree& t) { return t.*(&TreeAccess::size_changed); }
};

// Box at most 2^28 cells: two 32 MiB bitmaps. A 4 m Kinect frustum at 5 mm exceeds it and
// goes through OctoMap's own insertion instead.
constexpr std::uint64_t kMaxCells = std::uint64_t(1) << 28;

constexpr std::uint8_t kAny = 1, kAllFree = 2;

// Bit of cell (x, y, z) in [0, 4)^3 inside its brick's word: Morton order, x lowest, so an
// octant (x >> 1, y >> 1, z >> 1) = c is the byte [8c, 8c + 8) and its child i (OctoMap's
// child index: x + 2y + 4z of the low bits) is bit 8c + i.
constexpr int morton_bit(int x, int y, int z) {
  return (x & 1) | ((y & 1) << 1) | ((z & 1) << 2) | ((x >> 1) << 3) | ((y >> 1) << 4) | ((z >> 1) << 5);
}

class KeyBox {
 public:
  bool reset(const int lo[3], const int hi[3]) {
    std::uint64_t cells = 1;
    for (int d = 0; d < 3; ++d) {
      lo_[d] = lo[d] & ~3;
      const int top = hi[d] | 3;
      nb_[d] = (top - lo_[d] + 1) >> 2;
      cells *= std::uint64_t(top - lo_[d] + 1);
    }
    if (cells > kMaxCells) return false;
    const std::size_t words = std::size_t(nb_[0]) * nb_[1] * nb_[2];
    free_.assign(words, 0);
    occ_.assign(words, 0);
    for (int i = 0; i < 64; ++i) table_[i] = std::uint8_t(morton_bit(i & 3, (i >> 2) & 3, (i >> 4) & 3));
    // Bit address (word index * 64 + bit) of a cell = ax(x) + ay(y) + az(z): the word
    // parts add and the bit parts are disjoint bits of the Morton index. One entry of guard
    // at -1 and at the size on each axis puts the sum past the bitmap, so that a walk that
    // steps out of the box sees it in one compare (a walk stops at its first step out).
    const std::uint64_t stride[3] = {1, std::uint64_t(nb_[0]), std::uint64_t(nb_[0]) * std::uint64_t(nb_[1])};
    for (int d = 0; d < 3; ++d) {
      address_[d].assign(std::size_t(4 * nb_[d] + 2), kGuard);
      for (int c = 0; c < 4 * nb_[d]; ++c) {
        const int low = c & 3;
        const std::uint64_t bit = std::uint64_t(((low & 1) << d) | ((low >> 1) << (d + 3)));
        address_[d][std::size_t(c + 1)] = ((std::uint64_t(c >> 2) * stride[d]) << 6) | bit;
      }
      // Steps: up_[d][c] = A(c + 1) - A(c) for c in [0, S) and down_[d][S - c] = A(c - 1) -
      // A(c) for c in [0, S] (S the axis's size), modulo 2^64, so that a walk at c adds the
      // entry of its pointer to its address and moves the pointer one entry forward in both
      // directions. A walk keeps one address and three pointers, not three addresses.
      const std::size_t size = std::size_t(4 * nb_[d]);
      const std::uint64_t* abs = address_[d].data() + 1;
      up_[d].resize(size);
      down_[d].resize(size + 1);
      for (std::size_t c = 0; c < size; ++c) up_[d][c] = abs[c + 1] - abs[c];
      for (std::size_t c = 0; c <= size; ++c) down_[d][size - c] = abs[std::ptrdiff_t(c) - 1] - abs[c];
    }
    return true;
  }

  // Frees the bitmaps when they exceed kKeepWords words (a box far larger than a Kinect
  // frame's at 5 mm), so that a thread keeps at most 16 MiB between frames.
  void release_if_large() {
    if (free_.capacity() > kKeepWords) {
      std::vector<std::uint64_t>().swap(free_);
      std::vector<std::uint64_t>().swap(occ_);
    }
  }

  // The bitmaps are laid out in bricks: a ray stays several cells in one word and the
  // words of neighbouring bricks share cache lines.
  std::uint64_t* brick_bits() { return free_.data(); }
  // Address table of axis d, indexed by the local coordinate (-1 and 4 nb_[d] are guards).
  const std::uint64_t* address(int d) const { return address_[std::size_t(d)].data() + 1; }
  // The step entry for a walk at local coordinate c of axis d moving by `step` (-1, 0, 1);
  // with 0 the pointer is never read.
  const std::uint64_t* steps(int d, int c, int step) const {
    if (step > 0) return up_[std::size_t(d)].data() + c;
    if (step < 0) return down_[std::size_t(d)].data() + (4 * nb_[d] - c);
    return up_[std::size_t(d)].data();
  }
  // Bit addresses at or past this are outside the box.
  std::uint64_t address_limit() const { return 64 * std::uint64_t(free_.size()); }
  void local(const octomap::OcTreeKey& k, int out[3]) const {
    for (int d = 0; d < 3; ++d) out[d] = int(k[d]) - lo_[d];
  }

  // Word index and bit of an absolute key inside the box.
  inline void locate(const octomap::OcTreeKey& k, std::size_t& word, int& bit) const {
    const int x = int(k[0]) - lo_[0], y = int(k[1]) - lo_[1], z = int(k[2]) - lo_[2];
    word = (std::size_t(z >> 2) * nb_[1] + std::size_t(y >> 2)) * nb_[0] + std::size_t(x >> 2);
    bit = table_[(x & 3) | ((y & 3) << 2) | ((z & 3) << 4)];
  }
  // Returns whether the bit was newly set.
  inline bool set_occupied(const octomap::OcTreeKey& k) {
    std::size_t w;
    int b;
    locate(k, w, b);
    const std::uint64_t m = std::uint64_t(1) << b;
    const bool fresh = !(occ_[w] & m);
    occ_[w] |= m;
    return fresh;
  }

  // Occupied wins over free (OctoMap's computeUpdate); returns the two counts.
  void finish(std::size_t& n_free, std::size_t& n_occ) {
    n_free = n_occ = 0;
    for (std::size_t i = 0; i < free_.size(); ++i) {
      // Most words of a frame's box are empty; the counts are a library call on a plain
      // x86-64 target (no popcnt instruction assumed).
      if (!(free_[i] | occ_[i])) continue;
      free_[i] &= ~occ_[i];
      n_free += std::size_t(__builtin_popcountll(free_[i]));
      n_occ += std::size_t(__builtin_popcountll(occ_[i]));
    }
    build_pyramid();
  }

  // Flags of the aligned cube of edge 2^level whose lowest key is b.
  std::uint8_t flags(int level, const int b[3]) const {
    if (level >= 3) {
      const Level& l = levels_[std::size_t(level - 3)];
      int i[3];
      for (int d = 0; d < 3; ++d) {
        i[d] = (b[d] >> level) - l.origin[d];
        if (i[d] < 0 || i[d] >= l.n[d]) return 0;
      }
      return l.flags[(std::size_t(i[2]) * l.n[1] + std::size_t(i[1])) * l.n[0] + std::size_t(i[0])];
    }
    int x = b[0] - lo_[0], y = b[1] - lo_[1], z = b[2] - lo_[2];
    if (x < 0 || y < 0 || z < 0 || (x >> 2) >= nb_[0] || (y >> 2) >= nb_[1] || (z >> 2) >= nb_[2]) return 0;
    const std::size_t w = (std::size_t(z >> 2) * nb_[1] + std::size_t(y >> 2)) * nb_[0] + std::size_t(x >> 2);
    const std::uint64_t f = free_[w], o = occ_[w];
    if (level == 2) return word_flags(f, o, ~std::uint64_t(0));
    if (level == 1) {
      const int c = ((x >> 1) & 1) | (((y >> 1) & 1) << 1) | (((z >> 1) & 1) << 2);
      return word_flags(f, o, std::uint64_t(0xff) << (8 * c));
    }
    const std::uint64_t m = std::uint64_t(1) << table_[(x & 3) | ((y & 3) << 2) | ((z & 3) << 4)];
    return word_flags(f, o, m);
  }
  // The free and occupied words of the brick holding key b (inside the box).
  void brick(const int b[3], std::uint64_t& f, std::uint64_t& o) const {
    const int x = b[0] - lo_[0], y = b[1] - lo_[1], z = b[2] - lo_[2];
    const std::size_t w = (std::size_t(z >> 2) * nb_[1] + std::size_t(y >> 2)) * nb_[0] + std::size_t(x >> 2);
    f = free_[w];
    o = occ_[w];
  }


 private:
  struct Level {
    int origin[3], n[3];
    std::vector<std::uint8_t> flags;
  };
  static std::uint8_t word_flags(std::uint64_t f, std::uint64_t o, std::uint64_t mask) {
    std::uint8_t r = ((f | o) & mask) ? kAny : 0;
    if ((f & mask) == mask) r |= kAllFree;
    return r;
  }
  void build_pyramid() {
    levels_.clear();
    levels_.resize(16 - 3 + 1);
    for (int level = 3; level <= 16; ++level) {
      Level& l = levels_[std::size_t(level - 3)];
      for (int d = 0; d < 3; ++d) {
        l.origin[d] = lo_[d] >> level;
        l.n[d] = ((lo_[d] + 4 * nb_[d] - 1) >> level) - l.origin[d] + 1;
      }
      l.flags.assign(std::size_t(l.n[0]) * l.n[1] * l.n[2], 0);
      if (level == 3) {
        // One pass over the brick words: OR of "any", and a count of uniformly free bricks
        // (all eight inside the box and free makes the 8^3 cube uniform).
        std::vector<std::uint8_t> uniform(l.flags.size(), 0);
        for (int bz = 0; bz < nb_[2]; ++bz)
          for (int by = 0; by < nb_[1]; ++by)
            for (int bx = 0; bx < nb_[0]; ++bx) {
              const std::size_t w = (std::size_t(bz) * nb_[1] + std::size_t(by)) * nb_[0] + std::size_t(bx);
              const std::uint8_t f = word_flags(free_[w], occ_[w], ~std::uint64_t(0));
              if (!f) continue;
              const int x = (((lo_[0] >> 2) + bx) >> 1) - l.origin[0], y = (((lo_[1] >> 2) + by) >> 1) - l.origin[1],
                        z = (((lo_[2] >> 2) + bz) >> 1) - l.origin[2];
              const std::size_t i = (std::size_t(z) * l.n[1] + std::size_t(y)) * l.n[0] + std::size_t(x);
              l.flags[i] |= kAny;
              if (f & kAllFree) ++uniform[i];
            }
        for (std::size_t i = 0; i < uniform.size(); ++i)
          if (uniform[i] == 8) l.flags[i] |= kAllFree;
        continue;
      }
      const int half = 1 << (level - 1);
      for (int z = 0; z < l.n[2]; ++z)
        for (int y = 0; y < l.n[1]; ++y)
          for (int x = 0; x < l.n[0]; ++x) {
            const int base[3] = {(l.origin[0] + x) << level, (l.origin[1] + y) << level, (l.origin[2] + z) << level};
            std::uint8_t any = 0, all = kAllFree;
            for (int c = 0; c < 8; ++c) {
              const int cb[3] = {base[0] + ((c & 1) ? half : 0), base[1] + ((c & 2) ? half : 0),
                                 base[2] + ((c & 4) ? half : 0)};
              const std::uint8_t f = flags(level - 1, cb);
              any |= f & kAny;
              all &= f;
            }
            l.flags[(std::size_t(z) * l.n[1] + std::size_t(y)) * l.n[0] + std::size_t(x)] = std::uint8_t(any | all);
          }
    }
  }

  int lo_[3] = {0, 0, 0};
  int nb_[3] = {0, 0, 0};
  static constexpr std::uint64_t kGuard = std::uint64_t(1) << 60;
  static constexpr std::size_t kKeepWords = std::size_t(1) << 20;  // 8 MiB a bitmap
  std::vector<std::uint64_t> free_, occ_;
  std::array<std::vector<std::uint64_t>, 3> address_, up_, down_;
  std::vector<Level> levels_;
  std::array<std::uint8_t, 64> table_{};
};

// Sets bit m of *w; returns the word as it was. Shared: several threads mark the same
// bitmap, so a relaxed atomic OR (only the bits matter, not their order against other
// memory; the joins publish them). It reads first because near the camera most bits are
// already set, and a plain load keeps the cache line shared where a locked OR would take it.
template <bool kShared>
inline std::uint64_t mark(std::uint64_t* w, std::uint64_t m) {
  if constexpr (kShared) {
    const std::uint64_t old = __atomic_load_n(w, __ATOMIC_RELAXED);
    return (old & m) ? old : __atomic_fetch_or(w, m, __ATOMIC_RELAXED);
  } else {
    const std::uint64_t old = *w;
    *w = old | m;
    return old;
  }
}

// OctoMap's computeRayKeys (see for_each_ray_key), marking the keys in the brick bitmap
// through the box's address tables: the axis test and the double arithmetic are
// computeRayKeys' own, so that the cells are OctoMap's exactly.
template <bool kShared>
void march(KeyBox& box, const octomap::OcTree& tree, const octomap::point3d& origin,
           const octomap::OcTreeKey& key_origin, const octomap::point3d& end, const octomap::OcTreeKey& key_end) {
  if (key_origin == key_end) return;
  std::uint64_t* __restrict bits = box.brick_bits();
  const std::uint64_t limit = box.address_limit();
  int c[3];
  box.local(key_origin, c);
  std::uint64_t a = box.address(0)[c[0]] + box.address(1)[c[1]] + box.address(2)[c[2]];
  if (a >= limit) return;  // memory safety; the origin is inside the box by construction
  mark<kShared>(bits + (a >> 6), std::uint64_t(1) << (a & 63));
  octomap::point3d direction = end - origin;
  const float length = static_cast<float>(direction.norm());
  direction /= length;
  const double res = tree.getResolution();
  double t[3], dt[3];
  int step[3];
  int remaining = 0;
  for (unsigned i = 0; i < 3; ++i) {
    step[i] = direction(i) > 0.0 ? 1 : (direction(i) < 0.0 ? -1 : 0);
    remaining += std::abs(int(key_end[i]) - int(key_origin[i]));
    if (step[i] != 0) {
      double border = tree.keyToCoord(key_origin[i]);
      border += static_cast<float>(step[i] * res * 0.5);
      t[i] = (border - origin(i)) / direction(i);
      dt[i] = res / std::fabs(direction(i));
    } else {
      t[i] = std::numeric_limits<double>::max();
      dt[i] = 0.0;
    }
  }
  double tx = t[0], ty = t[1], tz = t[2];
  const double dx = dt[0], dy = dt[1], dz = dt[2];
  const double len = length;
  const std::uint64_t* px = box.steps(0, c[0], step[0]);
  const std::uint64_t* py = box.steps(1, c[1], step[1]);
  const std::uint64_t* pz = box.steps(2, c[2], step[2]);
  // `remaining` steps reach the end cell, which is not marked; OctoMap also stops once the
  // travelled distance passes the ray's length.
  for (int s = 1; s < remaining; ++s) {
    // computeRayKeys' axis rule (x if tx is below both, else y if ty < tz, else z); one
    // axis moves, so one step entry is read.
    if (tx < ty) {
      if (tx < tz) {
        tx += dx;
        a += *px++;
      } else {
        tz += dz;
        a += *pz++;
      }
    } else if (ty < tz) {
      ty += dy;
      a += *py++;
    } else {
      tz += dz;
      a += *pz++;
    }
    if (std::min(std::min(tx, ty), tz) > len) break;
    if (a >= limit) break;  // memory safety; the box's margin keeps rays inside
    mark<kShared>(bits + (a >> 6), std::uint64_t(1) << (a & 63));
  }
}

// Fixed-point time along a backward walk: a fraction of the ray's length times
// 2^kTimeShift in an int64 (steps of 2^-48 of the ray, far below a cell's float error).
// Integer compares and adds are the walk's serial chain and are shorter than double ones.
// Times past kTimeCap (an axis whose crossings lie thousands of ray lengths away) never win
// the axis choice.
constexpr int kTimeShift = 48;
constexpr double kTimeCap = 8192.0;
constexpr std::int64_t kTimeNever = std::int64_t(1) << 61;
inline std::int64_t fixed_time(double t) {
  return t < kTimeCap ? static_cast<std::int64_t>(t * double(std::int64_t(1) << kTimeShift)) : kTimeNever;
}

// The same line as OctoMap's ray walked from the end cell back toward the origin, marking
// cells until the origin's or until `stop` cells in a row were already marked: near the
// camera the rays of one frame are far denser than the cells, so the rest of the way was
// marked by the rays cast before (the outline rays, cast in full, cover the frustum's
// edges). Not OctoMap's float walk operation for operation (that is `march`'s job): the
// same DDA in fixed point, which can differ from it only on exact ties between axes.
template <bool kShared>
void march_back(KeyBox& box, const octomap::OcTree& tree, const octomap::point3d& origin,
                const octomap::OcTreeKey& key_origin, const octomap::point3d& end, const octomap::OcTreeKey& key_end,
                int stop) {
  if (key_origin == key_end) return;
  std::uint64_t* __restrict bits = box.brick_bits();
  const std::uint64_t limit = box.address_limit();
  int c[3];
  box.local(key_end, c);
  // Time in units of the ray's length (t = 1 at the origin): only the order of the three
  // axes' crossings matters, and this needs no square root and one division per axis.
  const double res = tree.getResolution();
  std::int64_t t[3], dt[3];
  int step[3];
  int remaining = 0;
  for (unsigned i = 0; i < 3; ++i) {
    const double d = double(origin(i)) - double(end(i));
    step[i] = d > 0.0 ? 1 : (d < 0.0 ? -1 : 0);
    remaining += std::abs(int(key_end[i]) - int(key_origin[i]));
    if (step[i] != 0) {
      const double inv = 1.0 / d;
      const double border = tree.keyToCoord(key_end[i]) + step[i] * res * 0.5;
      t[i] = fixed_time((border - end(i)) * inv);
      dt[i] = fixed_time(res * std::fabs(inv));
    } else {
      t[i] = kTimeNever;
      dt[i] = 0;
    }
  }
  std::int64_t tx = t[0], ty = t[1], tz = t[2];
  const std::int64_t dx = dt[0], dy = dt[1], dz = dt[2];
  // The cell's bit address, moved by one step entry per step (KeyBox::steps), where
  // recomputing the brick index and Morton bit from x, y, z took about fifteen operations
  // per cell (the walk is bound by its operation count and register pressure, not by the
  // bitmap's cache lines). The axis choice is branches: predicted, they cost less than a
  // branch-free select chain (measured: a quarter slower) and only the moving axis is
  // touched.
  std::uint64_t a = box.address(0)[c[0]] + box.address(1)[c[1]] + box.address(2)[c[2]];
  const std::uint64_t* px = box.steps(0, c[0], step[0]);
  const std::uint64_t* py = box.steps(1, c[1], step[1]);
  const std::uint64_t* pz = box.steps(2, c[2], step[2]);
  int run = 0;
  for (int s = remaining; s > 0; --s) {
    // computeRayKeys' axis rule: x if tx is below both, else y if ty < tz, else z.
    if (tx < ty) {
      if (tx < tz) {
        tx += dx;
        a += *px++;
      } else {
        tz += dz;
        a += *pz++;
      }
    } else if (ty < tz) {
      ty += dy;
      a += *py++;
    } else {
      tz += dz;
      a += *pz++;
    }
    // Memory safety: the walk can step a cell past the endpoints' box (the box's margin
    // absorbs that); never index outside it.
    if (a >= limit) return;
    const std::uint64_t m = std::uint64_t(1) << (a & 63);
    // Shared: the bit may be set by another thread between the test and the OR; the OR's
    // old value decides, so each cell counts as "already marked" for at most one of them.
    // The run count is branch-free: whether a cell is new is a coin toss for the predictor.
    const int was = int((mark<kShared>(bits + (a >> 6), m) & m) != 0);
    run = (run + was) & -was;
    if (run >= stop) return;
  }
}

class Writer {
 public:
  Writer(octomap::OcTree& tree, const KeyBox& box)
      : tree_(tree), box_(box), hit_(tree.getProbHitLog()), miss_(tree.getProbMissLog()) {}

  // Node of the cube (level, b); `fresh` when just created (no children, value 0).
  void visit(octomap::OcTreeNode* node, int level, const int b[3], bool fresh) {
    if (level <= 2) {
      // Inside one brick: its two words hold the cube's cells (a 2x2x2 octant is a byte,
      // a cell a bit, in OctoMap's child order), so the flags are masks of them rather
      // than a box look-up per child.
      std::uint64_t f, o;
      box_.brick(b, f, o);
      if (level < 2) {
        const int c = (((b[0] >> 1) & 1) | (((b[1] >> 1) & 1) << 1) | (((b[2] >> 1) & 1) << 2));
        f = (f >> (8 * c)) & 0xff;
        o = (o >> (8 * c)) & 0xff;
        if (level == 0) {
          const int i = (b[0] & 1) | ((b[1] & 1) << 1) | ((b[2] & 1) << 2);
          f = (f >> i) & 1;
          o = (o >> i) & 1;
        }
      }
      visit_brick(node, level, f, o, fresh);
      return;
    }
    const std::uint8_t f = box_.flags(level, b);
    const bool leaf = !tree_.nodeHasChildren(node);
    if ((f & kAllFree) && leaf) {
      // Every cell of the cube gets one miss and they all start equal: OctoMap would set
      // them one by one and prune them back into this node.
      tree_.updateNodeLogOdds(node, miss_);
      return;
    }
    if (leaf && !fresh) tree_.expandNode(node);  // a pruned leaf: its children inherit its value
    const int half = 1 << (level - 1);
    for (unsigned c = 0; c < 8; ++c) {
      const int cb[3] = {b[0] + ((c & 1) ? half : 0), b[1] + ((c & 2) ? half : 0), b[2] + ((c & 4) ? half : 0)};
      if (!(box_.flags(level - 1, cb) & kAny)) continue;
      if (tree_.nodeChildExists(node, c)) {
        visit(tree_.getNodeChild(node, c), level - 1, cb, false);
      } else {
        octomap::OcTreeNode* child = tree_.createNodeChild(node, c);
        child->setLogOdds(0.0f);
        visit(child, level - 1, cb, true);
      }
    }
    if (!tree_.pruneNode(node)) node->updateOccupancyChildren();
  }

 private:
  // The cube of edge 2^level <= 4 whose free and occupied cells are the low 8^level bits of
  // f and o (in Morton order; o and f disjoint): the same rules as visit.
  void visit_brick(octomap::OcTreeNode* node, int level, std::uint64_t f, std::uint64_t o, bool fresh) {
    if (level == 0) {
      tree_.updateNodeLogOdds(node, o ? hit_ : miss_);
      return;
    }
    const std::uint64_t all = level == 2 ? ~std::uint64_t(0) : std::uint64_t(0xff);
    const bool leaf = !tree_.nodeHasChildren(node);
    if (f == all && leaf) {
      tree_.updateNodeLogOdds(node, miss_);
      return;
    }
    if (leaf && !fresh) tree_.expandNode(node);
    const int width = level == 2 ? 8 : 1;
    const std::uint64_t child_mask = level == 2 ? 0xff : 1;
    for (unsigned c = 0; c < 8; ++c) {
      const std::uint64_t cf = (f >> (width * c)) & child_mask, co = (o >> (width * c)) & child_mask;
      if (!(cf | co)) continue;
      if (tree_.nodeChildExists(node, c)) {
        visit_brick(tree_.getNodeChild(node, c), level - 1, cf, co, false);
      } else {
        octomap::OcTreeNode* child = tree_.createNodeChild(node, c);
        child->setLogOdds(0.0f);
        visit_brick(child, level - 1, cf, co, true);
      }
    }
    if (!tree_.pruneNode(node)) node->updateOccupancyChildren();
  }

  octomap::OcTree& tree_;
  const KeyBox& box_;
  const float hit_, miss_;
};

// Calls work(begin, end) on `shares` contiguous shares of [0, count), share 0 on the calling
// thread. Contiguous shares of an image-ordered ray list are bands of the image: the threads
// mark mostly different words, and a ray's early stop sees the rows before it in its band as
// it does on one thread. A thread that cannot be started runs its share here instead.
template <typename Work>
void run_shares(std::size_t count, int shares, Work& work) {
  const std::size_t n = std::size_t(std::max(1, shares));
  auto bound = [&](std::size_t i) { return count * i / n; };
  std::vector<std::thread> pool;
  pool.reserve(n - 1);
  for (std::size_t t = 1; t < n; ++t) {
    const std::size_t b = bound(t), e = bound(t + 1);
    try {
      pool.emplace_back([&work, b, e] { work(b, e); });
    } catch (const std::system_error&) {
      work(b, e);
    }
  }
  work(0, bound(1));
  for (std::thread& th : pool) th.join();
}

}  // namespace

octomap::OcTreeNode* ensure_root(octomap::OcTree& tree, bool* created) {
  octomap::OcTreeNode*& root = TreeAccess::root_of(tree);
  if (created) *created = !root;
  if (!root) {
    root = new octomap::OcTreeNode();
    root->setLogOdds(0.0f);
    ++TreeAccess::size_of(tree);
    TreeAccess::size_changed_of(tree) = true;
  }
  return root;
}

FastScanCounts fast_insert(octomap::OcTree& tree, const float* xyz, std::size_t n,
                           const octomap::point3d& origin, double max_range, int early_stop,
                           const Organized& image, int threads) {
  const std::vector<std::uint8_t>& outline = image.outline;
  FastScanCounts out;
  // Endpoints (cut at max_range as computeUpdate does) and their key bounds.
  std::vector<octomap::point3d> ends(n);
  std::vector<octomap::OcTreeKey> keys(n);
  std::vector<std::uint8_t> hit(n, 1);
  const octomap::OcTreeKey ko = tree.coordToKey(origin);
  int lo[3] = {ko[0], ko[1], ko[2]}, hi[3] = {ko[0], ko[1], ko[2]};
  for (std::size_t i = 0; i < n; ++i) {
    octomap::point3d p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    if (max_range >= 0.0 && (p - origin).norm() > max_range) {
      const octomap::point3d dir = (p - origin).normalized();
      p = origin + dir * static_cast<float>(max_range);
      hit[i] = 0;
    }
    ends[i] = p;
    const octomap::OcTreeKey k = keys[i] = tree.coordToKey(p);
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], int(k[d]));
      hi[d] = std::max(hi[d], int(k[d]));
    }
  }
  // Two cells of margin on each side: the float walk of a ray may step a cell past its
  // endpoints' bounding box before it stops (OctoMap's own walk does too).
  for (int d = 0; d < 3; ++d) {
    lo[d] = std::max(0, lo[d] - 2);
    hi[d] = std::min(65535, hi[d] + 2);
  }
  // The box's buffers are kept per thread between frames up to kKeepWords words a bitmap:
  // a frame's bitmaps are megabytes, and fresh pages cost more to fault in than to clear.
  static thread_local KeyBox kept;
  KeyBox& box = kept;
  struct Release {
    KeyBox& box;
    ~Release() { box.release_if_large(); }
  } release{box};
  if (!box.reset(lo, hi)) return out;
  // first[i]: the first point to end in its cell. A later point of the same end cell walks
  // back beside a ray that covered nearly all of its cells, so it stops sooner.
  std::vector<std::uint8_t> first(n, 1);
  for (std::size_t i = 0; i < n; ++i)
    if (hit[i]) first[i] = box.set_occupied(keys[i]) ? 1 : 0;
  // Outline rays (and every ray without early stopping) in full first, then the others.
  const bool all_full = early_stop <= 0 || outline.size() != n;
  std::vector<std::size_t> full, back;
  (all_full ? full : back).reserve(n);
  for (std::size_t i = 0; i < n; ++i) (all_full || outline[i] ? full : back).push_back(i);
  out.rays = full.size() + back.size();
  // Below a few thousand rays a thread costs more than it saves.
  const int shares = static_cast<int>(std::min<std::size_t>(std::size_t(std::max(1, threads)), n / 4096 + 1));
  if (shares <= 1) {
    for (const std::size_t i : full) march<false>(box, tree, origin, ko, ends[i], keys[i]);
    for (const std::size_t i : back)
      march_back<false>(box, tree, origin, ko, ends[i], keys[i], first[i] ? early_stop : std::max(1, early_stop / 6));
  } else {
    auto full_share = [&](std::size_t b, std::size_t e) {
      for (std::size_t j = b; j < e; ++j) march<true>(box, tree, origin, ko, ends[full[j]], keys[full[j]]);
    };
    run_shares(full.size(), shares, full_share);
    auto back_share = [&](std::size_t b, std::size_t e) {
      for (std::size_t j = b; j < e; ++j) {
        const std::size_t i = back[j];
        march_back<true>(box, tree, origin, ko, ends[i], keys[i], first[i] ? early_stop : std::max(1, early_stop / 6));
      }
    };
    run_shares(back.size(), shares, back_share);
  }
  box.finish(out.free_cells, out.occupied_cells);
  if (out.free_cells + out.occupied_cells > 0) {
    const int root_base[3] = {0, 0, 0};
    bool fresh = false;
    octomap::OcTreeNode* root = ensure_root(tree, &fresh);
    Writer(tree, box).visit(root, static_cast<int>(tree.getTreeDepth()), root_base, fresh);
  }
  out.done = true;
  return out;
}

}  // namespace pretouch::mapping::detail
