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

namespace {

/// Rank 0 of a run on R ranks: greets the ranks, hands out chunks of
/// consecutive jobs (sized to about a quarter of a second of each rank's
/// measured rate, guided so the ranks finish together), runs its own share on
/// a second thread fed like a remote rank, and passes the rows on in output
/// order through a bounded window.
class Coordinator {
 public:
  Coordinator(int ranks, std::span<const Config* const> cells, const JobList& jobs, const experiment::EngineOptions& eo,
              const experiment::RowFn& on_row)
      : R_(ranks), cells_(cells), jobs_(jobs), eo_(eo), on_row_(on_row), n_(jobs.size()),
        threads_(static_cast<std::size_t>(ranks), 1), inflight_(static_cast<std::size_t>(ranks), 0),
        rate_(static_cast<std::size_t>(ranks), 0.0) {}

  /// Every rank's thread count, and the config hash it resolved: a rank of
  /// another config ends the run before anything is handed out.
  void greet(const std::string& hash, std::shared_ptr<Session::State> st) {
    threads_[0] = static_cast<std::uint64_t>(platform::thread_count(eo_.threads));
    std::string mismatch;
    for (int got = 1; got < R_; ++got) {
      MPI_Status s;
      const std::vector<char> b = receive(MPI_ANY_SOURCE, kHello, s);
      Unpacker u{b.data(), b.data() + b.size()};
      threads_[static_cast<std::size_t>(s.MPI_SOURCE)] = std::max<std::int32_t>(1, u.get<std::int32_t>());
      const std::string theirs = u.get_string();
      if (theirs != hash && mismatch.empty())
        mismatch = fmt::format("rank {} resolved the config to {}, rank 0 to {}: every rank must read the same "
                               "config and options", s.MPI_SOURCE, theirs, hash);
    }
    if (!mismatch.empty()) {
      st->stop_workers(R_);
      throw std::runtime_error(mismatch);
    }
    for (auto t : threads_) all_threads_ += t;
  }

  /// Hands out, collects and passes on rows until every job has its row (or the run stops).
  experiment::EngineResult run() {
    start_local();
    while (true) {
      collect();
      emit_in_order();
      reap_sends();
      for (std::size_t r = 0; r < inflight_.size(); ++r)
        while (inflight_[r] < 2 && dispense(r)) {
        }
      if (std::all_of(inflight_.begin(), inflight_.end(), [](int k) { return k == 0; }) && (next_ >= n_ || stopped()))
        break;
      std::unique_lock lock(m_);
      cv_main_.wait_for(lock, std::chrono::microseconds(500), [&] { return !outbox_.empty(); });
    }
    stop_local();
    for (auto& s : sends_) MPI_Wait(&s.first, MPI_STATUS_IGNORE);
    return {static_cast<std::size_t>(emitted_), static_cast<int>(all_threads_)};
  }

  /// What failed, first on_row's, then rank 0's own share's.
  void rethrow() const {
    if (failure_) std::rethrow_exception(failure_);
    if (local_failure_) std::rethrow_exception(local_failure_);
  }

 private:
  bool stopped() const { return failure_ || local_failure_ || (eo_.stop && eo_.stop->load()); }

  /// Rank 0's own share, on a second thread: chunks in through inbox_, rows out through outbox_.
  void start_local() {
    local_eo_ = eo_;
    local_eo_.stop = nullptr;  // a chunk once handed out is finished; stop acts between chunks
    local_ = std::thread([this] {
      while (true) {
        Chunk c;
        {
          std::unique_lock lock(m_);
          cv_local_.wait(lock, [&] { return quit_ || !inbox_.empty(); });
          if (inbox_.empty()) return;
          c = std::move(inbox_.front());
          inbox_.pop_front();
        }
        Done d;
        try {
          d = run_chunk(cells_, c, local_eo_);
        } catch (...) {
          std::lock_guard lock(m_);
          if (!local_failure_) local_failure_ = std::current_exception();
          d = Done{c.first, {}, 0};
        }
        {
          std::lock_guard lock(m_);
          outbox_.push_back(std::move(d));
        }
        cv_main_.notify_one();
      }
    });
  }

  void stop_local() {
    {
      std::lock_guard lock(m_);
      quit_ = true;
    }
    cv_local_.notify_one();
    local_.join();
  }

  /// Jobs for rank r's next chunk: about 0.25 s of its measured rate, at most
  /// half its share of what is left, and never past the window of rows held.
  std::uint64_t chunk_size(std::size_t r) const {
    const std::uint64_t t = threads_[r];
    std::uint64_t s = rate_[r] > 0 ? static_cast<std::uint64_t>(rate_[r] * 0.25) : 2 * t;
    s = std::clamp<std::uint64_t>(s, t, 16384);
    const std::uint64_t share = (n_ - next_) * t / (2 * all_threads_);
    s = std::min(s, std::max<std::uint64_t>(share, 1));
    s = std::min(s, n_ - next_);
    return std::min(s, emitted_ + kWindow > next_ ? emitted_ + kWindow - next_ : 0);
  }

  /// Hands rank r its next chunk; false when there is none to hand out now.
  bool dispense(std::size_t r) {
    if (stopped() || next_ >= n_) return false;
    const std::uint64_t count = chunk_size(r);
    if (count == 0) return false;
    Chunk c{next_, count, {}};
    std::vector<std::tuple<std::uint32_t, std::uint64_t, std::uint64_t>> ranges;  // (cell, first, last)
    for (std::uint64_t i = next_; i < next_ + count;) {  // consecutive trials of a cell as one range
      const Job j = jobs_.at(i);
      std::uint64_t k = 1;
      while (i + k < next_ + count) {
        const Job nj = jobs_.at(i + k);
        if (nj.cell != j.cell || nj.trial != j.trial + k) break;
        ++k;
      }
      c.jobs.add(j.cell, j.trial, j.trial + k);
      ranges.emplace_back(j.cell, j.trial, j.trial + k);
      i += k;
    }
    next_ += count;
    ++inflight_[r];
    if (r == 0) {
      {
        std::lock_guard lock(m_);
        inbox_.push_back(std::move(c));
      }
      cv_local_.notify_one();
      return true;
    }
    Packer b;
    b.put(c.first), b.put(c.count), b.put(static_cast<std::uint64_t>(ranges.size()));
    for (const auto& [cell, first, last] : ranges) b.put(cell), b.put(first), b.put(last);
    sends_.emplace_back(MPI_REQUEST_NULL, std::move(b.buf));
    auto& s = sends_.back();
    MPI_Isend(s.second.data(), static_cast<int>(s.second.size()), MPI_BYTE, static_cast<int>(r), kWork, MPI_COMM_WORLD,
              &s.first);
    return true;
  }

  void finished(std::size_t r, Done&& d) {
    --inflight_[r];
    if (!d.rows.empty()) rate_[r] = static_cast<double>(d.rows.size()) / std::max(d.seconds, 1e-6);
    pending_.emplace(d.first, std::move(d));
  }

  /// The chunks the remote ranks and rank 0's own thread have finished.
  void collect() {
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
    std::lock_guard lock(m_);
    while (!outbox_.empty()) {
      finished(0, std::move(outbox_.front()));
      outbox_.pop_front();
    }
  }

  /// Rows in order; a failed on_row ends the run after the chunks in flight come back.
  void emit_in_order() {
    while (!failure_ && !pending_.empty() && pending_.begin()->first == emitted_) {
      Done& d = pending_.begin()->second;
      try {
        for (const TrialRow& r : d.rows) on_row_(emitted_++, r);
      } catch (...) {
        failure_ = std::current_exception();
      }
      pending_.erase(pending_.begin());
    }
  }

  /// Frees the buffers of the chunks the remote ranks have received.
  void reap_sends() {
    for (auto it = sends_.begin(); it != sends_.end();) {
      int done = 0;
      MPI_Test(&it->first, &done, MPI_STATUS_IGNORE);
      it = done ? sends_.erase(it) : std::next(it);
    }
  }

  static constexpr std::uint64_t kWindow = std::uint64_t(1) << 16;  // most rows held out of order

  const int R_;
  std::span<const Config* const> cells_;
  const JobList& jobs_;
  const experiment::EngineOptions& eo_;
  const experiment::RowFn& on_row_;
  const std::uint64_t n_;
  std::vector<std::uint64_t> threads_;
  std::uint64_t all_threads_ = 0;

  std::mutex m_;  // guards inbox_, outbox_, quit_, local_failure_
  std::condition_variable cv_local_, cv_main_;
  std::deque<Chunk> inbox_;
  std::deque<Done> outbox_;
  bool quit_ = false;
  std::exception_ptr local_failure_;
  experiment::EngineOptions local_eo_;
  std::thread local_;

  std::map<std::uint64_t, Done> pending_;  // finished chunks waiting for an earlier one
  std::vector<int> inflight_;
  std::vector<double> rate_;  // jobs per second, measured
  std::list<std::pair<MPI_Request, std::vector<char>>> sends_;
  std::uint64_t next_ = 0, emitted_ = 0;
  std::exception_ptr failure_;
};

}  // namespace

experiment::Engine Session::coordinator(std::string config_hash) {
  return [st = state_, size = size_, hash = std::move(config_hash)](
             std::span<const Config* const> cells, const JobList& jobs, const experiment::EngineOptions& eo,
             const experiment::RowFn& on_row) -> experiment::EngineResult {
    Coordinator c(size, cells, jobs, eo, on_row);
    c.greet(hash, st);
    const experiment::EngineResult r = c.run();
    st->stop_workers(size);
    c.rethrow();
    return r;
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
