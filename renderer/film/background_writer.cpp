#include "renderer/film/background_writer.h"

namespace drt {

BackgroundWriter::BackgroundWriter(size_t depth)
    : depth_(depth < 1 ? 1 : depth), thread_([this] { run(); }) {}

BackgroundWriter::~BackgroundWriter() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
}

void BackgroundWriter::rethrow() {
    if (!error_) return;
    std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
}

void BackgroundWriter::submit(std::function<void()> job) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return jobs_.size() < depth_ || error_; });
    rethrow();
    jobs_.push_back(std::move(job));
    changed_.notify_all();
}

void BackgroundWriter::finish() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return (jobs_.empty() && !busy_) || error_; });
    rethrow();
}

void BackgroundWriter::run() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        changed_.wait(lock, [&] { return !jobs_.empty() || stop_; });
        if (jobs_.empty()) return; // (stopping, nothing left)
        std::function<void()> job = std::move(jobs_.front());
        jobs_.pop_front();
        busy_ = true;
        lock.unlock();
        std::exception_ptr failed;
        try {
            job();
        } catch (...) {
            failed = std::current_exception();
        }
        lock.lock();
        busy_ = false;
        if (failed && !error_) error_ = failed;
        if (error_) jobs_.clear(); // (after a failure nothing more is written)
        changed_.notify_all();
    }
}

} // namespace drt
