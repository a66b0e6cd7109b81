#pragma once
/// \file fftw_planner.hpp
/// The one mutex that serializes FFTW planner calls (fftw_plan_*, fftw_destroy_plan)
/// across the library: FFTW's planner is not thread-safe, its execute functions are.

#include <mutex>

namespace pretouch::dsp {
std::mutex& fftw_planner_mutex();
}  // namespace pretouch::dsp
