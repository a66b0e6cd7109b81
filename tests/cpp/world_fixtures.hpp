#pragma once
// The world the world tests share: a default table whose top is at kTableTop [m].
#include "pretouch/world/world.hpp"

namespace pretouch::world::testing {

constexpr double kTableTop = 0.7;

inline World table_world() {
  Table t;
  t.height = kTableTop;
  return World(t);
}

}  // namespace pretouch::world::testing
