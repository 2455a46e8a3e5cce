#pragma once
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace drt {

/// Runs jobs (a finished frame's image files and log line) in order on a thread of its own while the
/// next frames render. At most `depth` jobs wait: submit blocks while the queue is full, so a batch
/// holds at most depth + 1 frames' images however slow the disk. The first error a job throws stops
/// the queue and is rethrown by the next submit or by finish.
class BackgroundWriter {
  public:
    explicit BackgroundWriter(size_t depth = 2);
    /// Runs what is queued, then stops (an error left unreported is dropped: call finish to see it).
    ~BackgroundWriter();
    BackgroundWriter(const BackgroundWriter&) = delete;
    BackgroundWriter& operator=(const BackgroundWriter&) = delete;

    void submit(std::function<void()> job);
    /// Waits until every submitted job has run; rethrows the first error.
    void finish();

  private:
    void run();
    void rethrow();

    size_t depth_;
    std::mutex mutex_;
    std::condition_variable changed_;
    std::deque<std::function<void()>> jobs_;
    bool busy_ = false, stop_ = false;
    std::exception_ptr error_;
    std::thread thread_;
};

} // namespace drt
