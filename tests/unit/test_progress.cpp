// The progress line of mc and sweep: rate and ETA from done, total and elapsed time.
#include <catch2/catch.hpp>

#include "../../app/progress.hpp"

using ibvs::app::Progress;

TEST_CASE("progress: rate and ETA from done, total and elapsed", "[progress]") {
  // 1200 trials in 2 s: 600/s; 8800 left: 14.67 s.
  CHECK(Progress::format(1200, 10000, 1100, 2.0) == "1200/10000 trials  600/s  ETA 15 s  converged 1100 (91.7 %)");
  // Slow trials: 0.3/s, 97 left: 323.3 s.
  CHECK(Progress::format(3, 100, 3, 10.0) == "3/100 trials  0.3/s  ETA 5 min 23 s  converged 3 (100.0 %)");
  // 10/s, 999990 left: 99999 s = 27.8 h.
  CHECK(Progress::format(10, 1000000, 0, 1.0) == "10/1000000 trials  10/s  ETA 27.8 h  converged 0 (0.0 %)");
  // 119 s left is still seconds, 120 s is minutes.
  CHECK(Progress::format(2, 240, 1, 1.0) == "2/240 trials  2/s  ETA 119 s  converged 1 (50.0 %)");
  CHECK(Progress::format(2, 242, 1, 1.0) == "2/242 trials  2/s  ETA 2 min 00 s  converged 1 (50.0 %)");
  CHECK(Progress::format(12, 20, 6, 1.0) == "12/20 trials  12/s  ETA 1 s  converged 6 (50.0 %)");
  CHECK(Progress::format(123, 200, 0, 1.0) == "123/200 trials  123/s  ETA 1 s  converged 0 (0.0 %)");
  CHECK(Progress::format(37, 1000, 0, 3.0) == "37/1000 trials  12.3/s  ETA 78 s  converged 0 (0.0 %)");
  // Before the first trial there is no rate; at the end nothing remains.
  CHECK(Progress::format(0, 10, 0, 5.0) == "0/10 trials  0/s  ETA --  converged 0 (0.0 %)");
  CHECK(Progress::format(10, 10, 7, 4.0) == "10/10 trials  2.5/s  ETA 0 s  converged 7 (70.0 %)");
}
