// mpirun -n R ibvs mc|sweep: the same files as one process, driving the real binary.
// Skipped (with a warning) when the build found no MPI or no mpirun.
#include "cluster_support.hpp"
#include "support/killed_run.hpp"

using namespace ibvs::test;
using namespace ibvs::test::cluster;

namespace {

#ifdef IBVS_MPIRUN
/// mpirun on loopback as CI runs it: as root, more ranks than cores allowed,
/// shared memory without the kernel's single-copy mechanism (absent in sandboxes),
/// no binding (ranks x threads may exceed the cores). Under ASan the ranks keep
/// every check but the leak check: Open MPI's plugins allocate, never free, and
/// are unloaded before LeakSanitizer looks, so their leaks have no module to
/// suppress them by. Our code's leaks are checked by every other test.
std::string mpirun(int ranks) {
  return "ASAN_OPTIONS=\"${ASAN_OPTIONS:-}:detect_leaks=0\" OMPI_MCA_btl_vader_single_copy_mechanism=none "
         "OMPI_MCA_rmaps_base_oversubscribe=1 '" IBVS_MPIRUN "' --allow-run-as-root --oversubscribe "
         "--bind-to none --mca btl self,vader -x ASAN_OPTIONS -x OMPI_MCA_btl_vader_single_copy_mechanism -n " +
         std::to_string(ranks) + " '" IBVS_BINARY "' ";
}
#endif

bool have_mpi() {
#ifdef IBVS_MPIRUN
  return true;
#else
  WARN("built without MPI or without mpirun: MPI tests skipped");
  return false;
#endif
}

}  // namespace

TEST_CASE("mpi: mc on 1 and 2 ranks writes the files of a single-process run", "[mpi]") {
  if (!have_mpi()) return;
#ifdef IBVS_MPIRUN
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + cfg + " --trials 40 --threads 2 -q --out " + q(d / "ref")).status == 0);
  for (int ranks : {1, 2}) {
    for (int threads : {1, 2}) {
      INFO(ranks << " ranks x " << threads << " threads");
      const auto out = d / ("r" + std::to_string(ranks) + "t" + std::to_string(threads));
      const RunResult r = run_shell_closed(mpirun(ranks) + "mc " + cfg + " --trials 40 -q --threads " +
                                    std::to_string(threads) + " --out " + q(out));
      INFO(r.out);
      REQUIRE(r.status == 0);
      require_same_results(d / "ref", out, false);
    }
  }
#endif
}

TEST_CASE("mpi: a sweep on 2 ranks writes the files of a single-process sweep", "[mpi]") {
  if (!have_mpi()) return;
#ifdef IBVS_MPIRUN
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const std::string args = "sweep " + cfg + " --trials 9 --vary noise.pixel_sigma=0,1.5 --vary control.gain=1,1.5 -q";
  REQUIRE(run_ibvs(args + " --threads 2 --out " + q(d / "ref")).status == 0);
  const RunResult r = run_shell_closed(mpirun(2) + args + " --threads 1 --out " + q(d / "o"));
  INFO(r.out);
  REQUIRE(r.status == 0);
  require_same_results(d / "ref", d / "o", true);
#endif
}

TEST_CASE("mpi: resume and shards work under mpirun too, and rank 0's refusals stop every rank", "[mpi][resume]") {
  if (!have_mpi()) return;
#ifdef IBVS_MPIRUN
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + cfg + " --threads 2 -q --out " + q(d / "ref")).status == 0);
  // A run killed after 7 rows (its manifest and temporary file), resumed on 2 ranks.
  fake_killed_run(d / "ref", d / "o", 7, std::string::npos, "trials.csv.tmp.1");
  RunResult r = run_shell_closed(mpirun(2) + "mc " + cfg + " --threads 1 -q --resume " + q(d / "o"));
  INFO(r.out);
  REQUIRE(r.status == 0);
  require_same_results(d / "ref", d / "o", false);

  // Shards on 2 ranks each, merged.
  for (const char* k : {"0", "1"}) {
    r = run_shell_closed(mpirun(2) + "mc " + cfg + " --threads 1 -q --shard " + std::string(k) + "/2 --out " + q(d / ("s" + std::string(k))));
    INFO(r.out);
    REQUIRE(r.status == 0);
  }
  REQUIRE(run_ibvs("merge " + q(d / "s0") + " " + q(d / "s1") + " --out " + q(d / "m")).status == 0);
  require_same_results(d / "ref", d / "m", false);

  // Existing output: rank 0 refuses (exit 2) and the other rank stops instead of waiting for work.
  r = run_shell_closed(mpirun(2) + "mc " + cfg + " --threads 1 -q --out " + q(d / "ref"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("holds the results of an earlier run"));
#endif
}
