// Refusals instead of crashes: busy flags, FFT and coordinate limits, deterministic plans.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include "pretouch/common/busy_flag.hpp"
#include "pretouch/common/errors.hpp"
#include "pretouch/common/fftw_planner.hpp"
#include "pretouch/dsp/peak.hpp"
#include "pretouch/dsp/seashell_estimator.hpp"
#include "pretouch/dsp/spectrum.hpp"
#include "pretouch/dsp/welch.hpp"
#include "pretouch/world/camera.hpp"
#include "pretouch/world/world.hpp"

using namespace pretouch;

TEST(BusyFlag, SecondThreadIsRefusedAndTheHolderReenters) {
  BusyFlag flag;
  BusyGuard outer(flag, "thing");
  { BusyGuard inner(flag, "thing"); }  // same thread: re-entrant
  bool refused = false;
  std::thread other([&] {
    try {
      BusyGuard g(flag, "thing");
    } catch (const ConcurrentUseError& e) {
      refused = std::string(e.what()).find("thing is already in use") != std::string::npos;
    }
  });
  other.join();
  EXPECT_TRUE(refused);
}

TEST(BusyFlag, ReleasedAfterAnException) {
  BusyFlag flag;
  try {
    BusyGuard g(flag, "thing");
    throw InputError("x");
  } catch (const InputError&) {
  }
  bool ok = false;
  std::thread other([&] {
    BusyGuard g(flag, "thing");
    ok = true;
  });
  other.join();
  EXPECT_TRUE(ok);
}

TEST(ReadWriteBusy, ReadersShareAndAWriterIsExclusive) {
  ReadWriteBusy busy;
  {
    ReadScope a(busy, "w"), b(busy, "w");       // two readers together
    EXPECT_THROW(WriteScope(busy, "w"), ConcurrentUseError);
  }
  {
    WriteScope w(busy, "w");
    EXPECT_THROW(ReadScope(busy, "w"), ConcurrentUseError);
    EXPECT_THROW(WriteScope(busy, "w"), ConcurrentUseError);
  }
  ReadScope again(busy, "w");  // everything was released
}

TEST(FftwPlanner, LengthsAreCappedBeforeAllocation) {
  EXPECT_THROW(require_fft_length("nfft", 0), InputError);
  EXPECT_THROW(require_fft_length("nfft", kMaxFftLength + 1), InputError);
  EXPECT_THROW(require_fft_length("nfft", (std::size_t(1) << 31) + 1), InputError);
  EXPECT_NO_THROW(require_fft_length("nfft", kMaxFftLength));
  dsp::WelchConfig c;
  c.window.assign(256, 1.0);
  c.nfft = (std::size_t(1) << 31) + 1;
  try {
    dsp::WelchEstimator e(c);
    FAIL() << "nfft 2^31 + 1 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("16777216"), std::string::npos) << e.what();
  }
}

TEST(FftwPlanner, AwkwardLengthsPlanQuickly) {
  // A prime length near 1e6 took over a minute to plan with FFTW_MEASURE.
  dsp::WelchConfig c;
  c.window.assign(1024, 1.0);
  c.nfft = 1000003;
  const auto t0 = std::chrono::steady_clock::now();
  dsp::WelchEstimator e(c);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(s, 5.0);
  EXPECT_EQ(e.n_frequencies(), 1000003u / 2 + 1);
}

TEST(SeashellLimits, RefusedWithTheLimitInTheMessage) {
  dsp::SeashellConfig c;
  c.nfft = std::size_t(1) << 28;
  c.nperseg = 1024;
  EXPECT_THROW(dsp::validate(c), InputError);
  c = dsp::SeashellConfig();
  c.smoothing_width = 513 + 2;  // 1024-point spectrum has 513 bins
  try {
    dsp::validate(c);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("513"), std::string::npos) << e.what();
  }
  c = dsp::SeashellConfig();
  c.jacobsen_k = std::nan("");
  EXPECT_THROW(dsp::validate(c), InputError);
}

TEST(SeashellLimits, HugeSamplesAndSameChannelsAreRefused) {
  dsp::SeashellEstimator est{dsp::SeashellConfig()};
  std::vector<double> x(2048, 1e300), frames(2 * 2048, 0.5);
  std::vector<dsp::SeashellReading> out;
  EXPECT_THROW(est.push(x.data(), x.data(), x.size(), out), InputError);
  EXPECT_EQ(est.pending(), 0u);  // state unchanged
  try {
    est.push_interleaved(frames.data(), 2048, 2, 1, 1, out);
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("sensing_channel"), std::string::npos);
    EXPECT_NE(m.find("reference_channel"), std::string::npos);
  }
}

TEST(Peak, JacobsenConstantMustBePositive) {
  const double s[3] = {1.0, 2.0, 1.5};
  EXPECT_THROW(dsp::refine_peak(1, 2, 1.5, dsp::SpectrumScale::Power, dsp::PeakEstimator::Jacobsen,
                                std::nan("")),
               InputError);
  EXPECT_THROW(dsp::find_peak(s, 3, 0, 2, dsp::SpectrumScale::Power, dsp::PeakEstimator::Jacobsen, -1.0),
               InputError);
  std::vector<double> y(3);
  EXPECT_THROW(dsp::moving_average(s, 3, 5, y.data()), InputError);
}

TEST(SeashellThreads, FourThreadsOnOneEstimatorRefuseOrAgree) {
  // Each thread pushes the same blocks; every call either completes or is refused with
  // ConcurrentUseError, and every completed reading equals the sequential one.
  const dsp::SeashellConfig cfg;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  std::vector<double> s(2048), r(2048);
  for (std::size_t i = 0; i < s.size(); ++i) {
    s[i] = normal(rng);
    r[i] = normal(rng);
  }
  dsp::SeashellEstimator solo(cfg);
  const dsp::SeashellReading want = solo.process_block(s.data(), r.data(), 0.0);
  dsp::SeashellEstimator shared(cfg);
  std::atomic<int> refused{0}, done{0}, wrong{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int k = 0; k < 200; ++k) {
        try {
          const dsp::SeashellReading got = shared.process_block(s.data(), r.data(), 0.0);
          ++done;
          if (got.frequency != want.frequency || got.snr != want.snr) ++wrong;
        } catch (const ConcurrentUseError&) {
          ++refused;
        }
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(done + refused, 800);
  EXPECT_GT(done.load(), 0);
  EXPECT_EQ(wrong.load(), 0);
}

TEST(WorldLimits, CoordinatesBeyondTheRangeAreRefusedBeforeEmbree) {
  world::World w;
  EXPECT_THROW(w.cast({0, 0, 1e39}, {0, 0, -1}), InputError);
  EXPECT_THROW(w.cast({0, 0, 2e4}, {0, 0, -1}), InputError);
  EXPECT_TRUE(w.cast({0, 0, 1e3}, {0, 0, -1}).hit());  // inside the range: the table
  world::Object o;
  o.name = "huge";
  o.parts.push_back({"p", world::make_box(1e300, 1, 1), world::Material()});
  EXPECT_THROW(w.add_object(o), InputError);
}

TEST(WorldThreads, SetPoseDuringAQueryIsRefused) {
  world::World w;
  world::Object o;
  o.name = "box";
  o.parts.push_back({"p", world::make_box(0.1, 0.1, 0.1), world::Material()});
  o.pose = Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.8));
  w.add_object(o);
  {
    const ReadScope frame = w.read_scope();  // as a camera capture holds it
    EXPECT_THROW(w.set_pose(0, Eigen::Isometry3d::Identity()), ConcurrentUseError);
  }
  w.set_pose(0, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.9)));  // free again
  EXPECT_NEAR(w.cast({0, 0, 2}, {0, 0, -1}).point.z(), 1.0, 1e-5);  // box spans z in [0, 0.1]
}
