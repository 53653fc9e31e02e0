#pragma once
// One job at a time on a thread of its own, at the lowest scheduling priority (nice 19 for that
// thread, Linux) and single-threaded inside (OpenMP's thread count 1 there): work whose result
// nothing reads before wait() returns (the coupled plate's stress envelope, output only) runs
// on a core that the solver's own threads leave idle (their serial sections and barrier waits)
// instead of on the solver's path. The job's result is what it would be on the caller's thread:
// the same arithmetic, in the same order. wait() blocks until no job runs (the caller's core is
// then free for the job) and rethrows the job's exception.
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

#include <omp.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace apps_bg {

class BackgroundJob {
 public:
  BackgroundJob() = default;
  BackgroundJob(const BackgroundJob&) = delete;
  BackgroundJob& operator=(const BackgroundJob&) = delete;
  ~BackgroundJob() {
    if (!thread_.joinable()) return;
    {
      std::unique_lock<std::mutex> lock(m_);
      idle_.wait(lock, [this] { return !busy_; });
      stop_ = true;
    }
    work_.notify_one();
    thread_.join();
  }

  /// Runs `job` on the background thread, after the previous job (whose exception, if any, is
  /// rethrown here first, and `job` is then not started).
  void start(std::function<void()> job) {
    wait();
    if (!thread_.joinable()) thread_ = std::thread([this] { loop(); });
    {
      std::lock_guard<std::mutex> lock(m_);
      job_ = std::move(job);
      busy_ = true;
    }
    work_.notify_one();
  }

  /// Returns once no job runs; rethrows the last job's exception (once).
  void wait() {
    std::unique_lock<std::mutex> lock(m_);
    idle_.wait(lock, [this] { return !busy_; });
    if (error_) {
      std::exception_ptr e = error_;
      error_ = nullptr;
      std::rethrow_exception(e);
    }
  }

 private:
  void loop() {
    omp_set_num_threads(1);  // the job's OpenMP regions (if any) stay on this thread
    setpriority(PRIO_PROCESS, id_t(syscall(SYS_gettid)), 19);  // best effort: this thread only
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock<std::mutex> lock(m_);
        work_.wait(lock, [this] { return busy_ || stop_; });
        if (!busy_) return;  // stop_
        job = std::move(job_);
      }
      std::exception_ptr error;
      try {
        job();
      } catch (...) {
        error = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(m_);
        error_ = error;
        busy_ = false;
      }
      idle_.notify_all();
    }
  }

  std::thread thread_;
  std::mutex m_;
  std::condition_variable work_, idle_;
  std::function<void()> job_;
  bool busy_ = false, stop_ = false;
  std::exception_ptr error_;
};

}  // namespace apps_bg
