// The MPI backend (mpi.hpp). Without IBVS_WITH_MPI only the launcher check is
// built, so that `mpirun ibvs mc` refuses instead of running N copies.
#include "ibvs/experiment/engines/mpi.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include <fmt/format.h>

#include "ibvs/platform/threads.hpp"

#ifdef IBVS_WITH_MPI
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <list>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <string_view>
#include <tuple>
#include <type_traits>

#include <mpi.h>
#include <omp.h>
#endif

namespace ibvs::experiment::mpi {

namespace {
/// Ranks the launcher started, from its environment (0: not started by one):
/// mpirun (OpenMPI), srun with PMI-2, srun with PMIx (size from Slurm's task count).
long env_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(name)) return std::strtol(v, nullptr, 10);
  if (std::getenv("PMIX_RANK")) {
    for (const char* name : {"SLURM_STEP_NUM_TASKS", "SLURM_NTASKS"})
      if (const char* v = std::getenv(name)) return std::max(1L, std::strtol(v, nullptr, 10));
    return 1;
  }
  return 0;
}
}  // namespace

bool launched_with_ranks() { return env_size() > 0; }

#ifndef IBVS_WITH_MPI

bool available() { return false; }
struct Session::State {};
Session::Session() {
  if (env_size() > 1)
    throw std::runtime_error(
        "started as one of several MPI ranks, but this ibvs was built without MPI (cmake -DIBVS_WITH_MPI=ON); "
        "run it without mpirun, or split the run with --shard K/N");
}
Session::~Session() = default;
Session& Session::instance() {
  static Session s;
  return s;
}
void Session::begin() {}
void Session::end() {}
experiment::Engine Session::coordinator(std::string) { return experiment::Engine(&experiment::run_jobs); }
int Session::serve(const std::vector<const Config*>&, const experiment::EngineOptions&, const std::string&) { return 0; }

#else

bool available() { return true; }

namespace {

using experiment::Job;
using experiment::JobList;
using experiment::TrialRow;

enum Tag : int { kHello = 1, kWork = 2, kRows = 3, kStop = 4 };

/// Bytes of fixed-size fields in a message (all ranks run the same binary).
struct Packer {
  std::vector<char> buf;
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(&v, sizeof(T));
  }
  void put(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size()));
    append(s.data(), s.size());
  }
  // resize + memcpy: GCC 12 warns falsely (-Wstringop-overflow) on the inlined vector::insert.
  void append(const void* p, std::size_t n) {
    const std::size_t at = buf.size();
    buf.resize(at + n);
    if (n) std::memcpy(buf.data() + at, p, n);
  }
};

struct Unpacker {
  const char* p;
  const char* end;
  template <class T>
  T get() {
    if (static_cast<std::size_t>(end - p) < sizeof(T)) throw std::runtime_error("MPI message too short");
    T v;
    std::memcpy(&v, p, sizeof(T));
    p += sizeof(T);
    return v;
  }
  std::string get_string() {
    const auto n = get<std::uint32_t>();
    if (static_cast<std::size_t>(end - p) < n) throw std::runtime_error("MPI message too short");
    std::string s(p, n);
    p += n;
    return s;
  }
};

// One row on the wire, field by field in the order of the trial-row field
// list (all ranks run the same binary): about 120 bytes plus its reason.
struct PackField {
  Packer& b;
  template <class T>
  void operator()(std::string_view, const T& v, experiment::Scope) {
    if constexpr (std::is_same_v<T, experiment::IterationsField<const int>>) {
      b.put(static_cast<std::int32_t>(v.iterations)), b.put(static_cast<std::int32_t>(v.rows));
    } else if constexpr (std::is_same_v<T, experiment::Outcome>) {
      b.put(static_cast<std::int32_t>(v));
    } else if constexpr (std::is_same_v<T, std::optional<int>>) {
      b.put(static_cast<std::int32_t>(v ? *v : -1));  // an iteration is never negative
    } else {
      b.put(v);
    }
  }
};

struct UnpackField {
  Unpacker& u;
  template <class T>
  void operator()(std::string_view, T&& v, experiment::Scope) {
    using V = std::remove_cvref_t<T>;
    if constexpr (std::is_same_v<V, experiment::IterationsField<int>>) {
      v.iterations = u.get<std::int32_t>();
      v.rows = u.get<std::int32_t>();
    } else if constexpr (std::is_same_v<V, experiment::Outcome>) {
      const auto o = u.get<std::int32_t>();
      if (o < 0 || o >= experiment::kOutcomes) throw std::runtime_error("MPI message: bad status");
      v = static_cast<experiment::Outcome>(o);
    } else if constexpr (std::is_same_v<V, std::optional<int>>) {
      const auto x = u.get<std::int32_t>();
      v = x < 0 ? std::nullopt : std::optional<int>(x);
    } else if constexpr (std::is_same_v<V, std::string>) {
      v = u.get_string();
    } else {
      v = u.get<V>();
    }
  }
};

void pack_row(Packer& b, const TrialRow& r) { experiment::for_each_field(r, PackField{b}); }

TrialRow unpack_row(Unpacker& u) {
  TrialRow r;
  experiment::for_each_field(r, UnpackField{u});
  return r;
}

/// Waits for a message without spinning a core (MPI_Probe would busy-poll the
/// core the trials need), then receives it.
std::vector<char> receive(int source, int tag, MPI_Status& st) {
  int flag = 0;
  while (MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, &st), !flag)
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  int n = 0;
  MPI_Get_count(&st, MPI_BYTE, &n);
  std::vector<char> b(static_cast<std::size_t>(n));
  MPI_Recv(b.data(), n, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return b;
}

struct Chunk {
  std::uint64_t first = 0, count = 0;  // positions [first, first + count) of the job list
  JobList jobs;
};

struct Done {
  std::uint64_t first = 0;
  std::vector<TrialRow> rows;
  double seconds = 0;
};

Done run_chunk(std::span<const Config* const> cells, const Chunk& c, const experiment::EngineOptions& eo) {
  Done d;
  d.first = c.first;
  d.rows.reserve(c.count);
  const auto t0 = std::chrono::steady_clock::now();
  experiment::run_jobs(cells, c.jobs, eo, [&](std::size_t, const TrialRow& r) { d.rows.push_back(r); });
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return d;
}

}  // namespace

struct Session::State {
  bool workers_stopped = false;
  void stop_workers(int size) {
    if (workers_stopped) return;
    for (int r = 1; r < size; ++r) MPI_Send(nullptr, 0, MPI_BYTE, r, kStop, MPI_COMM_WORLD);
    workers_stopped = true;
  }
};

Session::Session() : state_(std::make_shared<State>()) {
  int provided = 0;
  // Only the main thread calls MPI; rank 0's second thread only runs trials.
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

Session::~Session() {
  end();
  MPI_Finalize();
}

Session& Session::instance() {
  static Session s;
  return s;
}

void Session::begin() { state_->workers_stopped = false; }

void Session::end() {
  if (rank_ == 0) state_->stop_workers(size_);  // rank 0 failed before or instead of running its engine
}

experiment::Engine Session::coordinator(std::string config_hash) {
  return [st = state_, size = size_, hash = std::move(config_hash)](
             std::span<const Config* const> cells, const JobList& jobs, const experiment::EngineOptions& eo,
             const experiment::RowFn& on_row) -> experiment::EngineResult {
    const int R = size;
    const std::uint64_t n = jobs.size();
    std::vector<std::uint64_t> threads(static_cast<std::size_t>(R), 1);
    threads[0] = static_cast<std::uint64_t>(platform::thread_count(eo.threads));
    std::string mismatch;
    for (int got = 1; got < R; ++got) {
      MPI_Status s;
      const std::vector<char> b = receive(MPI_ANY_SOURCE, kHello, s);
      Unpacker u{b.data(), b.data() + b.size()};
      threads[static_cast<std::size_t>(s.MPI_SOURCE)] = std::max<std::int32_t>(1, u.get<std::int32_t>());
      const std::string theirs = u.get_string();
      if (theirs != hash && mismatch.empty())
        mismatch = fmt::format("rank {} resolved the config to {}, rank 0 to {}: every rank must read the same "
                               "config and options", s.MPI_SOURCE, theirs, hash);
    }
    if (!mismatch.empty()) {
      st->stop_workers(R);
      throw std::runtime_error(mismatch);
    }
    std::uint64_t all_threads = 0;
    for (auto t : threads) all_threads += t;

    // Rank 0's own share runs on a second thread, fed like a remote rank.
    std::mutex m;
    std::condition_variable cv_local, cv_main;
    std::deque<Chunk> inbox;
    std::deque<Done> outbox;
    bool quit = false;
    std::exception_ptr local_failure;
    experiment::EngineOptions local_eo = eo;
    local_eo.stop = nullptr;  // a chunk once handed out is finished; stop acts between chunks
    std::thread local([&] {
      while (true) {
        Chunk c;
        {
          std::unique_lock lock(m);
          cv_local.wait(lock, [&] { return quit || !inbox.empty(); });
          if (inbox.empty()) return;
          c = std::move(inbox.front());
          inbox.pop_front();
        }
        Done d;
        try {
          d = run_chunk(cells, c, local_eo);
        } catch (...) {
          std::lock_guard lock(m);
          if (!local_failure) local_failure = std::current_exception();
          d = Done{c.first, {}, 0};
        }
        {
          std::lock_guard lock(m);
          outbox.push_back(std::move(d));
        }
        cv_main.notify_one();
      }
    });

    std::map<std::uint64_t, Done> pending;  // finished chunks waiting for an earlier one
    std::vector<int> inflight(static_cast<std::size_t>(R), 0);
    std::vector<double> rate(static_cast<std::size_t>(R), 0.0);  // jobs per second, measured
    std::list<std::pair<MPI_Request, std::vector<char>>> sends;
    std::uint64_t next = 0, emitted = 0;
    const std::uint64_t window = std::uint64_t(1) << 16;  // most rows held out of order
    std::exception_ptr failure;
    auto stopped = [&] { return failure || local_failure || (eo.stop && eo.stop->load()); };

    auto chunk_size = [&](std::size_t r) {
      const std::uint64_t t = threads[r];
      std::uint64_t s = rate[r] > 0 ? static_cast<std::uint64_t>(rate[r] * 0.25) : 2 * t;  // ~0.25 s of work
      s = std::clamp<std::uint64_t>(s, t, 16384);
      // Guided: never more than half of this rank's share of what is left, so the ranks finish together.
      const std::uint64_t share = (n - next) * t / (2 * all_threads);
      s = std::min(s, std::max<std::uint64_t>(share, 1));
      s = std::min(s, n - next);
      return std::min(s, emitted + window > next ? emitted + window - next : 0);
    };
    auto dispense = [&](std::size_t r) {
      if (stopped() || next >= n) return false;
      const std::uint64_t count = chunk_size(r);
      if (count == 0) return false;
      Chunk c{next, count, {}};
      std::vector<std::tuple<std::uint32_t, std::uint64_t, std::uint64_t>> ranges;  // (cell, first, last)
      for (std::uint64_t i = next; i < next + count;) {  // consecutive trials of a cell as one range
        const Job j = jobs.at(i);
        std::uint64_t k = 1;
        while (i + k < next + count) {
          const Job nj = jobs.at(i + k);
          if (nj.cell != j.cell || nj.trial != j.trial + k) break;
          ++k;
        }
        c.jobs.add(j.cell, j.trial, j.trial + k);
        ranges.emplace_back(j.cell, j.trial, j.trial + k);
        i += k;
      }
      next += count;
      ++inflight[r];
      if (r == 0) {
        {
          std::lock_guard lock(m);
          inbox.push_back(std::move(c));
        }
        cv_local.notify_one();
        return true;
      }
      Packer b;
      b.put(c.first), b.put(c.count), b.put(static_cast<std::uint64_t>(ranges.size()));
      for (const auto& [cell, first, last] : ranges) b.put(cell), b.put(first), b.put(last);
      sends.emplace_back(MPI_REQUEST_NULL, std::move(b.buf));
      auto& s = sends.back();
      MPI_Isend(s.second.data(), static_cast<int>(s.second.size()), MPI_BYTE, static_cast<int>(r), kWork,
                MPI_COMM_WORLD, &s.first);
      return true;
    };
    auto finished = [&](std::size_t r, Done&& d) {
      --inflight[r];
      if (!d.rows.empty()) rate[r] = static_cast<double>(d.rows.size()) / std::max(d.seconds, 1e-6);
      pending.emplace(d.first, std::move(d));
    };

    while (true) {
      int flag = 0;
      MPI_Status s;
      while (MPI_Iprobe(MPI_ANY_SOURCE, kRows, MPI_COMM_WORLD, &flag, &s), flag) {
        const std::vector<char> b = receive(s.MPI_SOURCE, kRows, s);
        Unpacker u{b.data(), b.data() + b.size()};
        Done d;
        d.first = u.get<std::uint64_t>();
        const auto count = u.get<std::uint64_t>();
        d.seconds = u.get<double>();
        d.rows.reserve(count);
        for (std::uint64_t i = 0; i < count; ++i) d.rows.push_back(unpack_row(u));
        finished(static_cast<std::size_t>(s.MPI_SOURCE), std::move(d));
      }
      {
        std::lock_guard lock(m);
        while (!outbox.empty()) {
          finished(0, std::move(outbox.front()));
          outbox.pop_front();
        }
      }
      // Rows in order; a failed on_row ends the run after the chunks in flight come back.
      while (!failure && !pending.empty() && pending.begin()->first == emitted) {
        Done& d = pending.begin()->second;
        try {
          for (const TrialRow& r : d.rows) on_row(emitted++, r);
        } catch (...) {
          failure = std::current_exception();
        }
        pending.erase(pending.begin());
      }
      for (auto it = sends.begin(); it != sends.end();) {
        int done = 0;
        MPI_Test(&it->first, &done, MPI_STATUS_IGNORE);
        it = done ? sends.erase(it) : std::next(it);
      }
      for (std::size_t r = 0; r < inflight.size(); ++r)
        while (inflight[r] < 2 && dispense(r)) {
        }
      if (std::all_of(inflight.begin(), inflight.end(), [](int k) { return k == 0; }) && (next >= n || stopped()))
        break;
      std::unique_lock lock(m);
      cv_main.wait_for(lock, std::chrono::microseconds(500), [&] { return !outbox.empty(); });
    }
    {
      std::lock_guard lock(m);
      quit = true;
    }
    cv_local.notify_one();
    local.join();
    for (auto& s : sends) MPI_Wait(&s.first, MPI_STATUS_IGNORE);
    st->stop_workers(R);
    if (failure) std::rethrow_exception(failure);
    if (local_failure) std::rethrow_exception(local_failure);
    return {static_cast<std::size_t>(emitted), static_cast<int>(all_threads)};
  };
}

int Session::serve(const std::vector<const Config*>& cells, const experiment::EngineOptions& eo,
                   const std::string& config_hash) {
  try {
    return serve_loop(cells, eo, config_hash);
  } catch (const std::exception& e) {
    // Rank 0 would wait for this rank's rows forever: end the whole job (its rows on disk can be resumed).
    fmt::print(stderr, "ibvs: rank {}: {}; aborting the MPI job\n", rank_, e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
    return 1;
  }
}

int Session::serve_loop(const std::vector<const Config*>& cells, const experiment::EngineOptions& eo,
                        const std::string& config_hash) {
  Packer hello;
  hello.put(static_cast<std::int32_t>(platform::thread_count(eo.threads)));
  hello.put(config_hash);
  MPI_Send(hello.buf.data(), static_cast<int>(hello.buf.size()), MPI_BYTE, 0, kHello, MPI_COMM_WORLD);
  while (true) {
    MPI_Status s;
    const std::vector<char> b = receive(0, MPI_ANY_TAG, s);
    if (s.MPI_TAG == kStop) return 0;
    Unpacker u{b.data(), b.data() + b.size()};
    Chunk c;
    c.first = u.get<std::uint64_t>();
    c.count = u.get<std::uint64_t>();
    const auto ranges = u.get<std::uint64_t>();
    for (std::uint64_t i = 0; i < ranges; ++i) {
      const auto cell = u.get<std::uint32_t>();
      const auto first = u.get<std::uint64_t>();
      const auto last = u.get<std::uint64_t>();
      if (cell >= cells.size()) throw std::runtime_error("MPI message: bad cell");
      c.jobs.add(cell, first, last);
    }
    const Done d = run_chunk(cells, c, eo);
    Packer out;
    out.put(d.first), out.put(static_cast<std::uint64_t>(d.rows.size())), out.put(d.seconds);
    for (const TrialRow& r : d.rows) pack_row(out, r);
    MPI_Send(out.buf.data(), static_cast<int>(out.buf.size()), MPI_BYTE, 0, kRows, MPI_COMM_WORLD);
  }
}

#endif

}  // namespace ibvs::experiment::mpi
